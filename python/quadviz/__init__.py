"""quadviz: the quadrotor simulator's core from Python, without Rerun.

Load a scenario (the CLI's TOML files, with its checks and located messages), run it to its end,
and read its summary (the CLI's ``--summary`` ``metrics``) and its time series as numpy arrays.
Controllers written in Python fly beside the scenario's own::

    import numpy as np
    import quadviz

    class Hover:
        name = "hover"
        level = "wrench"      # U1 (N), U2, U3, U4 (N·m)

        def command(self, obs):
            return [obs.mass * obs.g, 0.0, 0.0, 0.0]

    scenario = quadviz.Scenario.load("scenarios/paper.toml").with_values({"vehicle.mass": 0.7})
    result = quadviz.run(scenario, controllers=[Hover()])
    result.summary["controllers"][0]["channels"][0]["max_abs_error"]
    result.series()["SMC-BLF/roll/eta1"]
"""

from ._core import (
    LEVELS,
    ControllerError,
    Observation,
    Result,
    Scenario,
    ScenarioError,
)
from ._core import run as _run

__all__ = [
    "LEVELS",
    "ControllerError",
    "Observation",
    "Result",
    "Scenario",
    "ScenarioError",
    "run",
]


def run(scenario: Scenario, controllers: list | None = None) -> Result:
    """Run ``scenario`` to its end on this thread, unpaced and unrecorded, with ``controllers`` (Python
    objects) flying beside its own, each on its own copy of the plant.

    A Python controller is any object with:

    - ``name`` (str): unique among the scenario's controllers; it keys the summary and the series.
    - ``level`` (str): what ``command``'s 4 numbers are (``quadviz.LEVELS``): ``"wrench"`` (U1
      thrust in N, U2, U3, U4 torques in N·m), ``"rotor_speeds"`` (Ω1..Ω4, rad/s),
      ``"thrust_rates"`` (U1, then φ̇_d, θ̇_d, ψ̇_d in rad/s, flown by the rate loop) or
      ``"thrust_attitude"`` (U1, then φ_d, θ_d, ψ_d in rad, flown by the attitude loop). The
      rotors' limits and lag apply at every level. Any other raises ValueError.
    - ``command(self, obs)``: called at every control sample with an :class:`Observation`; returns
      anything numpy turns into 4 floats.

    The same object serves every run it is passed to: keep per-run state out of it, or reset it.
    An exception raised in ``command`` stops the run: ``run`` raises :class:`ControllerError` (its
    ``__cause__`` the exception) naming the controller, the time and the traceback.

    The interpreter is released while Rust runs; a Python controller reattaches for each call.
    """
    return _run(scenario, controllers)
