#!/usr/bin/env bash
# bench_experiment.sh [BUILD_DIR] [REPEATS] [EXPERIMENT]: what crash isolation and sharding cost
# on an experiment (default configs/experiments/paper.toml; docs/benchmarking.md).
#  1. isolation: the experiment REPEATS times (default 3) in-process and with --isolate,
#     alternating so that both see the same machine load; the median wall time and CPU time
#     (user + sys of rave and its worker processes) of each, and the ratios;
#  2. sharding: the experiment as 4 shards (one after another) + rave experiment merge, compared
#     with the one-process run: results.csv without the timing columns, every estimates file
#     without runtime_us, every truth file. Prints "shards: identical" or the differences.
# Run from the repository root; writes only under a mktemp -d folder, removed at the end.
set -euo pipefail
build=${1:-build}
repeats=${2:-3}
experiment=${3:-configs/experiments/paper.toml}
rave=$build/bin/rave
[ -x "$rave" ] || { echo "bench_experiment: no $rave (build first)" >&2; exit 2; }
work=$(mktemp -d "${TMPDIR:-/tmp}/rave-bench-experiment.XXXXXX")
trap 'rm -rf "$work"' EXIT

# run OUT [OPTION...]: one run; appends "wall cpu" to $work/times-<mode>.
run() {
  local out=$1 mode=${2:-plain}
  shift
  rm -rf "$out"
  /usr/bin/time -f "%e %U %S" -o "$work/time" "$rave" experiment "$experiment" --out "$out" "$@" \
    2> /dev/null
  awk '{ printf "%.2f %.2f\n", $1, $2 + $3 }' "$work/time" >> "$work/times-${mode#--}"
}

median() { sort -n | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

echo "bench_experiment: $experiment, $repeats runs each, load average $(cut -d' ' -f1-3 /proc/loadavg)"
for ((i = 1; i <= repeats; i++)); do
  run "$work/plain"
  run "$work/isolated" --isolate
done
for mode in plain isolate; do
  wall=$(cut -d' ' -f1 "$work/times-$mode" | median)
  cpu=$(cut -d' ' -f2 "$work/times-$mode" | median)
  echo "$mode: median wall $wall s, median cpu $cpu s (runs: $(cut -d' ' -f1 "$work/times-$mode" | tr '\n' ' '))"
  eval "${mode}_wall=$wall ${mode}_cpu=$cpu"
done
awk -v pw="$plain_wall" -v iw="$isolate_wall" -v pc="$plain_cpu" -v ic="$isolate_cpu" \
  'BEGIN { printf "isolation: wall %+.1f %%, cpu %+.1f %%\n", 100 * (iw / pw - 1), 100 * (ic / pc - 1) }'

# results.csv as tools/compare-outputs.sh diff compares it: the timing columns dropped.
untimed() { tools/compare-outputs.sh filter "$1"; }

for i in 1 2 3 4; do
  "$rave" experiment "$experiment" --shard "$i/4" --out "$work/shard-$i" 2> /dev/null
done
"$rave" experiment merge "$work"/shard-{1,2,3,4} --out "$work/merged" 2> /dev/null
differences=0
cmp -s <(untimed "$work/plain/results.csv") <(untimed "$work/merged/results.csv") ||
  { echo "shards: results.csv differs"; differences=1; }
for file in "$work/plain/estimates/"*.csv; do
  cmp -s <(cut -d, -f1-10 "$file") <(cut -d, -f1-10 "$work/merged/estimates/${file##*/}") ||
    { echo "shards: estimates ${file##*/} differ"; differences=1; }
done
diff -rq "$work/plain/truth" "$work/merged/truth" > /dev/null || { echo "shards: truth differs"; differences=1; }
[ "$differences" = 0 ] && echo "shards: identical ($(ls "$work/plain/estimates" | wc -l) estimates files," \
  "results.csv without timing; 4 shards of $(for i in 1 2 3 4; do ls "$work/shard-$i/cells" | wc -l; done | tr '\n' ' ')cells)"
exit "$differences"
