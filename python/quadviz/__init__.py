"""quadviz: the quadrotor simulator from Python.

Load a scenario (the CLI's TOML files, with its checks and located messages), run it to its end,
recorded as the CLI records it if asked (``save=``, ``viewer=``), and read its summary (the CLI's
``--summary`` ``metrics``) and its time series as a pyarrow Table. Controllers written in Python
fly beside the scenario's own; campaigns run on every core; ``quadviz.gym`` holds Gymnasium
environments. ::

    import quadviz

    class Hover:
        name = "hover"
        level = "wrench"      # U1 (N), U2, U3, U4 (N·m)

        def command(self, obs):
            return [obs.mass * obs.g, 0.0, 0.0, 0.0]

    scenario = quadviz.Scenario.load("scenarios/paper.toml").with_values({"vehicle.mass": 0.7})
    result = quadviz.run(scenario, controllers=[Hover()], save="run.rrd")
    result.summary["controllers"][0]["channels"][0]["max_abs_error"]
    result.series().column("SMC-BLF/roll/eta1")
"""

from os import PathLike

from ._core import (
    LEVELS,
    CampaignResult,
    ControllerError,
    Observation,
    Result,
    Scenario,
    ScenarioError,
)
from ._core import campaign as _campaign
from ._core import run as _run

__all__ = [
    "LEVELS",
    "CampaignResult",
    "ControllerError",
    "Observation",
    "Result",
    "Scenario",
    "ScenarioError",
    "campaign",
    "run",
]


def run(
    scenario: Scenario,
    controllers: list | None = None,
    *,
    save: str | PathLike | None = None,
    viewer: str | None = None,
    ports: tuple[int, int] | None = None,
    speed: float | None = None,
) -> Result:
    """Run ``scenario`` to its end with ``controllers`` (Python objects) flying beside its own,
    each on its own copy of the plant; recorded as ``quadviz run`` records it:

    - ``save``: an ``.rrd`` file with every step (``--save``), written beside its path and
      renamed over it once whole.
    - ``viewer``: ``"spawn"`` (a Rerun viewer window, ``--spawn``), ``"serve"`` (the web viewer,
      ``--serve``: it serves at ``Result.viewer_url`` until ``Result.close()``; ``ports`` are its
      ``(web, gRPC)`` ports, by default the CLI's) or a running viewer's URL (``--connect``).
    - ``speed``: simulated seconds per wall second (``--speed``); ``0`` for as fast as possible
      (``--fast``). By default a watched run goes in real time and any other as fast as it can.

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
    Ctrl-C stops the run (a ``save`` file keeps the steps done) and raises KeyboardInterrupt.
    """
    return _run(scenario, controllers, save, viewer, ports, speed)


def campaign(
    spec: str | PathLike | dict,
    *,
    out: str | PathLike | None = None,
    summary: str | PathLike | None = None,
    threads: int | None = None,
    shard: tuple[int, int] | None = None,
    keep_worst: int = 0,
    save: str | PathLike | None = None,
    progress: bool = True,
) -> CampaignResult:
    """Run a campaign as ``quadviz campaign`` runs it, on every core (or ``threads``), with the
    interpreter released and a progress bar on stderr (``progress=False`` for none).

    ``spec`` is a campaign file's path, or a dict with its structure (its ``base`` scenario is
    then relative to the working directory). The result's ``.results`` is a pyarrow Table with
    the results file's columns and rows, and ``.summary`` the summary as a dict. ``out``,
    ``summary``, ``shard``, ``keep_worst`` and ``save`` are the CLI's ``--out``, ``--summary``,
    ``--shard INDEX/COUNT``, ``--keep-worst`` and ``--save``; without ``out`` no results file is
    written. Ctrl-C stops at the next runs (``out`` keeps those finished, marked partial) and
    raises KeyboardInterrupt.
    """
    return _campaign(spec, out, summary, threads, shard, keep_worst, save, progress)
