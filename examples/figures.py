"""The paper's figures from a quadviz recording, and a campaign's margin histogram.

Usage:
    python examples/figures.py RECORDING.rrd OUTDIR [--campaign RESULTS.parquet]

For example:
    quadviz scenarios/paper.toml --save paper.rrd
    quadviz campaign campaigns/paper-robustness.toml --out robust.parquet
    python examples/figures.py paper.rrd figures --campaign robust.parquet

Install examples/requirements.txt first. The recording is read with Rerun's dataframe API
(rerun-sdk 0.36.3 over DataFusion), the campaign with pyarrow; matplotlib draws. Every figure is
written as PNG (200 dpi, fixed size) and SVG into OUTDIR, and the path of each file written is
printed, one a line:

  {channel}.png, .svg  for roll, pitch, yaw and altitude, three panels over simulated time t (s):
      top     the output of each controller, φ, θ, ψ (rad) or z (m, positive down), with the
              reference y_d (dashed), the barrier band y_d ± h_b in which SMC-BLF keeps the error
              (grey) and the output constraint ±h_c (red dash-dot, the side that breaks it shaded).
              The view spans the outputs, reference and band: a bound beyond it (the altitude's
              −h_c) is not drawn.
      middle  the sliding variable σ = c1 η1 + η2 (rad/s or m/s);
      bottom  the channel's input, U2, U3, U4 (N·m) or U1 (N).
  margins.png, .svg   with --campaign: one panel per controller, the histogram of each run's
      least margin over its four channels (rad or m, the distance from y to its nearer bound;
      below 0 the run left a constraint; runs that stopped on a fault are counted in the panel's
      title), rejected runs left out and counted in the figure's title.

Names and colours are the recording's own (the SeriesLines logged on each plot entity): other
controllers, or time-varying bounds (y_d + k_b, y_d − k_a, y_hi, y_lo), need no change here.
"""

import argparse
import re
from pathlib import Path

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq
from rerun.experimental import RrdReader

matplotlib.use("Agg")  # files only: no display needed

# Per channel: the output's axis label, the unit of σ, the input's axis label.
CHANNELS = {
    "roll": ("roll φ (rad)", "rad/s", "$U_2$ (N·m)"),
    "pitch": ("pitch θ (rad)", "rad/s", "$U_3$ (N·m)"),
    "yaw": ("yaw ψ (rad)", "rad/s", "$U_4$ (N·m)"),
    "altitude": ("altitude z (m)", "m/s", "$U_1$ (N)"),
}
# The output entity's first series: y_d, the barrier's upper and lower edge, the constraint's
# upper and lower bound; then one series per controller.
BANDS = 5
DPI = 200

plt.rcParams.update(
    {
        "font.size": 9,
        "axes.grid": True,
        "axes.axisbelow": True,
        "axes.titlesize": 9,
        "figure.titlesize": 10,
        "grid.color": "0.9",
        "axes.spines.top": False,
        "axes.spines.right": False,
        "legend.frameon": False,
        "svg.hashsalt": "quadviz",  # the same SVG for the same data
    }
)


def read(store, entity):
    """`entity`'s rows on sim_time: t (s), values (rows × series), names, colours (RGBA 0–1)."""
    table = store.reader(index="sim_time", contents=entity).to_arrow_table()
    table = table.filter(pc.is_valid(table[f"{entity}:Scalars:scalars"]))
    t = pc.cast(table["sim_time"], pa.int64()).to_numpy() / 1e9
    values = pc.list_flatten(table[f"{entity}:Scalars:scalars"]).to_numpy().reshape(len(t), -1)
    names = table[f"{entity}:SeriesLines:names"][0].as_py()
    rgba = table[f"{entity}:SeriesLines:colors"][0].as_py()
    return t, values, names, [tuple((c >> s & 255) / 255 for s in (24, 16, 8, 0)) for c in rgba]


def math(name):
    """A series name ('y_d + h_b', '−h_c', 'y_hi') as mathtext."""
    return "$" + re.sub(r"_(\w+)", r"_{\1}", name).replace("±", r"\pm ").replace("−", "-") + "$"


def pair(upper, lower):
    """One legend label for an upper and a lower bound: 'y_d ± h_b' when only the sign differs."""
    both = upper.replace("+", "±")
    return math(both if both == lower.replace("−", "±") else f"{upper}, {lower}")


def output_panel(ax, t, y, names, colors):
    """The controllers' outputs over y_d, the barrier band and the constraint (in legend order)."""
    for k in range(BANDS, y.shape[1]):
        ax.plot(t, y[:, k], color=colors[k], lw=1.3, label=names[k], zorder=3)
    ax.plot(t, y[:, 0], "--", color=colors[0], lw=1.0, label=math(names[0]), zorder=2)
    ax.fill_between(t, y[:, 2], y[:, 1], color=colors[1], alpha=0.18, lw=0, label=pair(names[1], names[2]))
    ax.plot(t, y[:, 1:3], color=colors[1], lw=0.6)
    view = np.delete(y, [3, 4], axis=1)
    lo, hi = np.nanmin(view), np.nanmax(view)
    bottom, top = lo - 0.08 * (hi - lo), hi + 0.08 * (hi - lo)
    ax.set_ylim(bottom, top)
    drawn = [k for k in (3, 4) if np.any((y[:, k] > bottom) & (y[:, k] < top))]
    label = pair(names[3], names[4]) if len(drawn) == 2 else ", ".join(math(names[k]) for k in drawn)
    for k in drawn:
        ax.plot(t, y[:, k], "-.", color=colors[3], lw=1.4, label=label)
        ax.fill_between(t, y[:, k], top if k == 3 else bottom, color=colors[3], alpha=0.08, lw=0)
        label = None


def channel_figure(store, channel):
    """Output, σ and input of one channel, stacked on a shared time axis."""
    output_label, sigma_unit, input_label = CHANNELS[channel]
    fig, (top, middle, bottom) = plt.subplots(
        3, 1, sharex=True, figsize=(6.4, 6.4), height_ratios=[1.6, 1, 1], layout="constrained"
    )
    t, y, names, colors = read(store, f"/plots/{channel}/output")
    output_panel(top, t, y, names, colors)
    top.set_ylabel(output_label)
    for ax, quantity, label in ((middle, "sigma", f"σ ({sigma_unit})"), (bottom, "input", input_label)):
        t, values, names, colors = read(store, f"/plots/{channel}/{quantity}")
        for k, name in enumerate(names):
            ax.plot(t, values[:, k], color=colors[k], lw=1.1, label=name)
        ax.set_ylabel(label)
    middle.axhline(0.0, color="0.3", lw=0.6)
    bottom.set_xlabel("time t (s)")
    bottom.set_xlim(t[0], t[-1])
    handles, labels = top.get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside upper center", ncols=min(len(labels), 6))
    return fig


def margin_figure(results, colors, constraint_color):
    """Per controller, the histogram of each run's least margin over its channels."""
    table = pq.read_table(results, columns=["run", "controller", "rejected", "margin", "fault"])
    controllers = pc.unique(table["controller"]).to_pylist()
    rejected = len(pc.unique(table.filter(pc.is_valid(table["rejected"]))["run"]))
    runs = (
        table.filter(pc.is_null(table["rejected"]))
        .group_by(["controller", "run"], use_threads=False)
        .aggregate([("margin", "min"), ("fault", "count")])
    )
    if runs.num_rows == 0:
        raise SystemExit(f"{results}: every run was rejected, so there is no margin to draw")
    per = {c: runs.filter(pc.equal(runs["controller"], c)) for c in controllers}
    lo, hi = min(pc.min(runs["margin_min"]).as_py(), 0.0), max(pc.max(runs["margin_min"]).as_py(), 0.0)
    # About 40 bins, with an edge at 0: the bars left of it left a constraint. (All margins at 0: one unit.)
    width = (hi - lo) / 40 or 1.0
    bins = width * np.arange(np.floor(lo / width), np.ceil(hi / width) + 1)
    fig, axes = plt.subplots(
        len(controllers), 1, sharex=True, squeeze=False, figsize=(6.4, 1.2 + 1.3 * len(controllers)),
        layout="constrained",
    )
    for ax, controller in zip(axes[:, 0], controllers):
        margin, faults = per[controller]["margin_min"].to_numpy(), per[controller]["fault_count"].to_numpy()
        ax.hist(margin, bins, color=colors.get(controller, "0.4"))
        ax.axvspan(bins[0], 0.0, color=constraint_color, alpha=0.08, lw=0, zorder=0)
        ax.axvline(0.0, color=constraint_color, lw=1.0, ls="-.")
        faulted = f", {(faults > 0).sum()} stopped on a fault" if faults.any() else ""
        ax.set_title(f"{controller}: {(margin < 0).sum()} of {len(margin)} runs below 0{faulted}", loc="left")
        ax.set_ylabel("runs")
        ax.yaxis.get_major_locator().set_params(integer=True)
    axes[-1, 0].set_xlabel("least margin of a run over roll, pitch, yaw, altitude (rad or m)")
    axes[-1, 0].set_xlim(bins[0], bins[-1])
    shown = len(pc.unique(runs["run"]))
    fig.suptitle(f"{Path(results).stem}: each run's least margin, {shown} runs, {rejected} rejected (left out)")
    return fig


def save(fig, stem):
    """`fig` as stem.png and stem.svg; their paths."""
    paths = [stem.with_suffix(".png"), stem.with_suffix(".svg")]
    fig.savefig(paths[0], dpi=DPI)
    fig.savefig(paths[1], metadata={"Date": None})
    plt.close(fig)
    return paths


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("recording", type=Path, help="a quadviz recording (.rrd)")
    parser.add_argument("outdir", type=Path, help="where the figures go (made if missing)")
    parser.add_argument("--campaign", type=Path, help="a campaign's results (.parquet): its margin histogram")
    args = parser.parse_args()
    args.outdir.mkdir(parents=True, exist_ok=True)
    store = RrdReader(args.recording).stream().collect()
    written = []
    for channel in CHANNELS:
        written += save(channel_figure(store, channel), args.outdir / channel)
    if args.campaign:
        _, _, names, colors = read(store, "/plots/roll/output")
        by_name = dict(zip(names[BANDS:], colors[BANDS:]))
        written += save(margin_figure(args.campaign, by_name, colors[3]), args.outdir / "margins")
    for path in written:
        print(path)


if __name__ == "__main__":
    main()
