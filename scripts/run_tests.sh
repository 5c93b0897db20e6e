#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test through ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
bash scripts/build.sh
# Serially: the DDS, viewer and real-time tests measure timing and must not share the 2 cores.
ctest --test-dir build --output-on-failure -j1
