#!/bin/sh
# Runs a browser test ($HRISIM_E2E_SCRIPT, default viewer_e2e.js): run_e2e.sh SERVER WEB_ROOT
# OUTPUT_DIR WORK_DIR [ARGS...] (ARGS go to the script). Installs playwright-core
# (pinned in package-lock.json) into WORK_DIR when missing; exits 77 (skipped) without node,
# npm, chromium or the package.
set -eu
server=$1 web_root=$2 out_dir=$3 work_dir=$4
shift 4
here=$(cd "$(dirname "$0")" && pwd)
chromium=${HRISIM_CHROMIUM:-/usr/bin/chromium}
for tool in node npm; do
  command -v "$tool" >/dev/null 2>&1 || { echo "skip: $tool not found"; exit 77; }
done
[ -x "$chromium" ] || { echo "skip: $chromium not found"; exit 77; }
mkdir -p "$work_dir" "$out_dir"
if ! cmp -s "$here/package-lock.json" "$work_dir/package-lock.json" ||
   [ ! -d "$work_dir/node_modules/playwright-core" ]; then
  cp "$here/package.json" "$here/package-lock.json" "$work_dir/"
  (cd "$work_dir" && { npm ci --no-audit --no-fund || npm install --no-audit --no-fund; }) ||
    { echo "skip: cannot install playwright-core"; rm -f "$work_dir/package-lock.json"; exit 77; }
fi
NODE_PATH="$work_dir/node_modules" exec node "$here/${HRISIM_E2E_SCRIPT:-viewer_e2e.js}" "$server" "$web_root" \
  "$out_dir" "$chromium" "$@"
