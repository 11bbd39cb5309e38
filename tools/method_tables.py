#!/usr/bin/env python3
"""Markdown tables of rejectors and of solver x loss on the recorded sequences.

Runs `rave estimate --stats` and `rave eval --json` for each method and sequence and prints a
table; the docs' tables are this script's output. Usage:

  tools/method_tables.py rejectors --rave build/bin/rave --data ../shared/data
  tools/method_tables.py solvers   --rave build/bin/rave --data ../shared/data
"""
import argparse
import csv
import json
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RADARSCENES = ["radarscenes_108/radar1", "radarscenes_108/radar2",
               "radarscenes_108/radar3", "radarscenes_108/radar4"]

# The stages other than the method under test keep the paper's settings (as in
# paper/ransac_ls_filter.toml: filter on), so that rows differ only in the method.
BASE = """
[pipeline]
seed = 1
[{other}]
{other_table}
[{tested}]
{tested_table}
"""

REJECTORS = {
    "ransac (fixed count: 87 in 3-D, 41 in 2-D)": 'plugin = "ransac"\nadaptive = false',
    "ransac (adaptive)": 'plugin = "ransac"',
    "ransac (adaptive, LO, MSAC)": 'plugin = "ransac"\nlocal_optimization = true\nscore = "msac"',
    "ransac + prior rescue (paper/ransac_ls_filter.toml)":
        'plugin = "ransac"\nprior_max_deviation = 1.0\nprior_min_support = 0.3',
    "mlesac": 'plugin = "mlesac"',
    "mlesac + prior rescue": 'plugin = "mlesac"\nprior_max_deviation = 1.0\nprior_min_support = 0.3',
    "gnc (tls)": 'plugin = "gnc"',
    "gnc (gm)": 'plugin = "gnc"\nsurrogate = "gm"',
    "none": 'plugin = "none"',
}

LOSSES = {
    "l2": 'loss = "l2"',
    "truncated_l2": 'loss = "truncated_l2"\nloss_scale = 0.15',
    "cauchy": 'loss = "cauchy"\nloss_scale = 0.1',
    "huber": 'loss = "huber"\nloss_scale = 0.1',
    "geman_mcclure": 'loss = "geman_mcclure"\nloss_scale = 0.1',
    "welsch": 'loss = "welsch"\nloss_scale = 0.1',
    "barron a=1": 'loss = "barron"\nbarron_alpha = 1.0\nloss_scale = 0.1',
}
SOLVERS = ["bfgs", "ceres", "nlopt"]


def run(rave, config_text, sequence, data):
    with tempfile.TemporaryDirectory() as tmp:
        config = os.path.join(tmp, "method.toml")
        with open(config, "w") as f:
            f.write(config_text)
        estimates = os.path.join(tmp, "estimates.csv")
        scans = os.path.join(data, sequence)
        subprocess.run([rave, "estimate", "--quiet", "--stats", "--config", config, "--scans", scans,
                        "--out", estimates], check=True)
        result = subprocess.run([rave, "eval", "--json", "--estimates", estimates, "--truth",
                                 os.path.join(scans, "truth.csv")], check=True,
                                capture_output=True, text=True)
        summary = json.loads(result.stdout)
        with open(estimates) as f:
            rows = list(csv.DictReader(f))
        runtimes = [float(r["runtime_us"]) for r in rows if r["status"] != "failed"]
        iterations = [int(r["rejector_iterations"]) for r in rows if r["rejector_iterations"]]
        summary["median_us"] = statistics.median(runtimes) if runtimes else float("nan")
        summary["mean_iterations"] = statistics.mean(iterations) if iterations else float("nan")
        return summary


def rejector_table(rave, data):
    print("| rejector (+ ls) | " + " | ".join(s.split("/")[1] for s in RADARSCENES) + " |")
    print("|---|" + "---|" * len(RADARSCENES))
    for name, table in REJECTORS.items():
        cells = []
        for seq in RADARSCENES:
            s = run(rave, BASE.format(tested="rejector", tested_table=table, other="solver",
                                      other_table='plugin = "ls"'), seq, data)
            cells.append("%.3f / %.3f, %.1f %%, %.0f it, %.0f us" % (
                s["rmse"]["vx"], s["rmse"]["vy"], 100 * s["coverage"], s["mean_iterations"],
                s["median_us"]))
        print("| %s | %s |" % (name, " | ".join(cells)))
        sys.stdout.flush()


def solver_table(rave, data):
    seq = "radarscenes_108/radar3"
    print("| loss | " + " | ".join(SOLVERS) + " |")
    print("|---|" + "---|" * len(SOLVERS))
    for loss, loss_table in LOSSES.items():
        cells = []
        for solver in SOLVERS:
            s = run(rave, BASE.format(tested="solver", tested_table='plugin = "%s"\n%s' % (solver, loss_table),
                                      other="rejector", other_table='plugin = "ransac"'), seq, data)
            cells.append("%.4f / %.4f, %.0f us" % (s["rmse"]["vx"], s["rmse"]["vy"], s["median_us"]))
        print("| %s | %s |" % (loss, " | ".join(cells)))
        sys.stdout.flush()
    for closed in ["ls", "tls"]:
        s = run(rave, BASE.format(tested="solver", tested_table='plugin = "%s"' % closed,
                                  other="rejector", other_table='plugin = "ransac"'), seq, data)
        print("| l2 (closed form `%s`) | %.4f / %.4f, %.0f us | | |" % (
            closed, s["rmse"]["vx"], s["rmse"]["vy"], s["median_us"]))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("table", choices=["rejectors", "solvers"])
    parser.add_argument("--rave", default=os.path.join(ROOT, "build", "bin", "rave"))
    parser.add_argument("--data", default=os.path.join(ROOT, "..", "shared", "data"))
    args = parser.parse_args()
    if not os.path.isdir(args.data):
        sys.exit("method_tables: no data folder %s (the recorded sequences)" % args.data)
    (rejector_table if args.table == "rejectors" else solver_table)(args.rave, args.data)


if __name__ == "__main__":
    main()
