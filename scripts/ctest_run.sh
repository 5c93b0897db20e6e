#!/usr/bin/env bash
# Runs ctest with a log and a JUnit file of its own: ctest_run.sh BUILD_DIR NAME [CTEST_ARGS...]
# writes BUILD_DIR/test-outputs/NAME.log (the console output, each failed test's whole output
# included) and NAME.junit.xml, so that ctest runs sharing a build folder never overwrite each
# other's log (ctest's own Testing/Temporary/LastTest.log is shared). Exits with ctest's status.
# `ctest_run.sh --failures LOG` prints the whole output of each test that failed in LOG.
set -uo pipefail
if [ "${1:-}" = --failures ]; then
  # In the log, a failed test's output follows its "***Failed" (or Timeout, Exception) line and
  # ends where the next test starts or the summary begins.
  awk '
    /^ *Start +[0-9]+: / || /^[0-9]+% tests passed/ { inside = 0 }
    /^ *[0-9]+\/[0-9]+ Test +#[0-9]+: .*\*\*\*(Failed|Timeout|Exception|Not Run)/ {
      inside = 1; print "--- " $0; next
    }
    inside { print }
  ' "$2"
  exit 0
fi
build_dir=$1 name=$2
shift 2
out_dir="$(cd "$build_dir" && pwd)/test-outputs"
mkdir -p "$out_dir"
log="$out_dir/$name.log"
junit="$out_dir/$name.junit.xml"
rm -f "$log" "$junit"
status=0
# No output is cut: a failed test's output is kept whole in the console, the log and the JUnit.
ctest --test-dir "$build_dir" --output-on-failure --test-output-size-failed 50000000 \
  --test-output-size-passed 1000000 --output-log "$log" --output-junit "$junit" "$@" || status=$?
exit "$status"
