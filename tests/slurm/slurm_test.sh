#!/usr/bin/env bash
# slurm_test.sh SOURCE_DIR: tools/slurm/ on a real single-node Slurm cluster (cluster.sh).
#  1. a 4-shard array + merge: every task runs its shard once (i/4 by task i), the merge runs
#     after all of them with the 4 shard folders in order;
#  2. the same with shard 3 failing: its task fails with the shard's exit status and the merge
#     never runs (afterok, cancelled as never satisfiable); 1 and 2 run concurrently;
#  3. resume of run 2: resubmitting task 3 with --resume reruns only shard 3, then merges.
# Then the cluster is stopped and none of its daemons may be left. Exit 77 (skip) where no
# cluster can be started (not root, Slurm or munge missing).
#
# The rave the scripts call: RAVE_FOR_SLURM, by default fake_rave.sh (a stand-in that takes the
# same command lines and logs each call). Point it at the real rave once `rave experiment
# --shard/merge` exist (see docs/cluster.md).
set -euo pipefail
src=$1
# shellcheck source=tests/slurm/cluster.sh
source "$src/tests/slurm/cluster.sh"
if reason=$(slurm_cluster_unavailable); then
  echo "slurm_test: SKIP: $reason"
  exit 77
fi
rave=${RAVE_FOR_SLURM:-$src/tests/slurm/fake_rave.sh}
submit=$src/tools/slurm/submit.sh
wait_seconds=60

step() { echo "slurm_test: $*"; }
fail() {
  echo "slurm_test: FAILED: $*" >&2
  exit 1
}
work=$(mktemp -d "${TMPDIR:-/tmp}/rave-slurm-test.XXXXXX")
cleanup() {
  local status=$?
  slurm_cluster_stop || status=1
  rm -rf "$work"
  exit "$status"
}
trap cleanup EXIT
trap 'exit 143' TERM INT # so that ctest's or a user's interrupt still stops the cluster

# submit_run NAME [submit.sh options...]: submits a 4-shard run into $work/NAME, logging the
# fake's calls to $work/NAME.calls; sets array_id and merge_id.
submit_run() {
  local name=$1 ids
  shift
  ids=$(FAKE_RAVE_CALLS=$work/$name.calls "$submit" --rave "$rave" "$@" \
    "$work/experiment.toml" "$work/$name" 4) || fail "submit.sh for $name failed"
  array_id=$(sed -n 's/^array \([0-9]*\)$/\1/p' <<< "$ids")
  merge_id=$(sed -n 's/^merge \([0-9]*\)$/\1/p' <<< "$ids")
  [ -n "$array_id" ] && [ -n "$merge_id" ] || fail "submit.sh printed no job ids: $ids"
}

# "TASK STATE EXITCODE" per array task of JOBID (sorted by task), or "- STATE EXITCODE" for a job.
job_states() {
  scontrol -o show job "$1" | awk '{
    task = "-"
    for (i = 1; i <= NF; i++) {
      split($i, pair, "=")
      if (pair[1] == "ArrayTaskId") task = pair[2]
      else if (pair[1] == "JobState") state = pair[2]
      else if (pair[1] == "ExitCode") code = pair[2]
    }
    print task, state, code
  }' | sort -n
}

expect_equal() { # WHAT EXPECTED ACTUAL
  [ "$2" = "$3" ] || fail "$1: expected
$2
got
$3"
}

# Every shard i in SHARDS ran exactly once in run NAME as array task i, with resume flag RESUME.
expect_shards_ran_once() {
  local name=$1 resume=$2 shard line runs calls
  shift 2
  mapfile -t calls < "$work/$name.calls"
  for shard in "$@"; do
    runs=()
    for line in "${calls[@]}"; do
      [[ $line != "shard $shard/"* ]] || runs+=("$line")
    done
    [ ${#runs[@]} -eq 1 ] ||
      fail "$name: shard $shard ran ${#runs[@]} times, expected once: ${runs[*]}"
    [[ ${runs[0]} == "shard $shard/4 task=$shard resume=$resume "* ]] ||
      fail "$name: shard $shard ran as '${runs[0]}', expected $shard/4 by task $shard," \
        "resume=$resume"
  done
}

# The merge of run NAME ran once, over shard-1..4 in order, after every shard had ended.
expect_merged_after_shards() {
  local name=$1 merges start last_end
  merges=$(grep '^merge ' "$work/$name.calls" || true)
  expect_equal "$name: merge calls" \
    "merge $work/$name/shard-1 $work/$name/shard-2 $work/$name/shard-3 $work/$name/shard-4" \
    "${merges% start_ns=*}"
  start=${merges##*start_ns=}
  last_end=$(sed -n 's/^shard .* end_ns=\([0-9]*\)$/\1/p' "$work/$name.calls" | sort -n | tail -n 1)
  [ "$start" -gt "$last_end" ] ||
    fail "$name: merge started at $start ns, before the last shard ended ($last_end ns)"
  expect_equal "$name: merged.txt" \
    "$(for i in 1 2 3 4; do echo "shard $i/4 of $work/experiment.toml"; done)" \
    "$(cat "$work/$name/merged/merged.txt")"
}

expect_log_line() { # FILE TEXT
  grep -q -- "$2" "$1" 2> /dev/null || fail "no line '$2' in the log $1"
}

step "start the cluster"
slurm_cluster_start
echo "rave experiment file (read by the stand-in only for its name)" > "$work/experiment.toml"

step "submit a 4-shard run and a 4-shard run whose shard 3 fails"
submit_run ok
ok_array=$array_id ok_merge=$merge_id
FAKE_RAVE_FAIL_SHARD=3 submit_run failing
failing_array=$array_id failing_merge=$merge_id
slurm_wait_jobs "$wait_seconds" "$ok_array" "$ok_merge" "$failing_array" "$failing_merge"

step "run ok: each task ran its shard once, the merge after all of them"
expect_equal "ok: array tasks" "$(printf '%s COMPLETED 0:0\n' 1 2 3 4)" "$(job_states "$ok_array")"
expect_equal "ok: merge job" "- COMPLETED 0:0" "$(job_states "$ok_merge")"
expect_shards_ran_once ok 0 1 2 3 4
expect_merged_after_shards ok
for i in 1 2 3 4; do
  expect_log_line "$work/ok/logs/shard-$i-job$ok_array.out" "task $i/4 exit status 0"
done
expect_log_line "$work/ok/logs/merge-job$ok_merge.out" "rave-merge: exit status 0"

step "run failing: task 3 failed with the shard's status 3, the merge never ran"
expect_equal "failing: array tasks" \
  "$(printf '1 COMPLETED 0:0\n2 COMPLETED 0:0\n3 FAILED 3:0\n4 COMPLETED 0:0')" \
  "$(job_states "$failing_array")"
expect_equal "failing: merge job" "- CANCELLED 0:0" "$(job_states "$failing_merge")"
scontrol -o show job "$failing_merge" | grep -q ' Reason=DependencyNeverSatisfied ' ||
  fail "failing: the merge was not cancelled for its dependency:" \
    "$(scontrol -o show job "$failing_merge")"
expect_shards_ran_once failing 0 1 2 4
grep -q '^shard 3/' "$work/failing.calls" && fail "failing: shard 3 logged a finished run"
grep -q '^merge ' "$work/failing.calls" && fail "failing: the merge ran after a failed shard"
[ ! -e "$work/failing/merged" ] || fail "failing: $work/failing/merged exists"
expect_log_line "$work/failing/logs/shard-3-job$failing_array.out" "task 3/4 exit status 3"

step "resume run failing: only task 3 again, with --resume, then the merge"
submit_run failing --resume --tasks 3
slurm_wait_jobs "$wait_seconds" "$array_id" "$merge_id"
expect_equal "resume: array task" "3 COMPLETED 0:0" "$(job_states "$array_id")"
expect_equal "resume: merge job" "- COMPLETED 0:0" "$(job_states "$merge_id")"
expect_shards_ran_once failing 0 1 2 4
expect_shards_ran_once failing 1 3
expect_merged_after_shards failing

step "stop the cluster: none of its daemons may be left"
cluster_dir=$SLURM_CLUSTER_DIR
pids=$(slurm_cluster_pids)
slurm_cluster_stop
for pid in $pids; do
  [ ! -e "/proc/$pid" ] ||
    fail "daemon pid $pid is still there: $(tr '\0' ' ' < "/proc/$pid/cmdline")"
done
left=$(pgrep -a -f "$cluster_dir" || true)
[ -z "$left" ] || fail "processes of the cluster left: $left"
step "passed"
