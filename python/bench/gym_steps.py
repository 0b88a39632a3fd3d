"""Steps per second of quadviz.gym: the single environment against the vector environment, which
steps N episodes in one call inside Rust.

    python python/bench/gym_steps.py

Both fly scenarios/paper.toml at its 1 kHz control rate (one step is 1 ms simulated, RK4 on the
12-state plant), the agent alone at the wrench level. Two policies:

- a constant hover wrench on a calm copy of paper.toml (every vehicle at rest on its reference,
  no disturbance): the environment's own cost, nothing for the policy;
- a PD in numpy on paper.toml itself, batched over the episodes in the vector environment.

Each figure is the median of 5 timings of 2,000 calls; single and vector timings alternate, so
that a slow spell of the machine falls on both.
"""

import re
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import quadviz
from quadviz.gym import QuadvizEnv, QuadvizVectorEnv

ROOT = Path(__file__).resolve().parents[2]
REPEATS = 5
CALLS = 2_000


def calm(text):
    """paper.toml with every vehicle at rest on its reference and no disturbance."""
    text = re.sub(r"^disturbance = .*\n", "", text, flags=re.M)
    starts = iter(["0.1", "-0.1", "0.2", "1.2"])  # y_d(0) of roll, pitch, yaw, altitude
    return re.sub(r"^initial = .*$", lambda _: f"initial = {{ value = {next(starts)}, rate = 0.0 }}", text, flags=re.M)


def pd(observations, v):
    """A PD through the paper's f and g, for a batch of observations (rows)."""
    x, r = observations[:, :12], observations[:, 12:24].reshape(-1, 4, 3)
    e = x[:, [0, 2, 4, 6]] - r[:, :, 0]
    de = x[:, [1, 3, 5, 7]] - r[:, :, 1]
    a = r[:, :, 2] - 400.0 * e - 40.0 * de
    u1 = v["mass"] * (v["g"] - a[:, 3]) / (np.cos(x[:, 0]) * np.cos(x[:, 2]))
    return np.stack([u1, v["ix"] * a[:, 0] / v["arm"], v["iy"] * a[:, 1] / v["arm"], v["iz"] * a[:, 2]], axis=1)


def single(scenario, policy):
    env = QuadvizEnv(scenario)
    observation, _ = env.reset(seed=0)
    start = time.perf_counter()
    for _ in range(CALLS):
        action = policy(observation[None, :], env.vehicle)[0]
        observation, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            observation, _ = env.reset()
    return CALLS / (time.perf_counter() - start)


def vector(scenario, policy, n):
    env = QuadvizVectorEnv(scenario, n)
    observations, _ = env.reset(seed=0)
    start = time.perf_counter()
    for _ in range(CALLS):
        observations, *_ = env.step(policy(observations, env.vehicle))
    return n * CALLS / (time.perf_counter() - start)


def main():
    paper = ROOT / "scenarios" / "paper.toml"
    with tempfile.TemporaryDirectory() as tmp:
        calm_path = Path(tmp) / "paper-calm.toml"
        calm_path.write_text(calm(paper.read_text()))
        calm_scenario = quadviz.Scenario.load(calm_path)
    scenario = quadviz.Scenario.load(paper)

    def hover(observations, v):
        return np.tile([v["mass"] * v["g"], 0.0, 0.0, 0.0], (len(observations), 1))

    for label, chosen, policy in (("constant hover wrench, calm paper.toml", calm_scenario, hover), ("numpy PD, paper.toml", scenario, pd)):
        sizes = (16, 256)
        runs = {"single": []} | {n: [] for n in sizes}
        for _ in range(REPEATS):
            runs["single"].append(single(chosen, policy))
            for n in sizes:
                runs[n].append(vector(chosen, policy, n))
        base = statistics.median(runs["single"])
        print(f"{label}: single environment {base:,.0f} steps/s", end="")
        for n in sizes:
            rate = statistics.median(runs[n])
            print(f"; vector of {n}: {rate:,.0f} steps/s ({rate / base:.1f}×)", end="")
        print(f" (medians of {REPEATS} × {CALLS} calls)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
