#!/usr/bin/env bash
# Builds hrisim with clang, AddressSanitizer and UndefinedBehaviorSanitizer (and libFuzzer's
# coverage instrumentation, so scripts/fuzz.sh reuses the same build) into build-asan/, then runs
# every ctest entry that does not measure timing (label `timing`: DDS latency, browser e2e) and is
# not a long sweep (label `long`: the touch tests).
# -O1 without full debug info and without the benchmarks keeps the build short on 2 cores.
# Any sanitizer report (leaks included) fails the test that made it.
# HRISIM_SANITIZER_TESTS=REGEX (CI) builds and runs only the ctest entries it matches, and not the
# `hrisim` command unless one of them needs it; HRISIM_UBSAN_CHECKS=LIST (CI) the UBSan checks
# (default: all, `undefined`).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/sanitizer_env.sh

jobs="${HRISIM_JOBS:-$(nproc)}"
jobs=$((jobs > 2 ? 2 : jobs))  # the 2-core machines: never more than two compile jobs
# A build-asan/ configured with another compiler (an older GCC sanitizer build) starts over.
if [ -f build-asan/CMakeCache.txt ] && ! grep -q '^CMAKE_CXX_COMPILER:FILEPATH=.*clang++' build-asan/CMakeCache.txt; then
  rm -rf build-asan
fi
source scripts/cmake_generator.sh
flags="-O1 -gline-tables-only -DNDEBUG"
CC=clang CXX=clang++ cmake -S . -B build-asan -G "$(hrisim_generator build-asan)" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="$flags" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$flags" \
  -DHRISIM_SANITIZE=ON -DHRISIM_FUZZ=ON -DHRISIM_BUILD_BENCHMARKS=OFF \
  -DHRISIM_UBSAN_CHECKS="${HRISIM_UBSAN_CHECKS:-undefined}"
if [ "${HRISIM_SANITIZER_SKIP_TESTS:-0}" = 1 ]; then  # scripts/fuzz.sh: the fuzz targets only
  cmake --build build-asan -j"$jobs" --target fuzz_scenario fuzz_push fuzz_ws fuzz_http fuzz_bag \
    fuzz_teleop fuzz_status fuzz_urdf
  exit 0
fi
# Only what the tests that do not measure timing need: their executables (a test named like a
# target runs that target; fuzz_X_seeds replays the corpus with fuzz_X; the run_<scenario> entries
# and the command tests use hrisim).
# (Make lists "... name", Ninja "name: phony".)
all_targets=$(cmake --build build-asan --target help |
  sed -n -e 's/^\.\.\. \([A-Za-z0-9_]*\).*/\1/p' -e 's/^\([A-Za-z0-9_]*\): phony$/\1/p')
# case_studies_test runs the paper's three cases with variants; under the sanitizers the
# run_case1..3 entries run the same cases through `hrisim run` (a third of its time), so it is left
# to the Release run.
skip='^case_studies_test$'
select=(-E "$skip")
[ -n "${HRISIM_SANITIZER_TESTS:-}" ] && select+=(-R "$HRISIM_SANITIZER_TESTS")
targets=$(ctest --test-dir build-asan -N -LE "timing|long" "${select[@]}" |
  sed -n 's/^ *Test *#[0-9]*: *\([A-Za-z0-9_]*\)$/\1/p' | sed 's/_seeds$//' | sort -u |
  grep -Fx -f <(printf '%s\n' "$all_targets"))
# The run_<scenario>, command and fault entries run the hrisim command.
if ctest --test-dir build-asan -N -LE "timing|long" "${select[@]}" |
  grep -qE 'Test *#[0-9]+: *(run_|.*_command_test|.*_fault_test|disk_full_test)'; then
  targets="hrisim $targets"
fi
# shellcheck disable=SC2086
cmake --build build-asan -j"$jobs" --target $targets
# HRISIM_SANITIZER_BUILD_ONLY=1 (.ci/run, beside the Release tests): the build only.
if [ "${HRISIM_SANITIZER_BUILD_ONLY:-0}" = 1 ]; then exit 0; fi
# None of these measures time, so they may share the two cores.
# Its own log and JUnit file in build-asan/test-outputs/ (scripts/ctest_run.sh).
status=0
bash scripts/ctest_run.sh build-asan ctest-sanitizers -j2 -LE "timing|long" "${select[@]}" || status=$?
if [ "$status" -ne 0 ]; then
  echo "=== the whole output of each failed test (build-asan/test-outputs/ctest-sanitizers.log):"
  bash scripts/ctest_run.sh --failures build-asan/test-outputs/ctest-sanitizers.log
fi
exit "$status"
