"""Figures of riskspace runs, like the paper's: closest distance, |r_+|, tracking error, singular values,
with the boundary-layer intervals (region S_B) shaded. Run by `riskspace plot`.

usage: plot.py OUTDIR LABELS RUNDIR [RUNDIR ...]
  one run: its figures; several: overlaid (the first run's boundary layer is shaded).
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def number(text):
    try:
        return float(text)
    except ValueError:
        return math.nan


def load(run_dir):
    with open(os.path.join(run_dir, "timeseries.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"{run_dir}/timeseries.csv: no samples")
    cols = {k: [r[k] for r in rows] for k in rows[0]}
    data = {k: [number(v) for v in vals] for k, vals in cols.items() if k not in ("status", "region")}
    data["region"] = cols["region"]
    with open(os.path.join(run_dir, "summary.json")) as f:
        summary = json.load(f)
    run = {}
    run_json = os.path.join(run_dir, "run.json")
    if os.path.exists(run_json):
        with open(run_json) as f:
            run = json.load(f)
    return data, summary, run


def boundary_intervals(t, region):
    """(start, end) of the intervals spent in S_B."""
    out, start = [], None
    for i, r in enumerate(region):
        if r == "S_B" and start is None:
            start = t[i]
        elif r != "S_B" and start is not None:
            out.append((start, t[i]))
            start = None
    if start is not None:
        out.append((start, t[-1]))
    return out


def shade(ax, intervals):
    for a, b in intervals:
        ax.axvspan(a, b, color="0.85", lw=0, zorder=0)


# Log panels: values below FLOOR (numerically zero: a rank-deficient J) are drawn on the floor.
FLOOR = 1e-16


def floored(values):
    return [max(v, FLOOR) if math.isfinite(v) else math.nan for v in values]


def series(data, key):
    """A column to draw: non-finite values are gaps, and so is σ_min while no pair is active."""
    y = finite(data[key])
    if key == "sigma_min" and "m" in data:
        y = [v if m > 0 else math.nan for v, m in zip(y, data["m"])]
    return y


def finite(values):
    return [v if math.isfinite(v) else math.nan for v in values]


PANELS = [
    ("distance", "min_distance", "closest distance [m]", False),
    ("self_distance", "min_self_distance", "robot to itself [m]", False),
    ("joint_margin", "min_joint_margin", "joint-limit margin [rad]", False),
    ("risk", "r_plus_norm", "‖r₊‖", False),
    ("tracking", "tracking_error", "tracking error [m]", False),
    ("singular_values", "sigma_min", "σ_min of J (floor 1e-16)", True),
]


def main():
    out_dir, labels_arg, runs = sys.argv[1], sys.argv[2], sys.argv[3:]
    os.makedirs(out_dir, exist_ok=True)
    loaded = [load(r) for r in runs]
    labels = labels_arg.split(",") if labels_arg else [s.get("controller", os.path.basename(os.path.normpath(r))) for r, (_, s, _) in zip(runs, loaded)]
    if len(labels) != len(runs):
        raise SystemExit(f"--labels: {len(labels)} labels for {len(runs)} runs")
    first, first_summary, first_run = loaded[0]
    intervals = boundary_intervals(first["t"], first["region"])
    title = first_summary.get("scenario", "")
    written = []

    def figure(name, key, ylabel, log):
        fig, ax = plt.subplots(figsize=(7, 3))
        shade(ax, intervals)
        for (data, _, _), label in zip(loaded, labels):
            y = series(data, key)
            if log:
                y = floored(y)
            ax.plot(data["t"], y, label=label, lw=1.3)
        if key == "min_distance" and first_run.get("cartesian_buffer_m"):
            ax.axhline(first_run["cartesian_buffer_m"], color="0.4", ls="--", lw=0.8, label="buffer d_C")
            ax.axhline(0.0, color="k", lw=0.6)
        if key in ("min_self_distance", "min_joint_margin"):
            ax.axhline(0.0, color="k", lw=0.6)  # contact, the limit
        if key == "min_joint_margin" and first_run.get("joint_buffer_rad"):
            ax.axhline(first_run["joint_buffer_rad"], color="0.4", ls="--", lw=0.8, label="buffer d_J")
        if key == "sigma_min" and first_run.get("sigma_threshold"):
            ax.axhline(first_run["sigma_threshold"], color="0.4", ls="--", lw=0.8, label="σ_thre")
        if log:
            ax.set_yscale("log")
        ax.set_xlabel("time [s]")
        ax.set_ylabel(ylabel)
        ax.set_title(f"{title}: {ylabel}" + ("  (grey: boundary layer S_B)" if intervals else ""), fontsize=9)
        ax.grid(True, lw=0.3)
        if len(loaded) > 1 or key in ("min_distance", "min_joint_margin", "sigma_min"):
            ax.legend(fontsize=8)
        fig.tight_layout()
        path = os.path.join(out_dir, name + ".png")
        fig.savefig(path, dpi=120)
        plt.close(fig)
        written.append(path)

    for name, key, ylabel, log in PANELS:
        figure(name, key, ylabel, log)
    # All of them stacked, as in the paper's figures.
    fig, axes = plt.subplots(len(PANELS), 1, figsize=(7, 8), sharex=True)
    for ax, (name, key, ylabel, log) in zip(axes, PANELS):
        shade(ax, intervals)
        for (data, _, _), label in zip(loaded, labels):
            y = series(data, key)
            if log:
                y = floored(y)
            ax.plot(data["t"], y, label=label, lw=1.2)
        if log:
            ax.set_yscale("log")
        ax.set_ylabel(ylabel, fontsize=8)
        ax.grid(True, lw=0.3)
    axes[0].set_title(title + ("  (grey: boundary layer S_B)" if intervals else ""), fontsize=9)
    if len(loaded) > 1:
        axes[0].legend(fontsize=8)
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    path = os.path.join(out_dir, "overview.png")
    fig.savefig(path, dpi=120)
    plt.close(fig)
    written.append(path)
    # What was drawn, for tools and tests: the figures and the shaded intervals.
    with open(os.path.join(out_dir, "figures.json"), "w") as f:
        json.dump({"schema": "riskspace.figures/1", "runs": [os.path.normpath(r) for r in runs], "labels": labels,
                   "figures": [os.path.basename(p) for p in written],
                   "boundary_layer_intervals_s": [[a, b] for a, b in intervals]}, f, indent=2)
    for p in written:
        print(p)


if __name__ == "__main__":
    main()
