#!/usr/bin/env bash
# scripts_test.sh SOURCE_DIR RAVE: tools/slurm/'s argument checks and exit statuses, without a
# cluster (runs anywhere): the sbatch scripts are run directly with the variables Slurm would set,
# with the real rave on a one-cell experiment; submit.sh with arguments it must refuse before
# calling sbatch.
set -euo pipefail
src=$1 rave=$2
slurm=$src/tools/slurm
work=$(mktemp -d "${TMPDIR:-/tmp}/rave-slurm-scripts.XXXXXX")
trap 'rm -rf "$work"' EXIT
cat > "$work/experiment.toml" << TOML
[[pipeline]]
name = "ransac_ls"
config = "$src/configs/default.toml"
[[sequence]]
name = "car2d"
path = "synthetic:automotive_2d:scans=10"
TOML

fail() {
  echo "scripts_test: FAILED: $*" >&2
  exit 1
}
# expect STATUS MESSAGE COMMAND...: COMMAND exits with STATUS and prints MESSAGE (on either stream).
expect() {
  local status=$1 message=$2 actual=0 output
  shift 2
  output=$("$@" 2>&1) || actual=$?
  [ "$actual" -eq "$status" ] || fail "$* exited $actual, expected $status; output: $output"
  grep -qF -- "$message" <<< "$output" || fail "$* did not print '$message'; output: $output"
  echo "scripts_test: ok: exit $status, '$message'"
}

shard() { "$slurm/shard.sbatch" "$rave" "$work/experiment.toml" "$work/out" "$@"; }
expect 2 "usage: shard.sbatch" shard
expect 2 "must be a positive integer, got 'four'" shard four
expect 2 "SLURM_ARRAY_TASK_ID is not set" env -u SLURM_ARRAY_TASK_ID "$slurm/shard.sbatch" \
  "$rave" "$work/experiment.toml" "$work/out" 4
expect 2 "array task id 5 is outside 1..4" env SLURM_ARRAY_TASK_ID=5 "$slurm/shard.sbatch" \
  "$rave" "$work/experiment.toml" "$work/out" 4
# One cell in 2 shards: shard 1 is empty, shard 2 runs it.
expect 0 "task 2/2 exit status 0" env SLURM_ARRAY_TASK_ID=2 "$slurm/shard.sbatch" \
  "$rave" "$work/experiment.toml" "$work/out" 2 --resume
grep -q '^shard = "2/2"$' "$work/out/shard-2/shard.toml" || fail "shard 2 wrote no shard.toml of 2/2"
[ -f "$work/out/shard-2/cells/ransac_ls__car2d.toml" ] || fail "shard 2 did not run its cell"
expect 1 "task 1/2 exit status 1" env SLURM_ARRAY_TASK_ID=1 "$slurm/shard.sbatch" \
  "$rave" "$work/none.toml" "$work/out" 2

expect 2 "usage: merge.sbatch" "$slurm/merge.sbatch" "$rave" "$work/out"
expect 2 "missing shard folders (did every shard run?): $work/out/shard-1 $work/out/shard-3" \
  "$slurm/merge.sbatch" "$rave" "$work/out" 3
mkdir -p "$work/out/shard-1"
expect 1 "$work/out/shard-1: expected an output folder of rave experiment" \
  "$slurm/merge.sbatch" "$rave" "$work/out" 2

expect 2 "usage: submit.sh" "$slurm/submit.sh" "$work/experiment.toml" "$work/run"
expect 2 "unknown option '--shards'" "$slurm/submit.sh" --shards 4
expect 2 "must be a positive integer, got '0'" \
  "$slurm/submit.sh" --rave "$rave" "$work/experiment.toml" "$work/run" 0
expect 2 "experiment file '$work/none.toml' does not exist" \
  "$slurm/submit.sh" --rave "$rave" "$work/none.toml" "$work/run" 4
expect 2 "rave binary '$work/experiment.toml' is not an executable file" \
  "$slurm/submit.sh" --rave "$work/experiment.toml" "$work/experiment.toml" "$work/run" 4
expect 2 "no 'no-such-rave' on PATH" \
  "$slurm/submit.sh" --rave no-such-rave "$work/experiment.toml" "$work/run" 4
expect 2 "--tasks 'all' is not a list" \
  "$slurm/submit.sh" --rave "$rave" --tasks all "$work/experiment.toml" "$work/run" 4
expect 2 "unexpected argument '--resume' after N" \
  "$slurm/submit.sh" --rave "$rave" "$work/experiment.toml" "$work/run" 4 --resume
[ ! -e "$work/run" ] || fail "a refused submit.sh created $work/run"
echo "scripts_test: passed"
