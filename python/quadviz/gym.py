"""Gymnasium environments on quadviz scenarios: an agent flies beside the scenario's own
controllers, at a chosen command level and control rate, stepped inside Rust.

``QuadvizEnv`` is one episode at a time; ``QuadvizVectorEnv`` steps N episodes in one call
(one Rust loop, no Python per episode). Both follow safe-control-gym's convention for
constraints: ``info["constraint_values"]`` holds, per channel (roll, pitch, yaw, altitude),
``y − upper`` then ``lower − y`` (8 numbers; positive means violated), and
``info["constraint_violation"]`` is 1 when any is positive, else 0. See docs/python.md.
"""

from __future__ import annotations

import os
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import Level
from ._core import Lockstep, Scenario

CHANNELS = ("roll", "pitch", "yaw", "altitude")

#: What each of an observation's 32 numbers is, with its unit.
OBSERVATION_NAMES = (
    [
        "roll (rad)", "roll rate (rad/s)", "pitch (rad)", "pitch rate (rad/s)",
        "yaw (rad)", "yaw rate (rad/s)", "z (m)", "z rate (m/s)",
        "x (m)", "x rate (m/s)", "y (m)", "y rate (m/s)",
    ]
    + [f"{c} {what}" for c in CHANNELS for what in ("y_d", "y_d rate", "y_d acceleration")]
    + [f"{c} lower bound" for c in CHANNELS]
    + [f"{c} upper bound" for c in CHANNELS]
)

#: The reward's terms and their default weights (docs/python.md#reward).
REWARD_WEIGHTS = {"tracking": 1.0, "violation": 10.0, "effort": 0.0, "alive": 0.0, "crash": 100.0}


def _scenario(scenario: Scenario | str | os.PathLike, control_rate: float | None) -> Scenario:
    if not isinstance(scenario, Scenario):
        scenario = Scenario.load(scenario)
    if control_rate is not None:
        scenario = scenario.with_values({"control_rate": float(control_rate)})
    return scenario


class _Episodes:
    """What both environments share: the scenario, its randomisation and the Rust lockstep."""

    def __init__(
        self,
        scenario: Scenario | str | os.PathLike,
        count: int,
        *,
        level: Level = "wrench",
        control_rate: float | None = None,
        reward: dict[str, float] | None = None,
        randomize: dict[str, tuple[float, float]] | None = None,
        terminate_on_violation: bool = False,
        name: str = "agent",
        normalize_actions: bool = False,
        with_controllers: bool = False,
    ):
        self.scenario = _scenario(scenario, control_rate)
        unknown = set(reward or {}) - set(REWARD_WEIGHTS)
        if unknown:
            raise ValueError(f"unknown reward terms {sorted(unknown)}; valid: {sorted(REWARD_WEIGHTS)}")
        self.randomize = {path: (float(lo), float(hi)) for path, (lo, hi) in (randomize or {}).items()}
        for path, (lo, hi) in self.randomize.items():
            if not lo <= hi:
                raise ValueError(f"randomize[{path!r}]: the range ({lo}, {hi}) needs low ≤ high")
        # Every path checked now, at both ends of its range (the others at their middles), rather
        # than at a reset mid-training.
        self.draw(np.random.default_rng(0), middle=True)
        for path, (lo, hi) in self.randomize.items():
            for end in (lo, hi):
                try:
                    self.draw(np.random.default_rng(0), middle=True, at={path: end})
                except ValueError as error:
                    raise ValueError(f"randomize[{path!r}] = ({lo}, {hi}): its end {end} is not valid: {error}") from error
        self.lockstep = Lockstep(self.scenario, count, level, name, reward, terminate_on_violation, with_controllers)
        self.level = level
        self.low, self.high = self.lockstep.action_bounds()
        self.normalize_actions = normalize_actions
        self.vehicle = self.lockstep.vehicle()
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(len(OBSERVATION_NAMES),), dtype=np.float64)

    def action_space(self) -> spaces.Box:
        if self.normalize_actions:
            return spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float64)
        return spaces.Box(self.low, self.high, dtype=np.float64)

    def physical(self, actions: np.ndarray) -> np.ndarray:
        """Actions in the level's units: from [−1, 1] onto the box when normalised."""
        if not self.normalize_actions:
            return actions
        return self.low + (np.clip(actions, -1.0, 1.0) + 1.0) * 0.5 * (self.high - self.low)

    def draw(self, rng: np.random.Generator, middle: bool = False, at: dict[str, float] | None = None) -> Scenario:
        """The scenario of a new episode: the randomised fields drawn uniformly from their
        ranges (or at their middles, and at the values ``at`` gives)."""
        if not self.randomize:
            return self.scenario
        values = {
            path: (lo + hi) / 2 if middle else float(rng.uniform(lo, hi))
            for path, (lo, hi) in self.randomize.items()
        }
        values.update(at or {})
        return self.scenario.with_values(values)

    def actions(self, actions, shape: tuple[int, ...], flown=None) -> np.ndarray:
        """``actions`` as the level's numbers, checked: of ``shape`` exactly (never reshaped), and
        finite in the rows that fly (``flown``, a mask; all by default)."""
        array = np.asarray(actions, dtype=np.float64)
        if array.shape != shape:
            raise ValueError(f"the action must have shape {shape}, not {array.shape}")
        rows = array.reshape(-1, 4)
        bad = ~np.isfinite(rows).all(axis=1)
        if flown is not None:
            bad &= flown
        if bad.any():
            raise ValueError(f"the action has a NaN or an infinity (episode {int(np.flatnonzero(bad)[0])}): {rows[bad][0]}")
        return self.physical(rows)

    def reset(self, index: int, rng: np.random.Generator):
        """Start episode ``index``: its scenario drawn, and its seed (the disturbance, motor and
        sensor noise) from ``rng``."""
        return self.lockstep.reset(index, self.draw(rng), int(rng.integers(0, 2**63)))


class QuadvizEnv(gymnasium.Env):
    """One episode of ``scenario`` at a time, its agent commanding at ``level``. The keyword
    options, with their defaults:

    - ``level``: ``"wrench"`` (U1 N, U2..U4 N·m), ``"rotor_speeds"`` (rad/s),
      ``"thrust_rates"`` (U1, then rad/s) or ``"thrust_attitude"`` (U1, then rad); default
      ``"wrench"``. The action space is the box the vehicle's rotors can make
      (``docs/python.md``). An action flies as given: the rotors' limits apply to it as to any
      controller's command.
    - ``control_rate``: Hz, the scenario's ``control_rate`` (one step is one control period);
      by default the scenario's.
    - ``reward``: weights of the terms in ``REWARD_WEIGHTS`` (default those weights); override
      :meth:`reward` for another reward altogether.
    - ``randomize``: dotted field path → (low, high), drawn uniformly at each reset (as campaigns
      name fields: ``{"vehicle.mass": (0.6, 0.8), "channels.roll.initial.value": (-0.1, 0.1)}``);
      default none.
    - ``terminate_on_violation``: end the episode at the first violated constraint (default
      ``False``: it ends when the vehicle crashes, or truncated when the scenario ends).
    - ``normalize_actions``: the action space is [−1, 1]⁴, mapped onto the box (default ``False``).
    - ``with_controllers``: fly the scenario's own controllers beside the agent, each on its own
      copy of the plant (default ``False``: the agent flies alone).
    - ``name``: the agent's name (default ``"agent"``).

    The observation has 32 numbers, named in ``OBSERVATION_NAMES``; ``vehicle`` holds the
    vehicle's parameters as the scenario file's ``[vehicle]`` names them (``mass``, ``gravity``,
    ``arm_length``, ``ix``, ``iy``, ``iz``, ``rotor_inertia``, ``thrust_coefficient``,
    ``drag_coefficient``), as a Python controller's observation has them.
    """

    metadata = {"render_modes": []}

    def __init__(self, scenario: Scenario | str | os.PathLike, **options: Any):
        self._episodes = _Episodes(scenario, 1, **options)
        self.scenario = self._episodes.scenario
        self.vehicle = self._episodes.vehicle
        self.action_space = self._episodes.action_space()
        self.observation_space = self._episodes.observation_space
        self._started = False
        self._over = False

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        observation, values = self._episodes.reset(0, self.np_random)
        self._started, self._over = True, False
        return observation, _info(values)

    def step(self, action):
        if not self._started:
            raise RuntimeError("call reset() before step()")
        if self._over:
            raise RuntimeError("the episode is over (terminated or truncated): call reset() before step()")
        action = self._episodes.actions(action, self.action_space.shape)
        observations, rewards, terminated, truncated, values = self._episodes.lockstep.step(action)
        self._over = bool(terminated[0] or truncated[0])
        info = _info(values[0])
        reward = self.reward(observations[0], action[0], info, float(rewards[0]))
        return observations[0], reward, bool(terminated[0]), bool(truncated[0]), info

    def reward(self, observation, action, info, weighted: float) -> float:
        """The step's reward: by default ``weighted``, the sum of the weighted terms. Override it
        for another reward (it gets the new observation, the action flown and the step's info)."""
        return weighted


class QuadvizVectorEnv(VectorEnv):
    """``num_envs`` episodes of ``scenario``, stepped together inside Rust; the arguments are
    :class:`QuadvizEnv`'s. Episode i's seeds follow from ``reset(seed=s)`` as ``s + i``.
    An episode that ends is reset at the next ``step`` (Gymnasium's next-step autoreset): that
    step ignores its action and returns its first observation, with reward 0."""

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, scenario: Scenario | str | os.PathLike, num_envs: int, **options: Any):
        if num_envs < 1:
            raise ValueError("num_envs must be at least 1")
        self.num_envs = num_envs
        self._episodes = _Episodes(scenario, num_envs, **options)
        self.scenario = self._episodes.scenario
        self.vehicle = self._episodes.vehicle
        self.single_action_space = self._episodes.action_space()
        self.single_observation_space = self._episodes.observation_space
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self._rngs: list[np.random.Generator] = [seeding.np_random()[0] for _ in range(num_envs)]
        self._ended = np.zeros(num_envs, dtype=bool)
        self._started = False

    def reset(self, *, seed: int | list[int] | None = None, options: dict[str, Any] | None = None):
        if seed is not None:
            seeds = seed if isinstance(seed, (list, tuple)) else [seed + i for i in range(self.num_envs)]
            # As a single environment's reset(seed=s) seeds its np_random.
            self._rngs = [seeding.np_random(s)[0] for s in seeds]
        observations = np.empty((self.num_envs, len(OBSERVATION_NAMES)))
        values = np.empty((self.num_envs, 8))
        for i in range(self.num_envs):
            observations[i], values[i] = self._reset_one(i)
        self._ended[:] = False
        self._started = True
        return observations, _infos(values)

    def _reset_one(self, i: int):
        return self._episodes.reset(i, self._rngs[i])

    def step(self, actions):
        if not self._started:
            raise RuntimeError("call reset() before step()")
        # An ended episode's action is ignored (it is reset), so only the others must be finite.
        actions = self._episodes.actions(actions, self.action_space.shape, flown=~self._ended)
        ended = np.flatnonzero(self._ended)
        # An episode that is over does not move in Rust's step; it is reset after it, so that
        # this step returns its first observation, as next-step autoreset has it.
        observations, rewards, terminated, truncated, values = self._episodes.lockstep.step(actions)
        for i in ended:
            observations[i], values[i] = self._reset_one(i)
            rewards[i], terminated[i], truncated[i] = 0.0, False, False
        self._ended = terminated | truncated
        return observations, rewards, terminated, truncated, _infos(values)


def _info(values: np.ndarray) -> dict[str, Any]:
    return {"constraint_values": values, "constraint_violation": int(np.any(values > 0))}


def _infos(values: np.ndarray) -> dict[str, Any]:
    return {"constraint_values": values, "constraint_violation": (values > 0).any(axis=1).astype(np.int64)}
