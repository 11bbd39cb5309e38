#!/usr/bin/env bash
# One shard of a rave experiment, as one task of a Slurm job array: task i of an array over
# 1..N runs `RAVE experiment EXPERIMENT --shard i/N --out OUT/shard-i [RAVE_OPTION...]`.
#
#   sbatch --array=1-N --output=OUT/logs/shard-%a-job%A.out \
#     tools/slurm/shard.sbatch RAVE EXPERIMENT OUT N [RAVE_OPTION...]
#
# RAVE: the rave binary (a path the compute node can run), EXPERIMENT: the experiment file,
# OUT: the run's folder on a file system the nodes share, N: the number of shards (the array's
# size; the array may list only some of 1..N, e.g. --array=3 to rerun one shard), RAVE_OPTION:
# more options for every shard, e.g. --resume. tools/slurm/submit.sh writes this command for you.
# The task's exit status is rave's, so a failed shard fails its task and `afterok` holds the merge.
#SBATCH --job-name=rave-shard
#SBATCH --ntasks=1
set -euo pipefail

fail() {
  echo "rave-shard: $*" >&2
  exit 2
}

[ $# -ge 4 ] || fail "usage: shard.sbatch RAVE EXPERIMENT OUT N [RAVE_OPTION...] (got $# arguments)"
rave=$1 experiment=$2 out=$3 shards=$4
shift 4
[[ $shards =~ ^[1-9][0-9]*$ ]] || fail "N (shard count) must be a positive integer, got '$shards'"
task=${SLURM_ARRAY_TASK_ID:-}
[ -n "$task" ] || fail "SLURM_ARRAY_TASK_ID is not set: submit with sbatch --array=1-$shards"
[[ $task =~ ^[1-9][0-9]*$ ]] && [ "$task" -le "$shards" ] ||
  fail "array task id $task is outside 1..$shards (submit with --array=1-$shards)"

shard_out=$out/shard-$task
command=("$rave" experiment "$experiment" --shard "$task/$shards" --out "$shard_out" "$@")
echo "rave-shard: job ${SLURM_JOB_ID:-?} (array ${SLURM_ARRAY_JOB_ID:-?}) task $task/$shards" \
  "on $(hostname) at $(date -u +%Y-%m-%dT%H:%M:%SZ)"
echo "rave-shard: ${command[*]}"
status=0
"${command[@]}" || status=$?
echo "rave-shard: task $task/$shards exit status $status at $(date -u +%Y-%m-%dT%H:%M:%SZ)"
exit "$status"
