"""A short robustness campaign run from Python and analysed with polars: how often each
controller holds its constraint as the disturbance grows, and by how much.

    target/py/bin/python examples/campaign_polars.py [--runs 20]

The campaign is campaigns/paper-robustness.toml's, given as a dict with fewer runs: every
disturbance amplitude, frequency and phase drawn at random, on every core. The results come back
as a pyarrow Table (the CLI's Parquet columns), which polars takes without a copy.
"""

import argparse
from pathlib import Path

import polars as pl

import quadviz

ROOT = Path(__file__).resolve().parents[1]


def campaign(runs: int) -> dict:
    return {
        "base": str(ROOT / "scenarios" / "paper.toml"),
        "runs": runs,
        "seed": 2020,
        "vary": [
            {"field": "channels.*.disturbance.amplitude", "uniform": [0.0, 1.0]},
            {"field": "channels.*.disturbance.omega", "log_uniform": [0.1, 10.0]},
            {"field": "channels.*.disturbance.phase", "uniform": [0.0, 6.283185307179586]},
            {"field": "duration", "grid": [3.0]},
        ],
    }


def analyse(results: pl.DataFrame) -> pl.DataFrame:
    """Per controller and band of the run's strongest disturbance amplitude (the largest of its
    four channels'): the share of runs holding every channel, and the worst margin (m or rad;
    negative: outside the corridor)."""
    amplitudes = [f"channels.{c}.disturbance.amplitude" for c in ("roll", "pitch", "yaw", "altitude")]
    per_run = results.group_by("controller", "run").agg(
        pl.col("constraint_held").all().alias("held"),
        pl.col("margin").min().alias("margin"),
        pl.max_horizontal(amplitudes).first().alias("amplitude"),
    )
    return (
        per_run.with_columns((pl.col("amplitude") * 2).floor().truediv(2).alias("amplitude band"))
        .group_by("controller", "amplitude band")
        .agg(
            pl.len().alias("runs"),
            pl.col("held").mean().alias("share held"),
            pl.col("margin").min().alias("worst margin"),
        )
        .sort("controller", "amplitude band")
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=20)
    args = parser.parse_args()
    result = quadviz.campaign(campaign(args.runs), progress=False)
    table = analyse(pl.from_arrow(result.results))
    with pl.Config(tbl_rows=20):
        print(table)
    print(f"{result.runs_done} runs in {result.wall_time:.2f} s")


if __name__ == "__main__":
    main()
