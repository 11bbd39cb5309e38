#!/bin/sh
# Rewrites tests/accuracy/baseline.csv from the current code, then shows the diff to review.
#
#   tools/update_accuracy_baseline.sh [BUILD_DIR]     (default: build)
#
# The accuracy suite (ctest -L accuracy) fails when an RMSE exceeds this baseline by more than
# the tolerance stated in tests/accuracy/accuracy_test.cpp. Commit a changed baseline only with a
# reason (an intended accuracy change), and never to make a regression pass.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-"$root/build"}
cmake --build "$build" --target accuracy_test >/dev/null
test_binary=$(find "$build" -name accuracy_test -type f -perm -u+x | head -n 1)
[ -n "$test_binary" ] || { echo "update_accuracy_baseline: accuracy_test not found under $build" >&2; exit 1; }
rows=$(mktemp)
trap 'rm -f "$rows"' EXIT
RAVE_UPDATE_ACCURACY_BASELINE="$rows" "$test_binary" >/dev/null
baseline="$root/tests/accuracy/baseline.csv"
{
  echo "pipeline,sequence,rmse_vx,rmse_vy,rmse_vz,coverage"
  sort "$rows"
} > "$baseline"
echo "update_accuracy_baseline: wrote $(wc -l < "$rows") rows to $baseline" >&2
git -C "$root" diff --stat -- tests/accuracy/baseline.csv >&2 || true
git -C "$root" diff -- tests/accuracy/baseline.csv || true
