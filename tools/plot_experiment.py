#!/usr/bin/env python3
"""Figures for a `rave experiment` output folder (matplotlib, Agg backend: no display needed).

    python3 tools/plot_experiment.py DIR [--pipelines a,b,c] [--sequences s1,s2]

Reads DIR/results.json, the per-run estimates under DIR/estimates/ and the truth under DIR/truth/,
and writes under DIR/plots/:
  velocity_<sequence>.png    vx, vy (and vz for 3-D data) of the chosen pipelines against the
                             truth over time (emitted estimates only)
  errors_<sequence>.png      histograms of the per-axis error of each chosen pipeline
  time_vs_detections.png     time per scan against detections per scan, every run of the
                             chosen pipelines
With an odometry table (DIR/odometry.csv, the experiment's [[rig]]s), also:
  trajectory_<rig>.png       from above: the truth's path and each chosen pipeline's
                             dead-reckoned trajectories (each fusion, and with the gyro; beside
                             them the first chosen pipeline's single radars), each started at
                             the truth's pose at its first stamp
The chosen pipelines are --pipelines, else the experiment's [plots] pipelines, else the first three.
`rave experiment --plots` runs this script.
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def interpolate(truth, stamp):
    """Linear interpolation of the truth rows (sorted by stamp); None outside their span."""
    if not truth or stamp < truth[0][0] or stamp > truth[-1][0]:
        return None
    lo, hi = 0, len(truth) - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if truth[mid][0] <= stamp:
            lo = mid
        else:
            hi = mid
    t0, v0 = truth[lo]
    t1, v1 = truth[hi]
    a = 0.0 if t1 == t0 else (stamp - t0) / (t1 - t0)
    return [(1 - a) * x0 + a * x1 for x0, x1 in zip(v0, v1)]


def safe(name):
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in name)


def read_tum(path):
    """(stamp, x, y, yaw) per pose of a TUM file (planar: the yaw from qz, qw)."""
    poses = []
    with open(path) as f:
        for line in f:
            fields = line.split()
            if not fields or fields[0].startswith("#"):
                continue
            t, x, y, qz, qw = (float(fields[k]) for k in (0, 1, 2, 6, 7))
            poses.append((t, x, y, 2.0 * math.atan2(qz, qw)))
    return poses


def pose_at(poses, stamp):
    """The pose interpolated at stamp (yaw along the shorter arc); None outside the poses."""
    p = interpolate([(t, [x, y, math.cos(a), math.sin(a)]) for t, x, y, a in poses], stamp)
    return None if p is None else (p[0], p[1], math.atan2(p[3], p[2]))


def anchored(poses, start):
    """The trajectory moved so that its first pose is `start` (x, y, yaw)."""
    t0, x0, y0, a0 = poses[0]
    c, s = math.cos(start[2] - a0), math.sin(start[2] - a0)
    return [(start[0] + c * (x - x0) - s * (y - y0), start[1] + s * (x - x0) + c * (y - y0))
            for _, x, y, _ in poses]


def plot_odometry(directory, out_dir, chosen):
    """trajectory_<rig>.png per rig of DIR/odometry.csv; returns the number of figures."""
    rows = read_csv(os.path.join(directory, "odometry.csv"))
    pipelines = list(dict.fromkeys(r["pipeline"] for r in rows if r["pipeline"]))
    chosen = [p for p in (chosen or pipelines[:3]) if p in pipelines]
    written = 0
    for rig in dict.fromkeys(r["rig"] for r in rows):
        truth = read_tum(os.path.join(directory, "odometry", f"{safe(rig)}__truth_poses.tum"))
        runs = [r for r in rows if r["rig"] == rig and r["pipeline"] in chosen]
        # The fused rows as estimated (the oracle and calibrated rows stay in the tables).
        fused = [r for r in runs if r["variant"].startswith("fused_")
                 and not r["variant"].endswith("_truthyaw") and "_calibrated" not in r["variant"]]
        singles = [r for r in runs if not r["variant"].startswith("fused_") and r["pipeline"] == chosen[0]]
        panels = [("fused", fused)]
        if singles:
            panels.append((f"single radars ({singles[0]['label']})", singles))
        fig, axes = plt.subplots(1, len(panels), figsize=(6.5 * len(panels), 6), squeeze=False)
        for ax, (title, panel_runs) in zip(axes[0], panels):
            ax.plot([p[1] for p in truth], [p[2] for p in truth], color="black", lw=2, label="truth")
            for r in panel_runs:
                stem = safe(f"{r['pipeline']}__{rig}__{r['variant']}")
                poses = read_tum(os.path.join(directory, "odometry", stem + ".tum"))
                start = pose_at(truth, poses[0][0]) if poses else None
                if start is None:
                    continue
                xy = anchored(poses, start)
                label = r["motion"] if len(chosen) == 1 or r in singles else f"{r['label']}: {r['motion']}"
                ax.plot([p[0] for p in xy], [p[1] for p in xy], lw=1,
                        ls="--" if r["yaw_from_gyro"] == "true" and r not in singles else "-",
                        label=f"{label} (t_rel 20 m {number(r['t_rel_20']):.2f} %)")
            ax.set_aspect("equal", adjustable="datalim")
            ax.set_xlabel("x [m]")
            ax.set_ylabel("y [m]")
            ax.set_title(title)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7, loc="best")
        fig.suptitle(f"{rig}: dead-reckoned trajectories against the truth (top view)")
        fig.tight_layout()
        fig.savefig(os.path.join(out_dir, f"trajectory_{safe(rig)}.png"), dpi=110)
        plt.close(fig)
        written += 1
    return written


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("dir", help="the --out folder of rave experiment")
    parser.add_argument("--pipelines", help="comma-separated pipeline names")
    parser.add_argument("--sequences", help="comma-separated sequence names (default: all with truth)")
    args = parser.parse_args()

    results_file = os.path.join(args.dir, "results.json")
    odometry_file = os.path.join(args.dir, "odometry.csv")
    if not os.path.exists(results_file) and not os.path.exists(odometry_file):
        sys.exit(f"plot_experiment: {results_file}: no such file (run rave experiment --out {args.dir} first)")
    out_dir = os.path.join(args.dir, "plots")
    os.makedirs(out_dir, exist_ok=True)
    written = 0
    if os.path.exists(odometry_file):
        written += plot_odometry(args.dir, out_dir, args.pipelines.split(",") if args.pipelines else None)
    if not os.path.exists(results_file):
        print(f"plot_experiment: {written} figures -> {out_dir}", file=sys.stderr)
        return
    with open(results_file) as f:
        results = json.load(f)
    all_pipelines = [p["name"] for p in results["pipelines"]]
    labels = {p["name"]: p["label"] for p in results["pipelines"]}
    if args.pipelines:
        chosen = args.pipelines.split(",")
    else:
        chosen = results.get("plot_pipelines") or all_pipelines[:3]
    for p in chosen:
        if p not in all_pipelines:
            sys.exit(f"plot_experiment: unknown pipeline '{p}', expected one of {', '.join(all_pipelines)}")
    runs = {(r["pipeline"], r["sequence"]): r for r in results["runs"]}
    sequences = [s for s in results["sequences"] if s["truth"]]
    if args.sequences:
        wanted = args.sequences.split(",")
        sequences = [s for s in results["sequences"] if s["name"] in wanted]

    for sequence in sequences:
        name = sequence["name"]
        truth = []
        if sequence["truth"]:
            for row in read_csv(os.path.join(args.dir, sequence["truth"])):
                truth.append((number(row["stamp"]), [number(row["vx"]), number(row["vy"]), number(row["vz"])]))
        estimates = {}
        for p in chosen:
            run = runs.get((p, name))
            if run:
                estimates[p] = read_csv(os.path.join(args.dir, run["estimates"]))
        if not estimates:
            continue
        planar = all(row["sigma_vz"] == "" for rows in estimates.values() for row in rows
                     if row["status"] in ("ok", "zero_velocity"))
        axes_names = ["vx", "vy"] if planar else ["vx", "vy", "vz"]
        t0 = truth[0][0] if truth else min(number(r["stamp"]) for rows in estimates.values() for r in rows)

        fig, axes = plt.subplots(len(axes_names), 1, figsize=(10, 2.6 * len(axes_names)), sharex=True)
        for k, axis in enumerate(axes_names):
            ax = axes[k]
            if truth:
                ax.plot([t - t0 for t, _ in truth], [v[k] for _, v in truth], color="black", lw=1.5, label="truth")
            for p, rows in estimates.items():
                emitted = [r for r in rows if r["status"] in ("ok", "zero_velocity")]
                ax.plot([number(r["stamp"]) - t0 for r in emitted], [number(r[axis]) for r in emitted],
                        ".", ms=3, label=labels[p])
            ax.set_ylabel(f"{axis} [m/s]")
            ax.grid(alpha=0.3)
        axes[0].legend(fontsize=7, loc="best")
        axes[-1].set_xlabel("time [s]")
        fig.suptitle(f"{name}: radar velocity against the truth")
        fig.tight_layout()
        fig.savefig(os.path.join(out_dir, f"velocity_{safe(name)}.png"), dpi=110)
        plt.close(fig)
        written += 1

        if not truth:
            continue
        fig, axes = plt.subplots(1, len(axes_names), figsize=(4 * len(axes_names), 3.2))
        for k, axis in enumerate(axes_names):
            ax = axes[k]
            for p, rows in estimates.items():
                errors = []
                for r in rows:
                    if r["status"] not in ("ok", "zero_velocity"):
                        continue
                    v = interpolate(truth, number(r["stamp"]))
                    if v is not None:
                        errors.append(number(r[axis]) - v[k])
                finite = [e for e in errors if math.isfinite(e)]
                if finite:
                    limit = 1.0
                    ax.hist([max(-limit, min(limit, e)) for e in finite], bins=60, range=(-limit, limit),
                            histtype="step", label=labels[p])
            ax.set_xlabel(f"{axis} error [m/s] (clipped to +-1)")
            ax.set_yscale("log")
            ax.grid(alpha=0.3)
        axes[0].set_ylabel("scans")
        axes[0].legend(fontsize=7)
        fig.suptitle(f"{name}: error histograms")
        fig.tight_layout()
        fig.savefig(os.path.join(out_dir, f"errors_{safe(name)}.png"), dpi=110)
        plt.close(fig)
        written += 1

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for p in chosen:
        xs, ys = [], []
        for (rp, _), run in runs.items():
            if rp != p:
                continue
            for r in read_csv(os.path.join(args.dir, run["estimates"])):
                xs.append(number(r["points"]))
                ys.append(number(r["runtime_us"]))
        if xs:
            ax.plot(xs, ys, ".", ms=2, alpha=0.5, label=labels[p])
    ax.set_xlabel("detections per scan")
    ax.set_ylabel("time per scan [µs]")
    ax.set_yscale("log")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, markerscale=4)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "time_vs_detections.png"), dpi=110)
    plt.close(fig)
    written += 1
    print(f"plot_experiment: {written} figures -> {out_dir}", file=sys.stderr)


if __name__ == "__main__":
    main()
