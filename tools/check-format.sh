#!/bin/sh
# tools/check-format.sh [FILE...]
# Checks that the project's own C and C++ sources are formatted by the root .clang-format (the
# project style, 100 columns): every tracked *.c, *.h, *.cpp and *.hpp, or only the given files.
# Changes nothing; prints each file that differs with the first lines of the change and exits 1.
# Then checks the rule that no function outside tests/ runs over 80 lines
# (tools/check-function-length.py, on the same files) and exits 1 when one does.
# To format a file: clang-format -i FILE ($CLANG_FORMAT, default clang-format-14, then
# clang-format: the version pins the output, since versions format some constructs differently).
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
if [ -n "${CLANG_FORMAT:-}" ]; then
  tool=$CLANG_FORMAT
elif command -v clang-format-14 > /dev/null 2>&1; then
  tool=clang-format-14
else
  tool=clang-format
fi
command -v "$tool" > /dev/null 2>&1 || {
  echo "check-format: $tool not found; install the Debian package clang-format" >&2
  exit 2
}
[ -f .clang-format ] || { echo "check-format: no .clang-format in $root" >&2; exit 2; }

if [ $# -gt 0 ]; then
  files=$(printf '%s\n' "$@")
elif git rev-parse --is-inside-work-tree > /dev/null 2>&1; then
  files=$(git ls-files '*.c' '*.h' '*.cpp' '*.hpp')
else
  files=$(find core plugins tests bench tools -type f \( -name '*.c' -o -name '*.h' -o -name '*.cpp' -o -name '*.hpp' \) | sort)
fi

checked=0
bad=0
diff_out=$(mktemp "${TMPDIR:-/tmp}/check-format.XXXXXX")
trap 'rm -f "$diff_out"' EXIT
for f in $files; do
  checked=$((checked + 1))
  # --style=file: the .clang-format nearest the file, i.e. the root one for every source here.
  if ! "$tool" --style=file "$f" | diff -u "$f" - > "$diff_out" 2>&1; then
    bad=$((bad + 1))
    echo "check-format: $f is not formatted ($tool -i $f):"
    sed -n '3,12p' "$diff_out"
  fi
done
length=0
sources=$(printf '%s\n' $files | grep -v '^tests/' || true)
# shellcheck disable=SC2086 # one name a line, none with spaces
[ -z "$sources" ] || python3 tools/check-function-length.py $sources || length=1
if [ "$bad" -gt 0 ]; then
  echo "check-format: $bad of $checked files differ from .clang-format"
  exit 1
fi
[ "$length" = 0 ] || exit 1
echo "check-format: $checked files formatted"
