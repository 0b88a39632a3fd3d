"""quadviz: the quadrotor simulator from Python.

Load a scenario (the CLI's TOML files, with its checks and located messages), run it to its end,
recorded as the CLI records it if asked (``save=``, ``viewer=``), and read its typed summary and
its time series as pyarrow Tables, wide or long. Controllers written in Python fly beside the
scenario's own; campaigns run on every core; ``quadviz.gym`` holds Gymnasium environments. ::

    import quadviz

    class Hover:
        name = "hover"
        level = "wrench"      # U1 (N), U2, U3, U4 (N·m)

        def command(self, obs):
            return [obs.mass * obs.gravity, 0.0, 0.0, 0.0]

    scenario = quadviz.Scenario.load("scenarios/paper.toml").with_values({"vehicle.mass": 0.7})
    result = quadviz.run(scenario, controllers=[Hover()], save="run.rrd")
    result.summary.controllers["SMC-BLF"].channels.roll.max_abs_error   # rad
    result.series("long")   # controller, channel, signal, t, value
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Sequence
from os import PathLike
from typing import Literal, Protocol, runtime_checkable

import numpy.typing as npt

from . import summary
from ._core import (
    DEFAULT_GRPC_PORT,
    DEFAULT_WEB_PORT,
    LAWS,
    LEVELS,
    CampaignResult,
    ControllerError,
    Observation,
    RunResult,
    Scenario,
    ScenarioError,
    __version__,
)
from ._core import campaign as _campaign
from ._core import run as _run
from .summary import CampaignSummary, RunSummary

__all__ = [
    "LAWS",
    "LEVELS",
    "CampaignResult",
    "CampaignSummary",
    "Connect",
    "Controller",
    "ControllerError",
    "Level",
    "Observation",
    "RunResult",
    "RunSummary",
    "Scenario",
    "ScenarioError",
    "Serve",
    "Spawn",
    "Viewer",
    "__version__",
    "campaign",
    "run",
    "summary",
]

#: What a Python controller's 4 numbers are: ``"wrench"`` (U1 thrust in N, U2, U3, U4 torques
#: in N·m), ``"rotor_speeds"`` (Ω1..Ω4, rad/s), ``"thrust_rates"`` (U1, then φ̇_d, θ̇_d, ψ̇_d in
#: rad/s, flown by the rate loop) or ``"thrust_attitude"`` (U1, then φ_d, θ_d, ψ_d in rad, flown
#: by the attitude loop). ``LEVELS`` lists them.
Level = Literal["wrench", "rotor_speeds", "thrust_rates", "thrust_attitude"]


@runtime_checkable
class Controller(Protocol):
    """A controller written in Python: any object with these three members.

    Attributes
    ----------
    name : str
        Unique among the scenario's controllers; it keys the summary and the series.
    level : Level
        What ``command``'s 4 numbers are. The rotors' limits and lag apply at every level.
    """

    name: str
    level: Level

    def command(self, obs: Observation) -> Sequence[float] | npt.ArrayLike:
        """The command at a control sample.

        Parameters
        ----------
        obs : Observation
            The time, the sensed state, the references and bounds, and the controller's model.

        Returns
        -------
        array_like
            4 finite numbers, as ``level`` says.
        """
        ...


@dataclasses.dataclass(frozen=True)
class Spawn:
    """A Rerun viewer window that quadviz starts (the CLI's ``--spawn``)."""


@dataclasses.dataclass(frozen=True)
class Serve:
    """The web viewer and the recording, served by quadviz (the CLI's ``--serve``) at
    ``RunResult.viewer_url`` until ``RunResult.close()``.

    Attributes
    ----------
    web_port : int
        The web viewer's port. Default 9090.
    grpc_port : int
        The recording's gRPC port. Default 9876.
    """

    web_port: int = DEFAULT_WEB_PORT
    grpc_port: int = DEFAULT_GRPC_PORT


@dataclasses.dataclass(frozen=True)
class Connect:
    """A Rerun viewer already running (the CLI's ``--connect``).

    Attributes
    ----------
    url : str
        Its address. Default ``"rerun+http://127.0.0.1:9876/proxy"``.
    """

    url: str = "rerun+http://127.0.0.1:9876/proxy"


#: Where a run is watched: a sink object, or ``"spawn"`` / ``"serve"`` for one with defaults.
Viewer = Spawn | Serve | Connect | Literal["spawn", "serve"]


def _path(value: object, argument: str) -> str | None:
    if value is None:
        return None
    if not isinstance(value, (str, PathLike)):
        raise TypeError(f"{argument}= must be a path (str or os.PathLike), not {type(value).__name__}")
    return os.fspath(value)


def _port(value: object, argument: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise TypeError(f"{argument} must be an int, not {type(value).__name__}")
    if not 1 <= value <= 65535:
        raise ValueError(f"{argument} = {value} is not a port: 1 to 65535")
    return value


def _viewer(viewer: object) -> tuple[bool, tuple[int, int] | None, str | None]:
    """``viewer`` as the extension takes it: (spawn, serve's ports, connect's URL)."""
    if viewer is None:
        return False, None, None
    if viewer == "spawn" or isinstance(viewer, Spawn):
        return True, None, None
    if viewer == "serve":
        viewer = Serve()
    if isinstance(viewer, Serve):
        ports = (_port(viewer.web_port, "Serve.web_port"), _port(viewer.grpc_port, "Serve.grpc_port"))
        return False, ports, None
    if isinstance(viewer, Connect):
        if not isinstance(viewer.url, str):
            raise TypeError(f"Connect.url must be a str, not {type(viewer.url).__name__}")
        return False, None, viewer.url
    raise (TypeError if not isinstance(viewer, str) else ValueError)(
        f"viewer={viewer!r} is not a viewer: quadviz.Spawn(), quadviz.Serve(web_port, grpc_port), "
        'quadviz.Connect(url), or "spawn" / "serve"'
    )


def _controllers(controllers: object) -> list:
    if controllers is None:
        return []
    if not isinstance(controllers, (list, tuple)):
        raise TypeError(f"controllers= must be a list of controllers, not {type(controllers).__name__}")
    for k, controller in enumerate(controllers):
        if not isinstance(controller, Controller):
            missing = [m for m in ("name", "level", "command") if not hasattr(controller, m)]
            raise TypeError(
                f"controllers[{k}] ({type(controller).__name__}) is not a quadviz.Controller: it lacks "
                f"{', '.join(missing)} (a controller has `name`, `level` and `command(self, obs)`)"
            )
    return list(controllers)


def run(
    scenario: Scenario,
    controllers: Sequence[Controller] | None = None,
    *,
    save: str | PathLike[str] | None = None,
    viewer: Viewer | None = None,
    speed: float | None = None,
) -> RunResult:
    """Run a scenario to its end, recorded as ``quadviz run`` records it.

    Each of ``controllers`` flies beside the scenario's own, on its own copy of the plant. The
    same object serves every run it is passed to: keep per-run state out of it, or reset it.

    Parameters
    ----------
    scenario : Scenario
        The scenario, validated.
    controllers : sequence of Controller, optional
        Python controllers (:class:`Controller`). An exception raised in ``command`` stops the
        run and raises :class:`ControllerError`, naming the controller, the time and the
        traceback, with the exception as its ``__cause__``.
    save : str or os.PathLike, optional
        An ``.rrd`` file with every step, written beside its path and renamed over it once whole.
    viewer : Spawn, Serve, Connect, "spawn" or "serve", optional
        Watch the run live. Default: no viewer.
    speed : float, optional
        Simulated seconds per wall second, 0.001 to 1000 (1.0 is real time), or 0 for as fast as
        possible. Default: real time when watched, as fast as possible otherwise.

    Returns
    -------
    RunResult
        The run's summary and series, and the viewer it serves, if any.

    Raises
    ------
    TypeError, ValueError
        For an argument that is not valid, naming it.
    ControllerError
        When a Python controller raised.
    KeyboardInterrupt
        At Ctrl-C, which stops the run; a ``save`` file keeps the steps done.
    """
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario must be a quadviz.Scenario, not {type(scenario).__name__}")
    if speed is not None and (isinstance(speed, bool) or not isinstance(speed, (int, float))):
        raise TypeError(f"speed= must be a number, not {type(speed).__name__}")
    spawn, serve, connect = _viewer(viewer)
    return _run(scenario, _controllers(controllers), _path(save, "save"), spawn, serve, connect, speed)


def campaign(
    spec: str | PathLike[str] | dict,
    *,
    out: str | PathLike[str] | None = None,
    summary: str | PathLike[str] | None = None,
    threads: int | None = None,
    shard: tuple[int, int] | None = None,
    keep_worst: int = 0,
    save: str | PathLike[str] | None = None,
    progress: bool = True,
) -> CampaignResult:
    """Run a campaign as ``quadviz campaign`` runs it, on every core, with the interpreter
    released.

    Parameters
    ----------
    spec : str, os.PathLike or dict
        A campaign file's path, or a dict with its structure (its ``base`` scenario is then
        relative to the working directory).
    out : str or os.PathLike, optional
        The results file (Parquet). Default: none written.
    summary : str or os.PathLike, optional
        The summary as JSON.
    threads : int, optional
        Worker threads, 1 to 1024. Default: one per core.
    shard : (int, int), optional
        ``(index, count)``: run only this shard of the campaign's runs.
    keep_worst : int, optional
        Per controller, write the scenarios of this many worst runs beside ``out``. Default 0.
    save : str or os.PathLike, optional
        The campaign as a picture, in an ``.rrd`` file.
    progress : bool, optional
        A progress bar on stderr. Default True.

    Returns
    -------
    CampaignResult
        ``.results`` (a pyarrow Table of the results file's rows) and ``.summary``.

    Raises
    ------
    ScenarioError
        For a campaign that is not valid, located.
    TypeError, ValueError
        For an argument that is not valid, naming it.
    KeyboardInterrupt
        At Ctrl-C, which stops at the next runs (``out`` keeps those finished, marked partial).
    """
    if not isinstance(spec, (str, PathLike, dict)):
        raise TypeError(f"spec must be a campaign file's path or a dict, not {type(spec).__name__}")
    if not isinstance(progress, bool):
        raise TypeError(f"progress= must be a bool, not {type(progress).__name__}")
    return _campaign(
        spec, _path(out, "out"), _path(summary, "summary"), threads, shard, keep_worst, _path(save, "save"), progress
    )
