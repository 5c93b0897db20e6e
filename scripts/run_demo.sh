#!/usr/bin/env bash
# The main job from a fresh clone: installs what is missing, builds, and runs the demo.
# Until the live demo session exists, the demo prints the robot model at a sample configuration.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
bash scripts/build.sh
exec build/bin/hrisim model --q 0.0,-0.9,0.0,1.3,0.0,-0.95,0.0 "$@"
