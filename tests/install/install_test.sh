#!/bin/sh
# install_test.sh CMAKE SOURCE_DIR BUILD_DIR [-DVAR=VALUE...]
# Installs BUILD_DIR to a temporary prefix, builds SOURCE_DIR/plugins/template against the
# installed package only, and runs the installed rave with it. Fails on the first problem.
set -eu
cmake="$1" src="$2" build="$3"
shift 3  # the rest: the tree's compilers and flags, for the template's configure
work=$(mktemp -d "${TMPDIR:-/tmp}/rave-install-test.XXXXXX")
trap 'rm -rf "$work"' EXIT
prefix="$work/prefix"
step() { echo "install_test: $*"; }
fail() { echo "install_test: FAILED: $*" >&2; exit 1; }

step "install to $prefix"
"$cmake" --install "$build" --prefix "$prefix" > "$work/install.log"
for f in bin/rave include/rave/plugin.h include/rave/version.h include/rave/sdk/plugin.hpp \
         include/rave/sdk/sampling.hpp include/rave/plugins/client.hpp \
         include/rave/conformance/suite.hpp include/rave/conformance/gtest.hpp \
         lib/librave_conformance.a lib/librave_plugin_client.a lib/cmake/rave/raveConfig.cmake \
         lib/cmake/rave/raveConfigVersion.cmake lib/cmake/rave/raveTargets.cmake \
         lib/cmake/rave/RaveAddPlugin.cmake lib/cmake/rave/plugin.map \
         lib/rave/plugins/librave_ransac.so lib/rave/plugins/librave_ls.so; do
  [ -e "$prefix/$f" ] || fail "$f was not installed"
done
rave="$prefix/bin/rave"

step "the installed rave finds the installed plugins by itself"
env -u RAVE_PLUGIN_PATH "$rave" plugins > "$work/plugins.txt"
grep -q "^ransac .*$prefix/lib/rave/plugins/librave_ransac.so" "$work/plugins.txt" ||
  { cat "$work/plugins.txt"; fail "installed rave does not list $prefix/lib/rave/plugins/librave_ransac.so"; }

step "build plugins/template out of tree against the package (a copy: the tree stays clean)"
cp -r "$src/plugins/template" "$work/template-src"
"$cmake" -S "$work/template-src" -B "$work/template-build" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_INSTALL_PREFIX="$prefix" "$@" > "$work/configure.log" ||
  { cat "$work/configure.log"; fail "configuring the template against the package"; }
"$cmake" --build "$work/template-build" > "$work/build.log" 2>&1 ||
  { cat "$work/build.log"; fail "building the template"; }
grep -q "warning:" "$work/build.log" && { cat "$work/build.log"; fail "the template builds with warnings"; }
library="$work/template-build/plugins/librave_lmeds.so"
[ -f "$library" ] || fail "no $library"
exported=$(nm -D --defined-only "$library" | awk '{print $3}' | grep -v '^$' | sort -u)
[ "$exported" = "rave_plugin_entry" ] || fail "the template exports more than rave_plugin_entry: $exported"

step "the template's own tests run the conformance suite through the gtest adapter"
ctest="$(dirname "$cmake")/ctest"
[ -x "$work/template-build/lmeds_test" ] || fail "lmeds_test was not built (GoogleTest missing?)"
"$ctest" --test-dir "$work/template-build" --output-on-failure > "$work/ctest.txt" 2>&1 ||
  { cat "$work/ctest.txt"; fail "the template's tests"; }
grep -q "LmedsConformance.lmeds_accuracy .*Passed" "$work/ctest.txt" ||
  { cat "$work/ctest.txt"; fail "the adapter did not run lmeds' accuracy check"; }
grep -q "100% tests passed, 0 tests failed out of 20" "$work/ctest.txt" ||
  { cat "$work/ctest.txt"; fail "expected 20 conformance tests (4 library + 16 plugin checks: 13 of ABI 1.0, linear-model, hypotheses, row-scale)"; }

step "RAVE_PLUGIN_PATH=... rave plugins lists it"
RAVE_PLUGIN_PATH="$work/template-build/plugins" "$rave" plugins > "$work/plugins.txt"
grep -q "^lmeds .*rejector.*librave_lmeds.so" "$work/plugins.txt" ||
  { cat "$work/plugins.txt"; fail "rave plugins does not list lmeds"; }

step "rave plugin-check passes on it"
"$rave" plugin-check "$library" > "$work/check.txt" || { cat "$work/check.txt"; fail "plugin-check"; }
grep -q "^PASS lmeds: accuracy" "$work/check.txt" || { cat "$work/check.txt"; fail "no accuracy check ran"; }

step "rave estimate and eval with a config that uses it"
cat > "$work/lmeds.toml" <<TOML
[pipeline]
seed = 7

[rejector]
plugin = "lmeds"
min_scale = 0.02

[solver]
plugin = "ls"
TOML
# A synthetic 2-D sequence: 20 scans of 60 detections, every fifth one a moving object, the
# radar at (1.5 + 0.02 k, -0.4) m/s; truth.csv beside it.
data="$work/data"
mkdir -p "$data"
awk 'BEGIN {
  srand(7); pi = atan2(0, -1)
  print "stamp,x,y,z,doppler" > "'"$data"'/scans.csv"
  print "stamp,vx,vy,vz" > "'"$data"'/truth.csv"
  for (k = 0; k < 20; k++) {
    t = 0.1 * k; vx = 1.5 + 0.02 * k; vy = -0.4
    printf "%.3f,%.6f,%.6f,0\n", t, vx, vy >> "'"$data"'/truth.csv"
    for (i = 0; i < 60; i++) {
      a = (rand() - 0.5) * 2 * pi / 3; r = 2 + 40 * rand()
      d = -(cos(a) * vx + sin(a) * vy) + 0.03 * (rand() + rand() + rand() - 1.5)
      if (i % 5 == 0) d = 8 * (rand() - 0.5)
      printf "%.3f,%.5f,%.5f,0,%.5f\n", t, r * cos(a), r * sin(a), d >> "'"$data"'/scans.csv"
    }
  }
}'
RAVE_PLUGIN_PATH="$work/template-build/plugins" "$rave" estimate --config "$work/lmeds.toml" \
  --scans "$data/scans.csv" --out "$work/estimates.csv" --quiet
rows=$(($(wc -l < "$work/estimates.csv") - 1))
ok=$(grep -c ',ok,' "$work/estimates.csv" || true)
[ "$rows" -gt 0 ] || fail "no estimates written"
[ "$ok" -gt $((rows / 2)) ] || { head "$work/estimates.csv"; fail "only $ok of $rows scans ok"; }
step "$ok of $rows scans ok"
RAVE_PLUGIN_PATH="$work/template-build/plugins" "$rave" eval --estimates "$work/estimates.csv" \
  --truth "$data/truth.csv" > "$work/eval.txt" 2>&1 || { cat "$work/eval.txt"; fail "rave eval"; }
cat "$work/eval.txt"

step "rave experiment scores it next to a built-in pipeline"
cat > "$work/ransac_ls.toml" <<TOML
[rejector]
plugin = "ransac"
[solver]
plugin = "ls"
TOML
cat > "$work/experiment.toml" <<TOML
[[pipeline]]
name = "lmeds_ls"
config = "lmeds.toml"
[[pipeline]]
name = "ransac_ls"
config = "ransac_ls.toml"
[[sequence]]
name = "synthetic_2d"
path = "data"
TOML
RAVE_PLUGIN_PATH="$work/template-build/plugins" "$rave" experiment "$work/experiment.toml" \
  --out "$work/experiment" 2> "$work/experiment.log" || { cat "$work/experiment.log"; fail "rave experiment"; }
for p in lmeds_ls ransac_ls; do
  grep -q "^$p,synthetic_2d,20," "$work/experiment/results.csv" ||
    { cat "$work/experiment/results.csv"; fail "results.csv has no row for $p"; }
done
grep "^| lmeds_ls\|^| ransac_ls" "$work/experiment/results.md" | head -2

step "the build's benchmark harness (not rebuilt) benchmarks it"
if [ -x "$build/bin/rave_bench" ]; then
  RAVE_PLUGIN_PATH="$work/template-build/plugins" "$build/bin/rave_bench" \
    --benchmark_filter='plugin/rejector/lmeds/3d/n=50$' --benchmark_min_time=0.01 > "$work/bench.txt" 2>&1 ||
    { cat "$work/bench.txt"; fail "rave_bench"; }
  grep -q "^plugin/rejector/lmeds/3d/n=50 .*err_mps=" "$work/bench.txt" ||
    { cat "$work/bench.txt"; fail "rave_bench did not benchmark lmeds"; }
  grep "^plugin/rejector/lmeds" "$work/bench.txt"
else
  step "skipped: this build has no rave_bench (RAVE_BUILD_BENCHMARKS=OFF)"
fi

step "installed next to rave, it is found without RAVE_PLUGIN_PATH"
"$cmake" --install "$work/template-build" > /dev/null
env -u RAVE_PLUGIN_PATH "$rave" plugins | grep -q "^lmeds .*$prefix/lib/rave/plugins/librave_lmeds.so" ||
  fail "the installed lmeds is not found"
step "ok"
