#!/usr/bin/env bash
# The merge of a sharded rave experiment: runs
#   RAVE experiment merge OUT/shard-1 ... OUT/shard-N --out OUT/merged
# after the shard array has succeeded. Submit it with a dependency on the array:
#
#   sbatch --dependency=afterok:ARRAY_JOB_ID --kill-on-invalid-dep=yes \
#     --output=OUT/logs/merge-job%j.out tools/slurm/merge.sbatch RAVE OUT N
#
# afterok on an array waits for every task and holds the merge unless all of them exit 0;
# --kill-on-invalid-dep=yes then cancels it instead of leaving it pending for ever.
# The shard folders are listed 1..N, not globbed, so a missing shard is an error here and a stale
# folder from an earlier run with another N is not merged in.
#SBATCH --job-name=rave-merge
#SBATCH --ntasks=1
set -euo pipefail

fail() {
  echo "rave-merge: $*" >&2
  exit 2
}

[ $# -eq 3 ] || fail "usage: merge.sbatch RAVE OUT N (got $# arguments)"
rave=$1 out=$2 shards=$3
[[ $shards =~ ^[1-9][0-9]*$ ]] || fail "N (shard count) must be a positive integer, got '$shards'"

shard_dirs=()
missing=()
for ((i = 1; i <= shards; i++)); do
  shard_dirs+=("$out/shard-$i")
  [ -d "$out/shard-$i" ] || missing+=("$out/shard-$i")
done
[ ${#missing[@]} -eq 0 ] || fail "missing shard folders (did every shard run?): ${missing[*]}"

command=("$rave" experiment merge "${shard_dirs[@]}" --out "$out/merged")
echo "rave-merge: job ${SLURM_JOB_ID:-?} on $(hostname) at $(date -u +%Y-%m-%dT%H:%M:%SZ)"
echo "rave-merge: ${command[*]}"
status=0
"${command[@]}" || status=$?
echo "rave-merge: exit status $status at $(date -u +%Y-%m-%dT%H:%M:%SZ)"
exit "$status"
