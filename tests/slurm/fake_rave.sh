#!/usr/bin/env bash
# fake_rave.sh: a stand-in for the rave binary in slurm_test.sh, taking exactly the command lines
# tools/slurm/ gives rave and checking them strictly (exit 2 on anything else):
#   fake_rave.sh experiment FILE --shard i/n --out DIR [--resume]
#   fake_rave.sh experiment merge DIR... --out DIR
# Each call appends one line to $FAKE_RAVE_CALLS (the test reads who ran what, when and where):
#   shard i/n task=<SLURM_ARRAY_TASK_ID> resume=<0|1> end_ns=<time>
#   merge <dir...> start_ns=<time>
# A shard writes DIR/shard.txt; a merge requires every DIR/shard.txt and writes OUT/merged.txt.
# FAKE_RAVE_FAIL_SHARD=i makes shard i exit with status 3 (and write nothing).
set -euo pipefail
fail() { echo "fake_rave: $*" >&2; exit 2; }
: "${FAKE_RAVE_CALLS:?FAKE_RAVE_CALLS (the call log) is not set}"
[ "${1:-}" = experiment ] || fail "expected 'experiment', got '${1:-}'"
shift

if [ "${1:-}" = merge ]; then
  shift
  start_ns=$(date +%s%N)
  dirs=()
  while [ $# -gt 0 ] && [ "$1" != --out ]; do dirs+=("$1"); shift; done
  [ $# -eq 2 ] || fail "merge: expected DIR... --out DIR, got '$*' after the shard folders"
  [ ${#dirs[@]} -ge 1 ] || fail "merge: no shard folder"
  out=$2
  mkdir -p "$out"
  for dir in "${dirs[@]}"; do
    [ -f "$dir/shard.txt" ] || fail "merge: $dir/shard.txt is missing (shard not finished)"
    cat "$dir/shard.txt"
  done > "$out/merged.txt"
  echo "merge ${dirs[*]} start_ns=$start_ns" >> "$FAKE_RAVE_CALLS"
  exit 0
fi

[ $# -ge 5 ] && [ $# -le 6 ] || fail "expected FILE --shard i/n --out DIR [--resume], got '$*'"
file=$1
[ -f "$file" ] || fail "experiment file '$file' does not exist"
[ "$2" = --shard ] && [[ $3 =~ ^([1-9][0-9]*)/([1-9][0-9]*)$ ]] ||
  fail "expected --shard i/n, got '$2 $3'"
shard=${BASH_REMATCH[1]} shards=${BASH_REMATCH[2]}
[ "$4" = --out ] || fail "expected --out, got '$4'"
out=$5
resume=0
if [ $# -eq 6 ]; then
  [ "$6" = --resume ] || fail "expected --resume, got '$6'"
  resume=1
fi
[ "$shard" = "${SLURM_ARRAY_TASK_ID:-}" ] ||
  fail "shard $shard run by array task '${SLURM_ARRAY_TASK_ID:-}'"
if [ "${FAKE_RAVE_FAIL_SHARD:-}" = "$shard" ]; then
  echo "fake_rave: shard $shard fails as asked" >&2
  exit 3
fi
mkdir -p "$out"
echo "shard $shard/$shards of $file" > "$out/shard.txt"
echo "shard $shard/$shards task=$SLURM_ARRAY_TASK_ID resume=$resume end_ns=$(date +%s%N)" \
  >> "$FAKE_RAVE_CALLS"
