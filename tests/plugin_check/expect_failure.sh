#!/bin/sh
# expect_failure.sh RAVE LIBRARY CHECK
# Passes when `RAVE plugin-check LIBRARY` exits non-zero (and not by a crash of the checker, 1)
# and prints a FAIL line for CHECK; so a broken test plugin is caught by the right check.
rave="$1" library="$2" check="$3"
output=$("$rave" plugin-check "$library" --timeout 60 2>&1)
status=$?
printf '%s\n' "$output"
if [ "$status" -ne 1 ]; then
  echo "expect_failure: plugin-check exited with $status, expected 1 (checks failed)" >&2
  exit 1
fi
if ! printf '%s\n' "$output" | grep -Eq "^FAIL ([a-z0-9_]+: )?$check(:|\$)"; then
  echo "expect_failure: no FAIL line for the check '$check'" >&2
  exit 1
fi
echo "expect_failure: '$check' failed as expected"
