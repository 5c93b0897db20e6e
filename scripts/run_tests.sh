#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test through ctest.
# Each ctest run writes its own log and JUnit file into build/test-outputs/ (scripts/ctest_run.sh);
# the whole output of every failed test is printed again at the end. A skipped test fails the run
# (the install script brings everything every test needs): a ctest skip (SKIP_RETURN_CODE) or a
# GoogleTest GTEST_SKIP, found in the JUnit files. HRISIM_ALLOW_SKIPS=1 lets skips pass.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
bash scripts/build.sh
# The touch sweep (label `long`, about 4 minutes of one core) runs at nice 10 beside the rest,
# which runs one test at a time: the DDS, viewer and real-time tests check behaviour that must
# hold with the other core busy, and the sweep is that load.
out=build/test-outputs
mkdir -p "$out"
nice -n 10 bash scripts/ctest_run.sh build ctest-long -L long >"$out/ctest-long.console" 2>&1 &
long_pid=$!
status=0
bash scripts/ctest_run.sh build ctest-main -j1 -LE long || status=$?
long_status=0
wait "$long_pid" || long_status=$?
echo "--- label long ($out/ctest-long.log):"
tail -n 8 "$out/ctest-long.log"
skips=$(bash scripts/test_skips.sh "$out/ctest-main.junit.xml" "$out/ctest-long.junit.xml")
skip_status=0
if [ -n "$skips" ]; then
  echo "--- skipped tests:"
  echo "$skips"
  [ "${HRISIM_ALLOW_SKIPS:-0}" = 1 ] || skip_status=1
fi
if [ "$status" -ne 0 ] || [ "$long_status" -ne 0 ]; then
  echo "=== the whole output of each failed test (logs: $out/ctest-main.log, $out/ctest-long.log):"
  bash scripts/ctest_run.sh --failures "$out/ctest-main.log"
  bash scripts/ctest_run.sh --failures "$out/ctest-long.log"
fi
[ "$status" -eq 0 ] && [ "$long_status" -eq 0 ] && [ "$skip_status" -eq 0 ]
