#!/bin/sh
# tests/fuzz/run.sh [SECONDS] [TARGET...]
# Builds the libFuzzer targets in the sanitized build (tests/configure_sanitized.sh: clang,
# -fsanitize=fuzzer-no-link,address,undefined) in RAVE_SANITIZE_BUILD_DIR (default
# <repo>/build-sanitize, shared with tests/sanitize.sh) and runs each for SECONDS (default 60)
# on the committed seeds in tests/fuzz/corpus/<target>/. New inputs go to a working corpus in
# the build directory (the committed seeds stay small); a crash leaves its input there as
# crash-* and makes this script fail. Targets: csv config pipeline radarscenes nuscenes, and bag when the bag
# reader is built (default: all of them). RAVE_FUZZ_JOBS (default 1) fuzzers run at once, each
# for SECONDS with one thread of its own: on a machine with that many cores every target still
# gets its full time, in 1/RAVE_FUZZ_JOBS of the wall time (CI runs 2 on its 2 cores).
set -eu
seconds="${1:-60}"
[ $# -gt 0 ] && shift
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
build="${RAVE_SANITIZE_BUILD_DIR:-$src/build-sanitize}"
jobs="${RAVE_SANITIZE_JOBS:-2}"
"$here/../configure_sanitized.sh" "$build"
# fuzz_bag exists only with the bag reader (RAVE_WITH_ROSBAG: librosbag-storage-dev found).
all="csv config pipeline radarscenes nuscenes"
if grep -q '^RAVE_WITH_ROSBAG:BOOL=ON$' "$build/CMakeCache.txt"; then
  all="$all bag"
fi
targets="${*:-$all}"
for t in $targets; do
  cmake --build "$build" -j "$jobs" --target "fuzz_$t"
done

# UBSan findings stop the run (halt_on_error) so that they are reported like crashes.
# verify_asan_link_order=0: with -shared-libsan and the static libFuzzer main, the runtime is not
# the first library of the fuzzers; both sides still use the one shared runtime.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:verify_asan_link_order=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"
# Runs fuzzer $1 for $seconds; writes its summary line to $build/fuzz/$1.result.
run_one() {
  t=$1
  work="$build/fuzz/corpus-$t"
  mkdir -p "$work" "$build/fuzz/artifacts-$t"
  log="$build/fuzz/$t.log"
  # The seed bags are 6-13 KB (a bag header alone is 4 KB); the text and scan inputs stay small.
  case "$t" in
    bag) max_len=32768 ;;
    *) max_len=8192 ;;
  esac
  echo "fuzz_$t: running for ${seconds}s (log $log)"
  if "$build/fuzz/fuzz_$t" "$work" "$here/corpus/$t" -max_total_time="$seconds" -timeout=20 \
       -rss_limit_mb=4096 -max_len="$max_len" -print_final_stats=1 \
       -artifact_prefix="$build/fuzz/artifacts-$t/" > "$log" 2>&1; then
    result="ok"
  else
    result="FAILED (see $log and $build/fuzz/artifacts-$t/)"
  fi
  runs=$(grep -Eo 'Done [0-9]+ runs in [0-9]+ second' "$log" | tail -1 || true)
  [ -n "$runs" ] || runs=$(grep -Eo 'stat::number_of_executed_units: *[0-9]+' "$log" | tail -1 || true)
  echo "fuzz_$t: $result; ${runs:-no run count}; corpus $(ls "$work" | wc -l) inputs" \
    > "$build/fuzz/$t.result"
}

jobs_at_once="${RAVE_FUZZ_JOBS:-1}"
mkdir -p "$build/fuzz"
running=0
for t in $targets; do
  rm -f "$build/fuzz/$t.result"
  run_one "$t" &
  running=$((running + 1))
  if [ "$running" -ge "$jobs_at_once" ]; then
    wait
    running=0
  fi
done
wait

status=0
summary=""
for t in $targets; do
  line=$(cat "$build/fuzz/$t.result" 2>/dev/null || echo "fuzz_$t: FAILED (no result)")
  case "$line" in
    "fuzz_$t: ok;"*) ;;
    *) status=1 ;;
  esac
  summary="$summary
$line"
done
echo "$summary"
exit $status
