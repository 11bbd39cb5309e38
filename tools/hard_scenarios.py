#!/usr/bin/env python3
"""The hard synthetic scenarios against their oracle: one markdown row per config and scenario.

For each scenario, writes the truth and the oracle once (`rave estimate --truth-out
--oracle-out`), runs every config on it and scores it with `rave eval --oracle --json`. The
docs' "Hard scenarios" tables are this script's output. Usage:

  tools/hard_scenarios.py --rave build/bin/rave [--configs configs/default.toml ...]
  tools/hard_scenarios.py --rave build/bin/rave --catastrophic configs/default.toml
"""
import argparse
import glob
import json
import math
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENARIOS = ["hard_handheld_3d", "hard_vehicle_3d", "hard_crowd_3d", "hard_automotive_2d"]


def default_configs():
    return ([os.path.join(ROOT, "configs/default.toml")] +
            sorted(glob.glob(os.path.join(ROOT, "configs/paper/*.toml"))) +
            sorted(glob.glob(os.path.join(ROOT, "configs/experiments/pipelines/*.toml"))))


def run(args):
    result = subprocess.run(args, capture_output=True, text=True)
    if result.returncode != 0:
        sys.exit(f"{' '.join(args)} failed:\n{result.stderr}")
    return result.stdout


def estimate(rave, config, scenario, out, extra=()):
    run([rave, "estimate", "--config", config, "--scans", "synthetic:" + scenario, "--out", out,
         "--quiet", *extra])


def cell(value, fmt="{:.2f}", scale=1.0):
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "n/a"
    return fmt.format(scale * value)


def score(rave, estimates, truth, oracle):
    return json.loads(run([rave, "eval", "--estimates", estimates, "--truth", truth, "--oracle",
                           oracle, "--json"]))


def catastrophic_scans(estimates, truth, oracle):
    """The stamps, errors and oracle errors of default's catastrophic scans."""
    import csv
    def rows(path):
        with open(path) as f:
            return {round(float(r["stamp"]), 6): r for r in csv.DictReader(f)}
    e, t, o = rows(estimates), rows(truth), rows(oracle)
    out = []
    for stamp, r in sorted(e.items()):
        if r["status"] not in ("ok", "zero_velocity") or stamp not in o or o[stamp]["status"] != "ok":
            continue
        v = [float(r[k]) for k in ("vx", "vy", "vz")]
        vt = [float(t[stamp][k]) for k in ("vx", "vy", "vz")]
        vo = [float(o[stamp][k]) for k in ("vx", "vy", "vz")]
        err = math.dist(v, vt)
        oerr = math.dist(vo, vt)
        if err > 0.3 and err > 5 * oerr:
            out.append((stamp, err, oerr, r["inliers"], r["points"]))
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--rave", required=True)
    parser.add_argument("--configs", nargs="*")
    parser.add_argument("--catastrophic", help="list this config's catastrophic scans instead")
    args = parser.parse_args()
    configs = args.configs or default_configs()
    with tempfile.TemporaryDirectory() as tmp:
        for scenario in SCENARIOS:
            truth, oracle = os.path.join(tmp, scenario + ".truth"), os.path.join(tmp, scenario + ".oracle")
            estimate(args.rave, configs[0], scenario, os.path.join(tmp, "first.csv"),
                     ["--truth-out", truth, "--oracle-out", oracle])
            if args.catastrophic:
                out = os.path.join(tmp, "c.csv")
                estimate(args.rave, args.catastrophic, scenario, out)
                for stamp, err, oerr, inl, pts in catastrophic_scans(out, truth, oracle):
                    print(f"{scenario} t={stamp:.3f} |e|={err:.3f} oracle={oerr:.3f} inliers={inl}/{pts}")
                continue
            print(f"\n### {scenario}\n")
            print("| config | RMSE \\|e\\| / oracle | vx | vy | vz | catastrophic | coverage | mean NEES (dof) |")
            print("|---|---|---|---|---|---|---|---|")
            for config in configs:
                out = os.path.join(tmp, "e.csv")
                estimate(args.rave, config, scenario, out)
                s = score(args.rave, out, truth, oracle)
                o = s["oracle"]
                r = o["ratio"]
                name = os.path.relpath(config, ROOT)
                print(f"| {name} | {cell(r['norm'])} ({cell(o['norm_rmse'], '{:.3f}')} vs "
                      f"{cell(o['oracle_norm_rmse'], '{:.3f}')} m/s) | {cell(r['vx'])} | {cell(r['vy'])} | "
                      f"{cell(r['vz'])} | {cell(o['catastrophic_rate'], scale=100)} % ({o['catastrophic']}) | "
                      f"{cell(s['coverage'], '{:.1f}', 100)} % | {cell(o['mean_nees'])} ({o['dof']}) |")


if __name__ == "__main__":
    main()
