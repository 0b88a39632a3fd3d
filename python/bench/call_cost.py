"""The cost of one call into a Python controller: scenarios/paper.toml (10 s at 1 kHz, 10,001
samples) with and without a Python wrench controller beside the built-ins, 5 runs each.

    python python/bench/call_cost.py

The trivial controller (a constant hover wrench, no feedback) flips in the paper's initial state
(and under its δ = sin t) and stops after some hundreds of calls: on paper.toml its figure is the
difference of the medians over the calls it actually made, which the machine's noise swamps. So it
is also flown on a calm copy of paper.toml (the vehicles start at rest on their references, no
disturbance), where it lasts all 10,001 samples: that is the figure. A PD controller that reads its
observation and does some numpy arithmetic gives the cost of a realistic one on paper.toml itself.
Runs with and without the Python controller alternate, so that a slow spell of the machine falls
on both.
"""

import math
import re
import statistics
import tempfile
import sys
import time
from pathlib import Path

import numpy as np

import quadviz

ROOT = Path(__file__).resolve().parents[2]
RUNS = 5


class Hover:
    name = "hover"
    level = "wrench"

    def __init__(self):
        self.calls = 0

    def command(self, obs):
        self.calls += 1
        return (0.65 * 9.81, 0.0, 0.0, 0.0)


class PD:
    name = "pd"
    level = "wrench"

    def __init__(self, omega=20.0):
        self.kp, self.kd = omega * omega, 2.0 * omega
        self.calls = 0

    def command(self, obs):
        self.calls += 1
        x = obs.state
        ref = obs.reference
        wanted = ref[:, 2] - self.kp * (x[[0, 2, 4, 6]] - ref[:, 0]) - self.kd * (x[[1, 3, 5, 7]] - ref[:, 1])
        u1 = obs.mass * (obs.g - wanted[3]) / (math.cos(x[0]) * math.cos(x[2]))
        return np.array([u1, wanted[0] * obs.ix / obs.arm, wanted[1] * obs.iy / obs.arm, wanted[2] * obs.iz])


def timed(scenario, controllers):
    start = time.perf_counter()
    quadviz.run(scenario, controllers)
    return time.perf_counter() - start


def compare(label, scenario, make):
    """Median wall time with and without the controller `make()` makes; the cost per call."""
    base, with_it, calls = [], [], []
    for _ in range(RUNS):
        base.append(timed(scenario, []))
        controller = make()
        with_it.append(timed(scenario, [controller]))
        calls.append(controller.calls)
    base, with_it, calls = statistics.median(base), statistics.median(with_it), statistics.median(calls)
    samples = scenario.steps + 1
    per_call = (with_it - base) / calls * 1e6
    print(
        f"{label}: built-ins {base * 1e3:.2f} ms, with it {with_it * 1e3:.2f} ms (medians of {RUNS}),"
        f" {calls:.0f} calls of {samples} samples: {per_call:.2f} µs per Python call"
    )
    return per_call


def calm(text):
    """paper.toml with every vehicle at rest on its reference and no disturbance."""
    text = re.sub(r"^disturbance = .*\n", "", text, flags=re.M)
    starts = iter(["0.1", "-0.1", "0.2", "1.2"])  # y_d(0) of roll, pitch, yaw, altitude
    return re.sub(r"^initial = .*$", lambda _: f"initial = {{ value = {next(starts)}, rate = 0.0 }}", text, flags=re.M)


def main():
    paper = ROOT / "scenarios" / "paper.toml"
    scenario = quadviz.Scenario.load(paper)
    with tempfile.TemporaryDirectory() as tmp:
        calm_path = Path(tmp) / "paper-calm.toml"
        calm_path.write_text(calm(paper.read_text()))
        calm_scenario = quadviz.Scenario.load(calm_path)
    compare("paper.toml + constant hover wrench (flips, stops early)", scenario, Hover)
    figure = compare("calm paper.toml + constant hover wrench", calm_scenario, Hover)
    compare("paper.toml + PD with numpy", scenario, PD)
    print(f"cost per Python call (constant wrench, calm paper.toml): {figure:.2f} µs")
    return 0


if __name__ == "__main__":
    sys.exit(main())
