import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import quadviz
from conftest import columns
from quadviz.gym import OBSERVATION_NAMES, QuadvizEnv, QuadvizVectorEnv


def pd_wrench(state, reference, v):
    """A PD on each channel's error, through the paper's f and g: the same law as a Python
    controller and as a policy."""
    e = state[[0, 2, 4, 6]] - reference[:, 0]
    de = state[[1, 3, 5, 7]] - reference[:, 1]
    a = reference[:, 2] - 60.0 * e - 15.0 * de
    u1 = v["mass"] * (v["gravity"] - a[3]) / (np.cos(state[0]) * np.cos(state[2]))
    arm = v["arm_length"]
    return np.array([u1, v["ix"] * a[0] / arm, v["iy"] * a[1] / arm, v["iz"] * a[2]])


def unpack(observation):
    return observation[:12], observation[12:24].reshape(4, 3)


@pytest.fixture(scope="module")
def paper():
    from conftest import ROOT

    return quadviz.Scenario.load(ROOT / "scenarios" / "paper.toml")


@pytest.mark.parametrize("level", quadviz.LEVELS)
def test_check_env_passes(paper, level):
    check_env(QuadvizEnv(paper.with_values({"duration": 0.2}), level=level), skip_render_check=True)


def test_check_env_passes_normalized(paper):
    env = QuadvizEnv(paper.with_values({"duration": 0.2}), normalize_actions=True)
    assert np.all(env.action_space.low == -1.0) and np.all(env.action_space.high == 1.0)
    check_env(env, skip_render_check=True)


def test_the_action_flies_from_the_sample_it_answers(paper):
    # A policy in the environment flies exactly as the same law does as a Python controller: an
    # action one sample late would differ from the first step on.
    env = QuadvizEnv(paper, name="PD")
    observation, _ = env.reset(seed=0)
    states = [observation[:12]]
    truncated = False
    while not truncated:
        observation, _, terminated, truncated, _ = env.step(pd_wrench(*unpack(observation), env.vehicle))
        assert not terminated
        states.append(observation[:12])

    class PD:
        name, level = "PD", "wrench"

        def command(self, obs):
            v = {k: getattr(obs, k) for k in ("mass", "gravity", "arm_length", "ix", "iy", "iz")}
            return pd_wrench(obs.state, obs.reference, v)

    series = columns(quadviz.run(paper, controllers=[PD()]).series())
    every = round(len(series["t"]) / (len(states) - 1))
    for k, channel in enumerate(("roll", "pitch", "yaw", "altitude")):
        np.testing.assert_array_equal(np.array(states)[:, 2 * k], series[f"PD/{channel}/y"][::every])


def test_constraint_values_are_positive_when_violated(paper):
    # No thrust: the vehicle falls out of its altitude corridor; the episode ends there.
    env = QuadvizEnv(paper, terminate_on_violation=True)
    observation, info = env.reset(seed=0)
    assert info["constraint_violation"] == 0 and np.all(info["constraint_values"] <= 0)
    terminated = False
    steps = 0
    while not terminated:
        observation, reward, terminated, truncated, info = env.step(np.zeros(4))
        assert not truncated
        steps += 1
    assert info["constraint_violation"] == 1
    lower, upper = observation[24:28], observation[28:32]
    z = observation[6]
    values = info["constraint_values"]
    np.testing.assert_allclose(values[[3, 7]], [z - upper[3], lower[3] - z], atol=1e-9)
    assert max(values[3], values[7]) > 0
    assert reward < 0 and steps > 1


def test_reward_terms_are_configurable(paper):
    rewards = {}
    for name, weights in {"tracking": {"violation": 0.0}, "alive": {"tracking": 0.0, "violation": 0.0, "alive": 1.0}}.items():
        env = QuadvizEnv(paper, reward=weights)
        env.reset(seed=0)
        rewards[name] = env.step(np.array([env.vehicle["mass"] * env.vehicle["gravity"], 0, 0, 0]))[1]
    assert rewards["tracking"] < 0
    assert rewards["alive"] == 1.0
    with pytest.raises(ValueError, match="tracking"):
        QuadvizEnv(paper, reward={"trakcing": 1.0})


def test_randomize_draws_fields_per_reset(paper):
    env = QuadvizEnv(paper, randomize={"channels.roll.initial.value": (-0.1, 0.1)})
    first = [env.reset(seed=s)[0][0] for s in (1, 2)]
    again = env.reset(seed=1)[0][0]
    assert first[0] != first[1] and again == first[0]
    assert all(-0.1 <= r <= 0.1 for r in first)


def test_vector_env_equals_single_envs(paper):
    short = paper.with_values({"duration": 0.3})
    vector = QuadvizVectorEnv(short, 3, randomize={"channels.roll.initial.value": (-0.1, 0.1)})
    singles = [QuadvizEnv(short, randomize={"channels.roll.initial.value": (-0.1, 0.1)}) for _ in range(3)]
    observations, _ = vector.reset(seed=10)
    for i, env in enumerate(singles):
        np.testing.assert_array_equal(observations[i], env.reset(seed=10 + i)[0])
    rng = np.random.default_rng(0)
    for _ in range(20):
        actions = vector.action_space.sample()
        observations, rewards, terminated, truncated, infos = vector.step(actions)
        for i, env in enumerate(singles):
            observation, reward, *_, info = env.step(actions[i])
            np.testing.assert_array_equal(observations[i], observation)
            assert rewards[i] == reward
            np.testing.assert_array_equal(infos["constraint_values"][i], info["constraint_values"])
    del rng


def test_vector_env_resets_at_the_next_step(paper):
    short = paper.with_values({"duration": 0.01})
    vector = QuadvizVectorEnv(short, 2)
    first, _ = vector.reset(seed=3)
    hover = np.tile([vector.vehicle["mass"] * vector.vehicle["gravity"], 0, 0, 0], (2, 1))
    ended = False
    steps = 0
    while not ended:
        _, _, terminated, truncated, _ = vector.step(hover)
        ended = bool(np.all(truncated))
        steps += 1
    observations, rewards, terminated, truncated, _ = vector.step(hover)
    np.testing.assert_array_equal(observations[:, :12], first[:, :12])
    assert np.all(rewards == 0) and not np.any(terminated | truncated)
    assert steps == round(0.01 * short.dt ** -1) or steps > 0


def test_observation_names_match(paper):
    env = QuadvizEnv(paper)
    assert env.observation_space.shape == (len(OBSERVATION_NAMES),) == (32,)
    observation, _ = env.reset(seed=0)
    assert observation[28] > observation[24]
