#!/usr/bin/env bash
# Measures teleoperation over DDS: build/tests/teleop_stream streams rt/hrisim/target along a
# circle at 100 Hz and at 1 kHz for SECONDS (default 10) each, RUNS times (default 3), and prints
# its lines (latency from header.stamp to the tick that moves the reference, circle tracking,
# tick lateness), without and with --idle-poll. Loopback DDS only.
# Usage: bash scripts/teleop_stream.sh [RUNS=3] [SECONDS=10]   (after scripts/build.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:-3}"
seconds="${2:-10}"
tool=build/tests/teleop_stream
[ -x "$tool" ] || { echo "teleop_stream: $tool is missing; run scripts/build.sh first" >&2; exit 1; }
export CYCLONEDDS_URI="file://$PWD/net/cyclonedds-loopback.xml"
for mode in "" "--idle-poll"; do
  for rate in 100 1000; do
    for ((i = 1; i <= runs; ++i)); do
      # shellcheck disable=SC2086
      "$tool" "$rate" "$seconds" 66 $mode 2>&1 | grep '^teleop_stream'
    done
  done
done
