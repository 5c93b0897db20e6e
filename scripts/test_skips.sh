#!/usr/bin/env bash
# Lists the skipped tests of ctest JUnit files (scripts/ctest_run.sh), one line each: the ctest
# entries that were not run (a SKIP_RETURN_CODE) and the GoogleTest cases that called GTEST_SKIP
# (their "[  SKIPPED ]" lines in the test's output), with the test that printed them.
# Usage: test_skips.sh JUNIT...
set -euo pipefail
for junit in "$@"; do
  [ -f "$junit" ] || { echo "$junit: missing (the ctest run did not finish)"; continue; }
  awk '
    /<testcase / {
      match($0, /name="[^"]*"/); test = substr($0, RSTART + 6, RLENGTH - 7)
    }
    /<testcase .*status="notrun"/ { print test ": skipped by ctest" }
    /\[  SKIPPED \] [A-Za-z0-9_]+\.[A-Za-z0-9_\/]+/ {
      match($0, /\[  SKIPPED \] [A-Za-z0-9_]+\.[A-Za-z0-9_\/]+/)
      print test ": " substr($0, RSTART, RLENGTH)
    }
  ' "$junit" | sort -u
done
