"""Typed summaries: a run's (:class:`RunSummary`, the CLI's ``--summary`` ``metrics``) and a
campaign's (:class:`CampaignSummary`), as frozen dataclasses built once from the JSON the Rust
side writes. Each figure is an attribute with its unit; ``to_dict()`` gives the JSON's dict. ::

    summary = quadviz.run(scenario).summary
    summary.controllers["SMC-BLF"].channels.roll.max_abs_error   # rad
    [c.name for c in summary.controllers.values()]
"""

from __future__ import annotations

import dataclasses
import json
import types
import typing
from collections.abc import Iterator, Mapping
from typing import Any, Generic, Literal, TypeVar

__all__ = [
    "CHANNELS",
    "CampaignChannelStats",
    "CampaignControllerStats",
    "CampaignSummary",
    "ChannelName",
    "ChannelSummary",
    "ControllerSummary",
    "Fault",
    "FilterSummary",
    "PerChannel",
    "PositionSummary",
    "RunSummary",
]

ChannelName = Literal["roll", "pitch", "yaw", "altitude"]
#: The channels, in the order of every per-channel list.
CHANNELS: tuple[ChannelName, ...] = ("roll", "pitch", "yaw", "altitude")

T = TypeVar("T")


@dataclasses.dataclass(frozen=True)
class PerChannel(Generic[T]):
    """One value per channel, by attribute (``.roll``) or name (``["roll"]``); iterating gives
    the values in channel order.

    Attributes
    ----------
    roll, pitch, yaw, altitude : T
        The channel's value.
    """

    roll: T
    pitch: T
    yaw: T
    altitude: T

    def __getitem__(self, channel: ChannelName) -> T:
        if channel not in CHANNELS:
            raise KeyError(f"{channel!r} is not a channel: one of {', '.join(CHANNELS)}")
        return getattr(self, channel)

    def __iter__(self) -> Iterator[T]:
        return (getattr(self, c) for c in CHANNELS)

    def items(self) -> Iterator[tuple[ChannelName, T]]:
        """The channels with their values.

        Returns
        -------
        iterator of (str, T)
            ``(channel, value)`` pairs, in channel order.
        """
        return ((c, getattr(self, c)) for c in CHANNELS)


class ByName(Mapping[str, T]):
    """Controllers by name, in the scenario's order (a read-only mapping)."""

    def __init__(self, items: list[tuple[str, T]]):
        self._items = dict(items)

    def __getitem__(self, name: str) -> T:
        try:
            return self._items[name]
        except KeyError:
            raise KeyError(f"no controller {name!r}: the controllers are {', '.join(self._items)}") from None

    def __iter__(self) -> Iterator[str]:
        return iter(self._items)

    def __len__(self) -> int:
        return len(self._items)

    def __repr__(self) -> str:
        return f"ByName({list(self._items)})"


@dataclasses.dataclass(frozen=True)
class ChannelSummary:
    """One channel of one controller over a run, in the channel's unit (rad, or m for altitude)
    unless said otherwise.

    Attributes
    ----------
    channel : {"roll", "pitch", "yaw", "altitude"}
    unit : str
        The channel's unit: ``"rad"`` or ``"m"``.
    max_abs_output : float
        max |y| over the run.
    constraint : float or None
        h_c of a constraint |y| ≤ h_c; None for bounds y_lo(t) ≤ y ≤ y_hi(t).
    constraint_held : bool
        y stayed within its bounds throughout.
    time_outside_constraint : float
        Time outside the bounds, s.
    margin : float or None
        The least distance from y to its nearer bound, negative where y left them; None if it
        has no finite value.
    max_abs_error : float
        max |η1| = max |y − y_d| of the true state.
    barrier : float or None
        A fixed barrier h_b; None for a corridor barrier k_a(t), k_b(t).
    reaching_time : float or None
        First time σ reached or crossed 0, s; None if it never did or the law has no σ.
    reaching_bound : float or None
        The law's own bound on the reaching time (eq. 30 / eq. 46), s; None if it has none.
    settling_time : float or None
        Time after which |η1| stayed within the settling band, s; None if it ended outside.
    settling_band : float
        The settling band on |η1|.
    rms_error : float
        √(mean η1²).
    chattering : float
        Total variation of the channel's input per second of run, input units (N·m, or N for
        altitude) per s.
    steady_chattering : float
        The same over the steady-state window (from ``RunSummary.steady_from``).
    """

    channel: ChannelName
    unit: str
    max_abs_output: float
    constraint: float | None
    constraint_held: bool
    time_outside_constraint: float
    margin: float | None
    max_abs_error: float
    barrier: float | None
    reaching_time: float | None
    reaching_bound: float | None
    settling_time: float | None
    settling_band: float
    rms_error: float
    chattering: float
    steady_chattering: float


@dataclasses.dataclass(frozen=True)
class Fault:
    """When and why a controller stopped early.

    Attributes
    ----------
    time : float
        s.
    cause : str
    figures_to : float
        The controller's figures cover t = 0 to this time, s: ``time``, unless the state there
        was not finite (then the step before).
    """

    time: float
    cause: str
    figures_to: float


@dataclasses.dataclass(frozen=True)
class FilterSummary:
    """What a controller's safety filter did over a run.

    Attributes
    ----------
    samples : int
        Control samples filtered.
    changed : int
        Samples at which it changed the controller's command.
    infeasible : int
        Samples at which no input met every barrier condition.
    mean_change : PerChannel[float]
        Mean |u − u_nom| over the changed samples, N·m (N for altitude); 0 if none changed.
    """

    samples: int
    changed: int
    infeasible: int
    mean_change: PerChannel[float]


@dataclasses.dataclass(frozen=True)
class PositionSummary:
    """How a controller flew the trajectory, under ``[position]``.

    Attributes
    ----------
    rms_error : float
        √(mean |p − p_d|²), m.
    max_error : float
        max |p − p_d|, m.
    rms_error_axes : tuple of float
        √(mean (p_k − p_d,k)²) for x, y and z, m.
    box_held : bool or None
        p stayed inside the ``[position] box`` throughout; None without a box.
    box_margin : float or None
        The least distance from p to a face of the box, m, negative where p left it.
    time_outside_box : float or None
        Time outside the box, s.
    """

    rms_error: float
    max_error: float
    rms_error_axes: tuple[float, ...]
    box_held: bool | None = None
    box_margin: float | None = None
    time_outside_box: float | None = None


@dataclasses.dataclass(frozen=True)
class ControllerSummary:
    """One controller over a run.

    Attributes
    ----------
    name : str
    law : str
        Its law's short name: ``"smc"``, ``"smc-blf"``, ``"pid"``, ``"python"``, ….
    channels : PerChannel[ChannelSummary]
    clamped_steps : int
        Steps in which at least one rotor had to be clamped at Ω = 0.
    end_time : float
        Simulated time it ran to, s.
    fault : Fault or None
        Why it stopped early, if it did.
    rotor_saturation : tuple of float or None
        Time each rotor's command spent outside the rotors' limits, s; None without ``[motors]``.
    model_mismatch : tuple of str
        Where its model of the vehicle differs from the plant.
    safety_filter : FilterSummary or None
        What its safety filter did; None without one.
    position : PositionSummary or None
        How it flew the trajectory; None without ``[position]``.
    """

    name: str
    law: str
    channels: PerChannel[ChannelSummary]
    clamped_steps: int
    end_time: float
    fault: Fault | None
    rotor_saturation: tuple[float, ...] | None = None
    model_mismatch: tuple[str, ...] = ()
    safety_filter: FilterSummary | None = None
    position: PositionSummary | None = None


class FromJson:
    """A summary built from the JSON the Rust side writes, which it keeps for ``to_dict()``."""

    _json: str

    @classmethod
    def from_json(cls, text: str):
        """Build it from the summary's JSON text.

        Parameters
        ----------
        text : str
            The JSON of a run's summary (the ``metrics`` of a ``--summary`` file) or of a
            campaign's (its ``--summary`` file).

        Returns
        -------
        RunSummary or CampaignSummary
            This class.
        """
        return dataclasses.replace(_build(cls, json.loads(text)), _json=text)

    def to_dict(self) -> dict[str, Any]:
        """The summary as the JSON's dict: a fresh copy, for ``json.dump`` or editing.

        Returns
        -------
        dict
        """
        return json.loads(self._json)


@dataclasses.dataclass(frozen=True)
class RunSummary(FromJson):
    """A run's summary: the CLI's ``--summary`` file's ``metrics``.

    Attributes
    ----------
    scenario : str
        The scenario's name.
    simulated_time : float
        Simulated time covered, s.
    interrupted : bool
        The run was stopped before its end.
    controllers : Mapping[str, ControllerSummary]
        By name, in the scenario's order.
    steady_from : float
        Start of the steady-state window, s.
    """

    scenario: str
    simulated_time: float
    interrupted: bool
    controllers: ByName[ControllerSummary]
    steady_from: float
    _json: str = dataclasses.field(default="", repr=False, compare=False)


@dataclasses.dataclass(frozen=True)
class CampaignChannelStats:
    """One channel of one controller over a campaign's runs.

    Attributes
    ----------
    channel : {"roll", "pitch", "yaw", "altitude"}
    settling_median, settling_p95 : float or None
        Median and 95th percentile of the settling time, s; None where they are not finite
        (too many runs never settled).
    never_settled : int
        Runs that ended outside the settling band (or stopped on a fault).
    tv_median, tv_p95 : float or None
        Median and 95th percentile of the input's total variation per second.
    sampled : int or None
        The number of runs the quantiles are drawn from, if a sample rather than every run.
    """

    channel: ChannelName
    settling_median: float | None
    settling_p95: float | None
    never_settled: int
    tv_median: float | None
    tv_p95: float | None
    sampled: int | None


@dataclasses.dataclass(frozen=True)
class CampaignControllerStats:
    """One controller over a campaign's runs.

    Attributes
    ----------
    name : str
    law : str
    runs : int
        Runs flown (not rejected).
    violations : int
        Runs in which some channel left its bounds or the controller stopped on a fault.
    faults : int
        Runs in which it stopped on a fault.
    violation_rate : float
        violations / runs.
    violation_interval : tuple of float
        The rate's 95 % Wilson score interval.
    worst_margin : float or None
        The least margin over the runs, channel units.
    worst_run : int or None
        The run that had it.
    worst_channel : str or None
        The channel that had it.
    channels : PerChannel[CampaignChannelStats] or None
        None if no run was flown.
    """

    name: str
    law: str
    runs: int
    violations: int
    faults: int
    violation_rate: float
    violation_interval: tuple[float, ...]
    worst_margin: float | None
    worst_run: int | None
    worst_channel: ChannelName | None
    channels: PerChannel[CampaignChannelStats] | None


@dataclasses.dataclass(frozen=True)
class CampaignSummary(FromJson):
    """A campaign's summary: the CLI's ``campaign --summary`` file.

    Attributes
    ----------
    campaign : str
        The campaign's name.
    runs : int
        Runs drawn.
    rejected : int
        Runs whose scenario was rejected.
    rejections : Mapping[str, int]
        Rejected runs by the field that rejected them.
    controllers : Mapping[str, CampaignControllerStats]
        By name, in the base scenario's order.
    interrupted : bool
        The campaign was stopped before its end.
    partial : str or None
        Why the results are not the whole campaign, if they are not.
    """

    campaign: str
    runs: int
    rejected: int
    rejections: dict[str, int]
    controllers: ByName[CampaignControllerStats]
    interrupted: bool
    partial: str | None
    _json: str = dataclasses.field(default="", repr=False, compare=False)


def _build(kind: Any, value: Any) -> Any:
    """`value`, from JSON, as the type `kind` says: dataclasses from dicts, PerChannel from a
    list of 4 (or of dicts with a ``channel``), ByName from a list of dicts with a ``name``,
    tuples from lists; None where the JSON has null."""
    origin = typing.get_origin(kind)
    if origin in (typing.Union, types.UnionType):
        if value is None:
            return None
        (inner,) = [k for k in typing.get_args(kind) if k is not type(None)]
        return _build(inner, value)
    if origin is PerChannel:
        (inner,) = typing.get_args(kind)
        if not value:
            return None
        if value and isinstance(value[0], dict) and "channel" in value[0]:
            value = [next(v for v in value if v["channel"] == c) for c in CHANNELS]
        return PerChannel(*(_build(inner, v) for v in value))
    if origin is ByName:
        (inner,) = typing.get_args(kind)
        return ByName([(v["name"], _build(inner, v)) for v in value])
    if origin is tuple:
        return tuple(value)
    if dataclasses.is_dataclass(kind):
        hints = typing.get_type_hints(kind)
        given = {f.name: _build(hints[f.name], value[f.name]) for f in dataclasses.fields(kind) if f.name in value}
        return kind(**given)
    return value
