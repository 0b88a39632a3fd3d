"""Type stubs of quadviz._core (the Rust extension)."""

from os import PathLike
from typing import Any, Protocol, Sequence

import numpy as np
import numpy.typing as npt
import pyarrow as pa

LEVELS: list[str]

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
    """What a Python controller sees at one control sample."""

    @property
    def t(self) -> float:
        """s."""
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
        """kg (the controller's model of the vehicle, as for the rest)."""
    @property
    def g(self) -> float:
        """m/s²."""
    @property
    def arm(self) -> float:
        """m."""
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
    def jr(self) -> float:
        """Rotor inertia, kg·m²."""
    @property
    def b(self) -> float:
        """Thrust coefficient, N·s²."""
    @property
    def d(self) -> float:
        """Drag coefficient, N·m·s²."""

class Result:
    """A finished run."""

    @property
    def summary(self) -> dict[str, Any]:
        """The CLI's ``--summary`` ``metrics``."""
    def series(self) -> pa.Table:
        """One row per frame: ``t`` (s) and ``<controller>/<channel>/<y|y_d|eta1|input|lower|upper|sigma>``,
        float64, handed over through Arrow's C data interface."""
    @property
    def samples(self) -> int: ...
    @property
    def viewer_url(self) -> str | None:
        """The served web viewer's address (``viewer="serve"``), until :meth:`close`."""
    def close(self) -> None:
        """Stop serving the web viewer."""

class CampaignResult:
    """A finished campaign, or the runs it finished before a stop."""

    @property
    def results(self) -> pa.Table:
        """The results file's columns and rows."""
    @property
    def summary(self) -> dict[str, Any]:
        """The CLI's ``--summary`` file."""
    @property
    def runs_done(self) -> int: ...
    @property
    def wall_time(self) -> float:
        """s."""

class ArrowStream:
    """Batches exported once through the Arrow PyCapsule interface."""

    def __arrow_c_stream__(self, requested_schema: object | None = None) -> object: ...

class Batch:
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

class PythonController(Protocol):
    name: str
    level: str
    def command(self, obs: Observation) -> Sequence[float] | npt.ArrayLike: ...

def run(
    scenario: Scenario,
    controllers: list[PythonController] | None = None,
    save: str | PathLike[str] | None = None,
    viewer: str | None = None,
    ports: tuple[int, int] | None = None,
    speed: float | None = None,
) -> Result: ...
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
