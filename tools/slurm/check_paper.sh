#!/usr/bin/env bash
# check_paper.sh [RAVE] [EXPERIMENT]: runs an experiment (default configs/experiments/paper.toml)
# once in one process and once as a 4-task Slurm array + merge (tools/slurm/submit.sh) on a
# private single-node cluster (tests/slurm/cluster.sh: munged, slurmctld and slurmd on
# 127.0.0.1, state in a temporary folder, stopped by pid at the end), and compares the two
# outputs: results.csv and every estimates file, timing columns aside. Needs root and the
# slurm-wlm and munge packages; prints "check_paper: identical (N cells)" or what differs, and
# the wall time of both runs. Issue 13's "paper.toml as 4 Slurm array tasks + merge" check; it
# is not a ctest test because the paper experiment takes a minute on two cores.
set -euo pipefail
src=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
rave=$(readlink -f "${1:-$src/build/bin/rave}")
experiment=$(readlink -f "${2:-$src/configs/experiments/paper.toml}")
# shellcheck source=tests/slurm/cluster.sh
source "$src/tests/slurm/cluster.sh"
if reason=$(slurm_cluster_unavailable); then
  echo "check_paper: cannot start a cluster: $reason" >&2
  exit 2
fi
work=$(mktemp -d "${TMPDIR:-/tmp}/rave-check-paper.XXXXXX")
cleanup() {
  local status=$?
  slurm_cluster_stop || status=1
  rm -rf "$work"
  exit "$status"
}
trap cleanup EXIT
trap 'exit 143' TERM INT

# The experiment's relative paths are relative to the working folder it is run from.
cd "$(dirname "$experiment")"
start=$(date +%s)
"$rave" experiment "$experiment" --out "$work/one" 2> "$work/one.log"
one_s=$(($(date +%s) - start))

slurm_cluster_start
start=$(date +%s)
ids=$("$src/tools/slurm/submit.sh" --rave "$rave" "$experiment" "$work/slurm" 4)
array_id=$(sed -n 's/^array \([0-9]*\)$/\1/p' <<< "$ids")
merge_id=$(sed -n 's/^merge \([0-9]*\)$/\1/p' <<< "$ids")
slurm_wait_jobs 1200 "$array_id" "$merge_id"
slurm_s=$(($(date +%s) - start))

# results.csv as tools/compare-outputs.sh diff compares it: the timing columns dropped.
untimed_csv() { "$src/tools/compare-outputs.sh" filter "$1"; }

merged=$work/slurm/merged
[ -f "$merged/results.csv" ] || {
  echo "check_paper: the merge wrote no results.csv; logs: $(ls "$work/slurm/logs")" >&2
  cat "$work/slurm/logs/"* >&2
  exit 1
}
status=0
if ! diff <(untimed_csv "$work/one/results.csv") <(untimed_csv "$merged/results.csv") > /dev/null; then
  echo "check_paper: results.csv differs (timing aside)"
  status=1
fi
for file in "$work/one/estimates/"*.csv; do
  if ! cmp -s <(cut -d, -f1-10 "$file") <(cut -d, -f1-10 "$merged/estimates/${file##*/}"); then
    echo "check_paper: estimates ${file##*/} differ"
    status=1
  fi
done
cells=$(($(wc -l < "$work/one/results.csv") - 1))
[ "$status" = 0 ] && echo "check_paper: identical ($cells cells)"
echo "check_paper: one process ${one_s} s, 4 Slurm tasks + merge ${slurm_s} s"
exit "$status"
