#!/usr/bin/env bash
# Runs each libFuzzer target of tests/fuzz/ for SECONDS (default 60) on a scratch copy of its
# seed corpus (tests/fuzz/corpus/<target>/ is never modified), HRISIM_FUZZ_JOBS targets at a time
# (default 1). Builds them first in build-asan/ (the sanitizer build,
# scripts/run_sanitizer_tests.sh, which has them).
# Exits nonzero when a target finds a crash, a leak, a timeout (10 s per input) or runs out of
# memory (2 GiB); the input that did it is kept in build-asan/fuzz-findings/<target>/ and the log
# in build-asan/fuzz-logs/<target>.log. HRISIM_FUZZ_TARGETS="scenario push" picks targets.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
targets="${HRISIM_FUZZ_TARGETS:-scenario push http ws bag teleop status urdf}"

HRISIM_SANITIZER_SKIP_TESTS=1 bash scripts/run_sanitizer_tests.sh
source scripts/sanitizer_env.sh

scratch="$(mktemp -d /tmp/hrisim-fuzz.XXXXXX)"
trap 'rm -rf "$scratch"' EXIT
mkdir -p build-asan/fuzz-logs
# One target: its run, then one line (ok or FAILED); exits nonzero when it found something.
run_target() {
  local target="$1" corpus artifacts log start rc elapsed last runs cov ft eps corp
  corpus="$scratch/$target/corpus"
  artifacts="$scratch/$target/artifacts"
  log="build-asan/fuzz-logs/$target.log"
  mkdir -p "$corpus" "$artifacts"
  cp tests/fuzz/corpus/"$target"/* "$corpus"/
  start=$(date +%s)
  rc=0
  build-asan/fuzz/fuzz_"$target" "$corpus" -max_total_time="$seconds" -timeout=10 \
    -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$artifacts/" >"$log" 2>&1 || rc=$?
  elapsed=$(($(date +%s) - start))
  # The last status line: "#1234 REDUCE cov: 567 ft: 890 corp: 12/3Kb ... exec/s: 456 rss: 78Mb".
  last="$(grep -E '^#[0-9]+' "$log" | tail -1 || true)"
  runs="$(grep -oE 'stat::number_of_executed_units: *[0-9]+' "$log" | grep -oE '[0-9]+$' || true)"
  cov="$(grep -oE 'cov: [0-9]+' <<<"$last" | grep -oE '[0-9]+' || true)"
  ft="$(grep -oE 'ft: [0-9]+' <<<"$last" | grep -oE '[0-9]+' || true)"
  eps="$(grep -oE 'stat::average_exec_per_sec: *[0-9]+' "$log" | grep -oE '[0-9]+$' || true)"
  corp="$(grep -oE 'corp: [0-9]+/[0-9a-zA-Z]+' <<<"$last" | cut -d' ' -f2 || true)"
  if [ "$rc" -eq 0 ]; then
    echo "fuzz_$target: ok, ${elapsed} s, ${runs:-?} runs, ${eps:-?} exec/s, cov ${cov:-?}, ft ${ft:-?}, corpus ${corp:-?}"
  else
    mkdir -p build-asan/fuzz-findings/"$target"
    cp "$artifacts"/* build-asan/fuzz-findings/"$target"/ 2>/dev/null || true
    echo "fuzz_$target: FAILED (exit $rc) after ${elapsed} s; log $log, inputs in build-asan/fuzz-findings/$target/" >&2
    grep -E 'ERROR|SUMMARY|fuzz_[a-z]+:|Test unit written' "$log" | head -20 >&2 || true
  fi
  return "$rc"
}
jobs="${HRISIM_FUZZ_JOBS:-1}"  # targets at once (each libFuzzer run uses one core)
status=0
pids=()
for target in $targets; do
  run_target "$target" &
  pids+=("$!")
  if [ "${#pids[@]}" -ge "$jobs" ]; then
    wait "${pids[0]}" || status=1
    pids=("${pids[@]:1}")
  fi
done
for pid in "${pids[@]}"; do wait "$pid" || status=1; done
exit "$status"
