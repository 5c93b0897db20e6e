#!/usr/bin/env bash
# Installs every Debian 12 package hrisim needs to build, test and run (idempotent).
# Needs root when something is missing; does nothing when all is installed.
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake ninja-build git pkg-config ccache
  # the sanitizer and fuzzing build (scripts/run_sanitizer_tests.sh, scripts/fuzz.sh)
  clang libclang-rt-14-dev
  # control/: robot model
  libeigen3-dev liburdfdom-dev libtinyxml2-dev
  # hri/ and app/: scenarios, command line, logs, figures (gnuplot-nox has the pngcairo, pdfcairo
  # and svg terminals they need), ROS 2 bags (SQLite3)
  libyaml-cpp-dev libcli11-dev libspdlog-dev nlohmann-json3-dev gnuplot-nox libsqlite3-dev
  # physics/: Bullet (double precision) and meshes
  libbullet-dev libbullet-extras-dev libassimp-dev
  # net/: Cyclone DDS (C API, idlc), HTTP/WebSocket (Boost.Beast)
  cyclonedds-dev cyclonedds-tools libboost-dev
  # render/: headless EGL with Mesa's software renderer, JPEG, H.264 videos (FFmpeg's libraries)
  libegl-dev libopengl-dev libegl-mesa0 libgl1-mesa-dri libturbojpeg0-dev
  libavcodec-dev libavformat-dev libswscale-dev libavutil-dev
  # tests and benchmarks (orocos KDL is a test-only oracle), browser and two-host tests
  libgtest-dev libgmock-dev libbenchmark-dev liborocos-kdl-dev libkdl-parser-dev
  nodejs npm chromium iproute2 procps
)

missing=()
for pkg in "${PACKAGES[@]}"; do
  # A Node.js installed from elsewhere (node and npm on PATH) serves as well as Debian's.
  if [ "$pkg" = nodejs ] && command -v node >/dev/null 2>&1; then continue; fi
  if [ "$pkg" = npm ] && command -v npm >/dev/null 2>&1; then continue; fi
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$pkg")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#PACKAGES[@]} packages are installed"
  exit 0
fi

if [ "$(id -u)" -ne 0 ]; then
  echo "install_deps: these packages are missing: ${missing[*]}" >&2
  echo "install_deps: run this script as root (for example: sudo bash scripts/install_deps.sh)" >&2
  exit 1
fi

echo "install_deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y --no-install-recommends "${missing[@]}"
