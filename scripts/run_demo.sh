#!/usr/bin/env bash
# The main job from a fresh clone: installs what is missing, builds, and runs the demo.
# The demo: a real-time session of case 1 with the DDS bridge, the headless renderer and the
# browser viewer on the address it prints, http://127.0.0.1:8080/?token=... (Ctrl-C stops it).
# Arguments go to `hrisim demo`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
bash scripts/build.sh
exec build/bin/hrisim demo "$@"
