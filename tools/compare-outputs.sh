#!/usr/bin/env bash
# tools/compare-outputs.sh: proves that a change leaves rave's outputs as they were.
#
#   tools/compare-outputs.sh make REPO BUILD OUTDIR
#       Writes the outputs of REPO's configs run by BUILD's `rave` into OUTDIR (emptied first):
#       every recorded sequence under the data folder (each folder holding a scans.csv, and the
#       TI bag) x every configs/paper/*.toml and configs/default.toml, `rave estimate --stats`,
#       as OUTDIR/<config>__<sequence>.csv with the runtime_us column dropped; and the paper
#       experiment (configs/experiments/paper.toml, run from REPO) in OUTDIR/paper_exp.
#   tools/compare-outputs.sh diff REF NEW
#       Compares two such folders, timing aside (runtime_us, median_us, p95_us, mean_us, wall_s
#       columns and keys, also in the cell records and shard.toml, whose input hashes are left
#       out too, the [µs] columns and the run time of results.md). Prints `identical` and exits
#       0, or prints each differing, missing or extra file and exits 1.
#   tools/compare-outputs.sh filter FILE
#       Prints one file as `diff` compares it (the timing columns, keys and cells dropped): what
#       the Slurm check and test and tools/bench_experiment.sh compare a merged run's results by.
#
# The data folder is $RAVE_SHARED_DATA, else REPO/../shared/data (the shared recorded data, its
# README.md). A refactor is byte-identical when `make` with the build before it and `make` with
# the build after it give folders `diff` calls identical (docs/benchmarking.md).
set -euo pipefail

usage() {
  sed -n '2,17p' "$0" >&2
  exit 2
}

# The Python side: `filter FILE` prints a file as diff sees it; `diff REF NEW` compares two trees.
# Timing is the columns (CSV), keys (JSON) and cells (Markdown) that measure time, not results.
outputs_py() {
  python3 - "$@" << 'PY'
import csv, io, json, os, re, sys
TIMING = {"runtime_us", "median_us", "p95_us", "mean_us", "wall_s"}
INPUT_HASHES = {"hash", "fingerprint"}

def filtered(path):
    if path.endswith(".csv"):
        # Fields joined as read, unquoted: only compared, and so equal to files written that way.
        rows = list(csv.reader(open(path, newline="")))
        keep = [i for i, c in enumerate(rows[0] if rows else []) if c not in TIMING]
        return "".join(",".join(r[i] for i in keep if i < len(r)) + "\n" for r in rows)
    if path.endswith(".json"):
        def strip(node):
            if isinstance(node, dict):
                return {k: strip(v) for k, v in node.items() if k not in TIMING}
            if isinstance(node, list):
                return [strip(v) for v in node]
            return node
        return json.dumps(strip(json.load(open(path))), indent=1, sort_keys=True)
    if path.endswith(".md"):
        out, drop = [], []  # drop: the timing columns of the current table
        for line in open(path, encoding="utf-8"):
            line = re.sub(r" in [0-9.]+ s\.", " in (time) s.", line.rstrip("\n"))
            if line.startswith("|"):
                cells = line.split("|")
                if not set(line) <= set("|-: ") and not drop and "[µs]" in line:
                    drop = [i for i, c in enumerate(cells) if "[µs]" in c]
                line = "|".join(c for i, c in enumerate(cells) if i not in drop)
            else:
                drop = []
            out.append(line + "\n")
        return "".join(out)
    if path.endswith(".toml"):
        # An experiment's cell records and shard manifest: their timing keys, one per line, and
        # the input hashes (`hash`, `fingerprint`), which cover the executable's and the plugins'
        # bytes and so change with any rebuild that leaves every result as it was.
        return "".join(line for line in open(path, encoding="utf-8")
                       if line.split("=", 1)[0].strip() not in TIMING | INPUT_HASHES)
    return open(path, encoding="utf-8", errors="replace").read()

def files(root):
    return {os.path.relpath(os.path.join(d, f), root) for d, _, names in os.walk(root) for f in names}

if sys.argv[1] == "filter":
    sys.stdout.write(filtered(sys.argv[2]))
    sys.exit(0)
ref, new = sys.argv[2], sys.argv[3]
a, b = files(ref), files(new)
bad = [f"extra: {f}" for f in sorted(b - a)] + [f"missing: {f}" for f in sorted(a - b)]
for f in sorted(a & b):
    x, y = os.path.join(ref, f), os.path.join(new, f)
    if open(x, "rb").read() != open(y, "rb").read() and filtered(x) != filtered(y):
        bad.append(f"differs: {f}")
print("\n".join(bad) if bad else "identical")
sys.exit(1 if bad else 0)
PY
}

make_outputs() {
  local repo build out data rave
  repo=$(cd "$1" && pwd)
  build=$(cd "$2" && pwd)
  out=$3
  data=${RAVE_SHARED_DATA:-$repo/../shared/data}
  rave=$build/bin/rave
  [ -x "$rave" ] || { echo "compare-outputs: $rave: expected the rave binary, found none" >&2; exit 2; }
  [ -d "$data" ] || { echo "compare-outputs: $data: expected the shared data folder, found none (set RAVE_SHARED_DATA)" >&2; exit 2; }
  data=$(cd "$data" && pwd -P)
  rm -rf "$out"
  mkdir -p "$out"
  out=$(cd "$out" && pwd)

  # Each sequence as `name|--scans SPEC [options]`, the name its path below the data folder.
  local sequences=() dir bag name
  while IFS= read -r dir; do
    name=${dir#"$data"/}
    sequences+=("${name//\//_}|$dir")
  done < <(find -L "$data" -name scans.csv -printf '%h\n' | sort)
  # The TI bag: its scans are the PointCloud2 topic with the ti_mmwave field layout (README.md).
  while IFS= read -r bag; do
    sequences+=("ti|$bag --topic /ti_mmwave/radar_scan_pcl --fields ti_mmwave")
  done < <(find -L "$data" -path '*ti_mmwave*' -name '*.bag' | sort)
  [ ${#sequences[@]} -gt 0 ] || { echo "compare-outputs: $data: no recorded sequence found" >&2; exit 2; }

  local config entry spec
  for config in "$repo"/configs/paper/*.toml "$repo"/configs/default.toml; do
    for entry in "${sequences[@]}"; do
      name=${entry%%|*}
      spec=${entry#*|}
      # shellcheck disable=SC2086 # spec holds the path and the bag's options
      "$rave" estimate --config "$config" --scans $spec --stats --quiet --out "$out/run.csv"
      outputs_py filter "$out/run.csv" > "$out/$(basename "$config" .toml)__$name.csv"
    done
  done
  rm -f "$out/run.csv"
  # Run from the repository: the experiment's paths are relative to it.
  local log
  log=$(mktemp "${TMPDIR:-/tmp}/compare-outputs.XXXXXX")
  (cd "$repo" && "$rave" experiment configs/experiments/paper.toml --out "$out/paper_exp" \
    > "$log" 2>&1) || { cat "$log" >&2; rm -f "$log"; exit 1; }
  rm -f "$log"
  echo "compare-outputs: $(find "$out" -type f | wc -l) files in $out"
}

diff_outputs() {
  [ -d "$1" ] && [ -d "$2" ] || usage
  outputs_py diff "$1" "$2"
}

[ $# -ge 1 ] || usage
case $1 in
  make) [ $# = 4 ] || usage; make_outputs "$2" "$3" "$4" ;;
  diff) [ $# = 3 ] || usage; diff_outputs "$2" "$3" ;;
  filter) [ $# = 2 ] && [ -f "$2" ] || usage; outputs_py filter "$2" ;;
  *) usage ;;
esac
