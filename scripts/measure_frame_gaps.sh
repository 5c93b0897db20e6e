#!/usr/bin/env bash
# Frame pacing in a real browser: `hrisim demo` (case 1, renderer on) and one headless Chromium
# page at 1280x720 and at 1920x1080 for SECONDS each (default 20). Prints the gaps between the
# frames the page draws (p50, p99, max), skipped frames, fps and frame ages; writes
# build/test-outputs/frame_gaps.json. Needs a build (scripts/build.sh) and Chromium.
set -euo pipefail
cd "$(dirname "$0")/.."
HRISIM_E2E_SCRIPT=frame_gaps.js exec tests/web/e2e/run_e2e.sh build/bin/hrisim web_viewer \
  build/test-outputs build/web-e2e "${1:-20}"
