#!/usr/bin/env bash
# submit.sh: runs a rave experiment on Slurm as an array of N shards and a merge that waits for
# all of them (afterok). Prints the job ids, one a line:
#   array JOBID
#   merge JOBID
# Usage: tools/slurm/submit.sh [options] EXPERIMENT OUT N [-- RAVE_OPTION...]
#   EXPERIMENT       the experiment file (TOML)
#   OUT              the run's folder, on a file system every node sees; shards write
#                    OUT/shard-1..N, the merge OUT/merged, Slurm's logs go to OUT/logs
#   N                the number of shards (= array tasks), >= 1
#   RAVE_OPTION...   more options for every `rave experiment` shard call
# Options:
#   --rave PATH      the rave binary (default: $RAVE_BIN, else `rave` on PATH)
#   --resume         pass --resume to every shard: finished cells are kept, the rest rerun
#   --tasks LIST     submit only these array tasks (sbatch --array syntax: 3, 2,4, 1-3);
#                    the others' OUT/shard-i must already be complete. Default: 1-N
#   --sbatch ARG     one more sbatch option for both jobs (repeat it), e.g.
#                    --sbatch --partition=cpu --sbatch --time=02:00:00
# Paths are made absolute here, so the jobs run the same wherever their working folder is.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
fail() {
  echo "submit: $*" >&2
  exit 2
}

rave=${RAVE_BIN:-rave}
tasks=""
shard_options=()
sbatch_options=()
while [ $# -gt 0 ]; do
  case "$1" in
    --rave) [ $# -ge 2 ] || fail "--rave needs a path"; rave=$2; shift 2 ;;
    --resume) shard_options+=(--resume); shift ;;
    --tasks) [ $# -ge 2 ] || fail "--tasks needs a list"; tasks=$2; shift 2 ;;
    --sbatch) [ $# -ge 2 ] || fail "--sbatch needs an option"; sbatch_options+=("$2"); shift 2 ;;
    --) break ;;
    -*) fail "unknown option '$1' (see the usage at the top of $0)" ;;
    *) break ;;
  esac
done
[ $# -ge 3 ] || fail "usage: submit.sh [options] EXPERIMENT OUT N [-- RAVE_OPTION...]"
experiment=$1 out=$2 shards=$3
shift 3
if [ $# -gt 0 ]; then
  [ "$1" = -- ] || fail "unexpected argument '$1' after N (rave options go after --)"
  shift
  shard_options+=("$@")
fi

[[ $shards =~ ^[1-9][0-9]*$ ]] || fail "N (shard count) must be a positive integer, got '$shards'"
[ -f "$experiment" ] || fail "experiment file '$experiment' does not exist"
experiment=$(realpath "$experiment")
if [[ $rave != */* ]]; then
  found=$(command -v "$rave") || fail "no '$rave' on PATH: give the binary with --rave PATH"
  rave=$found
fi
[ -x "$rave" ] || fail "rave binary '$rave' is not an executable file"
rave=$(realpath "$rave")
[[ -z $tasks || $tasks =~ ^[0-9,-]+$ ]] || fail "--tasks '$tasks' is not a list like 3, 2,4 or 1-3"
tasks=${tasks:-1-$shards}

mkdir -p "$out/logs"
out=$(realpath "$out")

# sbatch --parsable prints "JOBID" or "JOBID;CLUSTER".
submit() {
  local id
  id=$(sbatch --parsable "${sbatch_options[@]}" "$@") || fail "sbatch $* failed"
  echo "${id%%;*}"
}

array_id=$(submit --array="$tasks" --output="$out/logs/shard-%a-job%A.out" \
  "$here/shard.sbatch" "$rave" "$experiment" "$out" "$shards" "${shard_options[@]}")
echo "array $array_id"
merge_id=$(submit --dependency="afterok:$array_id" --kill-on-invalid-dep=yes \
  --output="$out/logs/merge-job%j.out" "$here/merge.sbatch" "$rave" "$out" "$shards")
echo "merge $merge_id"
