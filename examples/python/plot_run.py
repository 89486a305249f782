"""Notebook-style analysis of a run folder (what `riskspace run scenario.yaml -o DIR` writes: timeseries.csv,
summary.json, run.json): loads it and draws its figures with matplotlib into PNG files.
    plot_run.py RUN_DIR [OUT_DIR]"""
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import riskspace as rs  # noqa: E402

run_dir = pathlib.Path(sys.argv[1])
out_dir = pathlib.Path(sys.argv[2]) if len(sys.argv) > 2 else run_dir
out_dir.mkdir(parents=True, exist_ok=True)

# %% Load: the summary and run.json as dicts, the time series as numpy columns.
folder = rs.read_run_folder(str(run_dir))
summary, run, series = folder["summary"], folder["run"], folder["series"]
t = series["t"]
print(f"{summary['scenario']}: {run['robot']} under {summary['controller']}, {summary['duration_s']} s, "
      f"closest approach {summary['min_distance_m']:.3f} m, {summary['safety_violations']} safety violations")
written = []


def save(fig, name):
    path = out_dir / name
    fig.savefig(path, dpi=100)
    plt.close(fig)
    written.append(path)


# %% Distances and the risk: the closest robot-environment distance against the buffer d_C, and ‖r_+‖.
fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
ax1.plot(t, series["min_distance"], label="closest robot-environment distance")
ax1.axhline(run["cartesian_buffer_m"], ls="--", c="gray", label="buffer $d_C$")
ax1.set_ylabel("m")
ax1.legend()
ax2.plot(t, series["r_plus_norm"], c="C1")
ax2.set_ylabel(r"$\|r_+\|$")
ax2.set_xlabel("t [s]")
save(fig, "distance_risk.png")

# %% Regions (Eq. 25) and the smallest singular value against σ_thre.
regions = {"S_O": 0, "S_P": 1, "S_B": 2}
fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(8, 5))
ax1.step(t, [regions[r] for r in series["region"]], where="post")
ax1.set_yticks(list(regions.values()), list(regions.keys()))
ax2.semilogy(t, np.maximum(series["sigma_min"], 1e-12))
ax2.axhline(run["sigma_threshold"], ls="--", c="gray", label=r"$\sigma_{thre}$")
ax2.set_ylabel(r"$\sigma_{min}$")
ax2.set_xlabel("t [s]")
ax2.legend()
save(fig, "regions.png")

# %% Joint positions and accelerations.
fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
for name in run["dof_names"]:
    ax1.plot(t, series[f"q_{name}"], label=name)
    ax2.plot(t, series[f"qdd_{name}"])
ax1.set_ylabel("q [rad]")
ax1.legend(fontsize=7)
ax2.set_ylabel("q̈ [rad/s²]")
ax2.set_xlabel("t [s]")
save(fig, "joints.png")

# %% The tool against its reference.
fig, ax = plt.subplots(figsize=(8, 3))
for axis in "xyz":
    ax.plot(t, series[f"tool_{axis}"], label=f"tool {axis}")
    ax.plot(t, series[f"ref_{axis}"], ls="--", c="gray")
ax.set_ylabel("m")
ax.set_xlabel("t [s]")
ax.legend()
save(fig, "tool.png")

for path in written:
    print(f"wrote {path}")
