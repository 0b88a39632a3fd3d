"""A PD controller written in Python, flown beside the paper's SMC and SMC-BLF on
scenarios/paper.toml, recorded as the CLI records it, and compared in the summary.

    target/py/bin/python examples/python_pd.py [--save run.rrd]

The PD cancels the paper's f and g (feedback linearisation) and places each channel's poles at
−ω (critically damped). It knows nothing of the constraints: the summary shows where it leaves
the corridor that SMC-BLF holds. Open the recording in the Rerun viewer (`rerun run.rrd`) to see
all three side by side.
"""

import argparse
import math
from pathlib import Path

import numpy as np

import quadviz

ROOT = Path(__file__).resolve().parents[1]


class PD:
    """ÿ = ÿ_d − 2ω ė − ω² e per channel, through the paper's model of the vehicle."""

    name = "PD"
    level = "wrench"  # U1 (N), U2, U3, U4 (N·m)

    def __init__(self, omega: float = 20.0):
        self.kp, self.kd = omega * omega, 2.0 * omega

    def command(self, obs):
        x, r = obs.state, obs.reference  # (12,) and (4, 3): y_d, ẏ_d, ÿ_d per channel
        e = x[[0, 2, 4, 6]] - r[:, 0]
        de = x[[1, 3, 5, 7]] - r[:, 1]
        a = r[:, 2] - self.kd * de - self.kp * e
        u1 = obs.mass * (obs.gravity - a[3]) / (math.cos(x[0]) * math.cos(x[2]))
        arm = obs.arm_length
        return np.array([u1, a[0] * obs.ix / arm, a[1] * obs.iy / arm, a[2] * obs.iz])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--save", type=Path, help="record to this .rrd file")
    args = parser.parse_args()
    scenario = quadviz.Scenario.load(ROOT / "scenarios" / "paper.toml")
    result = quadviz.run(scenario, controllers=[PD()], save=args.save)
    print(result)
    for name, controller in result.summary.controllers.items():
        held = [c.constraint_held for c in controller.channels]
        print(f"{name:8} holds its constraint on {sum(held)} of 4 channels")
    series = result.series()
    worst = max(abs(v) for v in series.column("PD/roll/eta1").to_pylist())
    print(f"PD's largest roll error: {worst:.4f} rad")


if __name__ == "__main__":
    main()
