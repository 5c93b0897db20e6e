#!/usr/bin/env bash
# Builds the live-session tests with clang and ThreadSanitizer into build-tsan/ and runs them:
# live_session_stress_test (1000 scenario changes and resets while four threads push, pick, read
# snapshots and stream wrench samples), live_session_test and replay_test (a live session recorded
# by its journal and the bag's thread, then replayed). Any data race, lock-order inversion
# or other TSan report fails the run (halt_on_error, exit code 66).
# Not part of CI (see docs/TESTING.md for its time and figures): run it after changing threads.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${HRISIM_JOBS:-$(nproc)}"
jobs=$((jobs > 2 ? 2 : jobs))
source scripts/cmake_generator.sh
flags="-O1 -gline-tables-only -DNDEBUG"
CC=clang CXX=clang++ cmake -S . -B build-tsan -G "$(hrisim_generator build-tsan)" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="$flags" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$flags" \
  -DHRISIM_TSAN=ON -DHRISIM_BUILD_BENCHMARKS=OFF
cmake --build build-tsan -j"$jobs" --target live_session_stress_test live_session_test replay_test
export TSAN_OPTIONS="halt_on_error=1:exitcode=66:second_deadlock_stack=1:suppressions=$PWD/tests/sanitizers/tsan.supp${TSAN_OPTIONS:+:$TSAN_OPTIONS}"
ctest --test-dir build-tsan --output-on-failure -j1 -R '^(live_session(_stress)?|replay)_test$'
