"""Type stubs of quadviz._core (the Rust extension)."""

from os import PathLike
from typing import Any, Literal

from .summary import CampaignSummary, RunSummary

import numpy as np
import numpy.typing as npt
import pyarrow as pa

LEVELS: list[str]
#: Every law a scenario's controller may name (``law = "…"``), from the registry (docs/laws.md).
LAWS: list[str]
__version__: str
DEFAULT_WEB_PORT: int
DEFAULT_GRPC_PORT: int

class ScenarioError(ValueError):
    """A scenario that cannot be read or is not valid; the message locates the problem."""

class ControllerError(RuntimeError):
    """A Python controller raised an exception, which stopped the run (its ``__cause__``)."""

class Scenario:
    """A validated scenario."""

    @staticmethod
    def load(path: str | PathLike[str]) -> Scenario: ...
    @staticmethod
    def parse(text: str, name: str = "scenario.toml") -> Scenario: ...
    @staticmethod
    def from_dict(structure: dict[str, Any], name: str = "scenario.toml") -> Scenario:
        """The TOML file's structure as a dict (what ``tomllib.load`` gives), validated."""
    def with_values(self, values: dict[str, float]) -> Scenario:
        """A copy with fields set by dotted path, as a campaign names them."""
    @property
    def name(self) -> str: ...
    @property
    def duration(self) -> float:
        """Simulated time, s."""
    @property
    def dt(self) -> float:
        """Integration step, s."""
    @property
    def steps(self) -> int:
        """Number of steps (a run has steps + 1 samples)."""
    @property
    def controllers(self) -> list[str]: ...
    @property
    def warnings(self) -> list[str]: ...

class Observation:
    """What a Python controller sees at one control sample, its model of the vehicle named as
    the scenario file's ``[vehicle]`` names it (the short names are aliases)."""

    @property
    def time(self) -> float:
        """s."""
    @property
    def t(self) -> float:
        """``time``, short."""
    @property
    def state(self) -> npt.NDArray[np.float64]:
        """(12,): φ, φ̇, θ, θ̇, ψ, ψ̇, z, ż, x, ẋ, y, ẏ (rad, m, per s; z down)."""
    @property
    def reference(self) -> npt.NDArray[np.float64]:
        """(4, 3): y_d, ẏ_d, ÿ_d for roll, pitch, yaw, altitude."""
    @property
    def lower(self) -> npt.NDArray[np.float64]:
        """(4,): each channel's lower bound now."""
    @property
    def upper(self) -> npt.NDArray[np.float64]:
        """(4,): each channel's upper bound now."""
    @property
    def mass(self) -> float:
        """kg."""
    @property
    def gravity(self) -> float:
        """m/s²."""
    @property
    def g(self) -> float:
        """``gravity``, short."""
    @property
    def arm_length(self) -> float:
        """m."""
    @property
    def arm(self) -> float:
        """``arm_length``, short."""
    @property
    def ix(self) -> float:
        """kg·m²."""
    @property
    def iy(self) -> float:
        """kg·m²."""
    @property
    def iz(self) -> float:
        """kg·m²."""
    @property
    def rotor_inertia(self) -> float:
        """kg·m²."""
    @property
    def jr(self) -> float:
        """``rotor_inertia``, short."""
    @property
    def thrust_coefficient(self) -> float:
        """N·s²: a rotor's thrust is bΩ²."""
    @property
    def b(self) -> float:
        """``thrust_coefficient``, short."""
    @property
    def drag_coefficient(self) -> float:
        """N·m·s²: a rotor's yaw torque is dΩ²."""
    @property
    def d(self) -> float:
        """``drag_coefficient``, short."""

class RunResult:
    """A finished run: its summary, its series, and the web viewer it serves, if any."""

    @property
    def summary(self) -> RunSummary:
        """The run's figures, typed; ``.to_dict()`` gives the CLI's ``--summary`` ``metrics``."""
    def series(self, layout: Literal["wide", "long"] = "wide") -> pa.Table:
        """The run's time series, wide (``t`` and ``<controller>/<channel>/<signal>``) or long
        (``controller``, ``channel``, ``signal``, ``t``, ``value``)."""
    @property
    def samples(self) -> int: ...
    @property
    def viewer_url(self) -> str | None:
        """The served web viewer's address (``viewer=Serve()``), until :meth:`close`."""
    def close(self) -> None:
        """Stop serving the web viewer."""

class CampaignResult:
    """A finished campaign, or the runs it finished before a stop."""

    @property
    def results(self) -> pa.Table:
        """The results file's columns and rows."""
    @property
    def summary(self) -> CampaignSummary:
        """The campaign's figures, typed; ``.to_dict()`` gives the CLI's ``--summary`` file."""
    @property
    def runs_done(self) -> int: ...
    @property
    def wall_time(self) -> float:
        """s."""

class ArrowStream:
    """Batches exported once through the Arrow PyCapsule interface."""

    def __arrow_c_stream__(self, requested_schema: object | None = None) -> object: ...

class Lockstep:
    """N episodes stepped together inside Rust (what ``quadviz.gym`` wraps)."""

    def __init__(
        self,
        scenario: Scenario,
        count: int,
        level: str,
        name: str = "agent",
        reward: dict[str, float] | None = None,
        terminate_on_violation: bool = False,
        with_controllers: bool = False,
    ) -> None: ...
    def action_bounds(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def vehicle(self) -> dict[str, float]: ...
    def reset(
        self, index: int, scenario: Scenario, seed: int | None = None
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def step(
        self, actions: npt.NDArray[np.float64]
    ) -> tuple[
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        npt.NDArray[np.float64],
    ]: ...
    def __len__(self) -> int: ...

def run(
    scenario: Scenario,
    controllers: list[Any] | None = None,
    save: str | PathLike[str] | None = None,
    spawn: bool = False,
    serve: tuple[int, int] | None = None,
    connect: str | None = None,
    speed: float | None = None,
) -> RunResult: ...
def campaign(
    campaign: str | PathLike[str] | dict[str, Any],
    out: str | PathLike[str] | None = None,
    summary: str | PathLike[str] | None = None,
    threads: int | None = None,
    shard: tuple[int, int] | None = None,
    keep_worst: int = 0,
    save: str | PathLike[str] | None = None,
    progress: bool = True,
) -> CampaignResult: ...
