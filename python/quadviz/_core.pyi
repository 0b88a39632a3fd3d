"""Type stubs of quadviz._core (the Rust extension)."""

from os import PathLike
from typing import Any, Protocol, Sequence

import numpy as np
import numpy.typing as npt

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
    def series(self) -> dict[str, npt.NDArray[np.float64]]:
        """``t`` and ``<controller>/<channel>/<y|y_d|eta1|input|lower|upper|sigma>``."""
    @property
    def samples(self) -> int: ...

class PythonController(Protocol):
    name: str
    level: str
    def command(self, obs: Observation) -> Sequence[float] | npt.ArrayLike: ...

def run(scenario: Scenario, controllers: list[PythonController] | None = None) -> Result: ...
