#!/usr/bin/env bash
# slurm_test.sh SOURCE_DIR RAVE: tools/slurm/ with the real rave on a real single-node Slurm
# cluster (cluster.sh), on a small experiment (2 pipelines x 3 sequences: 6 cells):
#  1. a 4-shard array + merge: every task ran its shard (rave experiment --shard i/4), the merge
#     ran after all of them, and its tables equal a one-process run's (timing columns aside);
#  2. the same with shard 3 failing (its output folder cannot be made): task 3 fails with rave's
#     exit status 1 and the merge never runs (afterok, cancelled as never satisfiable); 1 and 2
#     run concurrently;
#  3. resume of run 2: with the cause removed, resubmitting task 3 with --resume reruns shard 3
#     only (the other shards' cell records are untouched), then the merge gives the same tables.
# Then the cluster is stopped and none of its daemons may be left. Exit 77 (skip) where no
# cluster can be started (not root, Slurm or munge missing).
set -euo pipefail
src=$1 rave=$2
# shellcheck source=tests/slurm/cluster.sh
source "$src/tests/slurm/cluster.sh"
if reason=$(slurm_cluster_unavailable); then
  echo "slurm_test: SKIP: $reason"
  exit 77
fi
submit=$src/tools/slurm/submit.sh
wait_seconds=90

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

cat > "$work/experiment.toml" << TOML
[experiment]
threads = 1

[[pipeline]]
name = "ransac_ls"
config = "$src/configs/default.toml"

[[pipeline]]
name = "ransac_ls_nofilter"
config = "$src/configs/default.toml"
filter = false

[[sequence]]
name = "radar3_excerpt"
path = "$src/tests/data/radarscenes_108_radar3_excerpt"

[[sequence]]
name = "urban"
path = "synthetic:vehicle_urban_3d:scans=40"

[[sequence]]
name = "car2d"
path = "synthetic:automotive_2d:scans=40,seed=4"
TOML

# submit_run NAME [submit.sh options...]: submits a 4-shard run into $work/NAME; sets array_id
# and merge_id.
submit_run() {
  local name=$1 ids
  shift
  ids=$("$submit" --rave "$rave" "$@" "$work/experiment.toml" "$work/$name" 4) ||
    fail "submit.sh for $name failed"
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

expect_log_line() { # FILE TEXT
  grep -q -- "$2" "$1" 2> /dev/null || fail "no line '$2' in the log $1"
}

# results.csv as tools/compare-outputs.sh diff compares it: the timing columns dropped.
untimed_csv() { "$src/tools/compare-outputs.sh" filter "$1"; }

# The merged run NAME has the one-process run's tables and estimates (timing aside).
expect_same_as_one_process() {
  local name=$1 file
  [ -f "$work/$name/merged/results.csv" ] || fail "$name: no merged results.csv"
  expect_equal "$name: results.csv (timing aside)" "$(untimed_csv "$work/one/results.csv")" \
    "$(untimed_csv "$work/$name/merged/results.csv")"
  for file in "$work/one/estimates/"*.csv; do
    cmp -s <(cut -d, -f1-10 "$file") <(cut -d, -f1-10 "$work/$name/merged/estimates/${file##*/}") ||
      fail "$name: estimates ${file##*/} differ from the one-process run"
  done
}

step "the one-process run"
"$rave" experiment "$work/experiment.toml" --out "$work/one" 2> "$work/one.log" ||
  fail "the one-process run failed: $(cat "$work/one.log")"
[ "$(wc -l < "$work/one/results.csv")" -eq 7 ] || fail "expected 6 cells in the one-process run"

step "start the cluster"
slurm_cluster_start

step "submit a 4-shard run and a 4-shard run whose shard 3 fails"
submit_run ok
ok_array=$array_id ok_merge=$merge_id
mkdir -p "$work/failing"
echo "in the way of shard 3's output folder" > "$work/failing/shard-3"
submit_run failing
failing_array=$array_id failing_merge=$merge_id
slurm_wait_jobs "$wait_seconds" "$ok_array" "$ok_merge" "$failing_array" "$failing_merge"

step "run ok: each task ran its shard, the merge after all of them, with the one-process tables"
expect_equal "ok: array tasks" "$(printf '%s COMPLETED 0:0\n' 1 2 3 4)" "$(job_states "$ok_array")"
expect_equal "ok: merge job" "- COMPLETED 0:0" "$(job_states "$ok_merge")"
for i in 1 2 3 4; do
  expect_log_line "$work/ok/logs/shard-$i-job$ok_array.out" "--shard $i/4 --out $work/ok/shard-$i"
  expect_log_line "$work/ok/logs/shard-$i-job$ok_array.out" "task $i/4 exit status 0"
  grep -q "^shard = \"$i/4\"$" "$work/ok/shard-$i/shard.toml" || fail "ok: shard-$i is not shard $i/4"
done
expect_log_line "$work/ok/logs/merge-job$ok_merge.out" "rave-merge: exit status 0"
expect_same_as_one_process ok

step "run failing: task 3 failed with rave's status 1, the merge never ran"
expect_equal "failing: array tasks" \
  "$(printf '1 COMPLETED 0:0\n2 COMPLETED 0:0\n3 FAILED 1:0\n4 COMPLETED 0:0')" \
  "$(job_states "$failing_array")"
expect_equal "failing: merge job" "- CANCELLED 0:0" "$(job_states "$failing_merge")"
scontrol -o show job "$failing_merge" | grep -q ' Reason=DependencyNeverSatisfied ' ||
  fail "failing: the merge was not cancelled for its dependency:" \
    "$(scontrol -o show job "$failing_merge")"
expect_log_line "$work/failing/logs/shard-3-job$failing_array.out" "shard-3: expected an output folder, found a file"
[ ! -e "$work/failing/merged" ] || fail "failing: $work/failing/merged exists"

step "resume run failing: only task 3 again, with --resume, then the merge"
rm "$work/failing/shard-3"
before=$(stat -c '%n %i %Y' "$work/failing/shard-"[124]/cells/*.toml)
submit_run failing --resume --tasks 3
slurm_wait_jobs "$wait_seconds" "$array_id" "$merge_id"
expect_equal "resume: array task" "3 COMPLETED 0:0" "$(job_states "$array_id")"
expect_equal "resume: merge job" "- COMPLETED 0:0" "$(job_states "$merge_id")"
expect_log_line "$work/failing/logs/shard-3-job$array_id.out" "--shard 3/4 --out $work/failing/shard-3 --resume"
expect_equal "resume: the other shards' cell records" "$before" \
  "$(stat -c '%n %i %Y' "$work/failing/shard-"[124]/cells/*.toml)"
expect_same_as_one_process failing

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
