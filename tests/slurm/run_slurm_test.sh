#!/usr/bin/env bash
# `hrisim sweep --slurm` on a real single-node Slurm cluster against the same sweep run locally:
# a 20-run sweep submitted as an array of 7 tasks (3 runs each, 2 at once), collected with --wait,
# must give the local results.csv (but the wall times). Then a task whose sweep folder names
# another hrisim version must fail loudly, and --resume must resubmit only the task of a removed
# result. A task on a rebuilt executable of the same version fails the same way. Not part of
# scripts/run_tests.sh; as root:
#   sudo bash scripts/slurm_single_node.sh start
#   bash tests/slurm/run_slurm_test.sh [BUILD_DIR]      # default build/
#   sudo bash scripts/slurm_single_node.sh stop
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${1:-$ROOT/build}
HRISIM=$BUILD/bin/hrisim
WORK=$BUILD/test-outputs/slurm_test
rm -rf "$WORK"
mkdir -p "$WORK"

fail() {
  echo "run_slurm_test: FAILED: $*" >&2
  exit 1
}

command -v sbatch >/dev/null || fail "sbatch is not on PATH (scripts/slurm_single_node.sh start)"
sinfo -h -o %T | grep -qE 'idle|mixed|allocated' || fail "no Slurm node is up (sinfo)"
[ -x "$HRISIM" ] || fail "$HRISIM is not built"

# 5 forces x 2 K_q x 2 links on case 1's held arm, 0.4 s each.
cat >"$WORK/sweep.yaml" <<'YAML'
base: case1
set:
  duration: 0.4
  trajectory: {}
  regression: {}
  pushes: [{start: 0.05, duration: 0.3, link: link_4, force: [0, 0, 10], profile: half_sine}]
parameters:
  - {path: "pushes[0].force[1]", range: {start: -40, stop: 40, count: 5}}
  - {path: controller.Kq, values: [0.0, 5.0]}
  - {path: "pushes[0].link", values: [link_4, link_6]}
collect: [max_position_error_m, final_joint_error_norm_rad]
YAML

without_wall() { sed 's/,[^,]*$//' "$1"; }

echo "run_slurm_test: the local sweep"
"$HRISIM" sweep "$WORK/sweep.yaml" --out "$WORK/local" -j 2 --no-figures

echo "run_slurm_test: the same sweep as a Slurm array"
"$HRISIM" sweep "$WORK/sweep.yaml" --out "$WORK/slurm" --slurm --tasks-per-job 3 \
  --max-parallel 2 --partition debug --time 10 | tee "$WORK/submit.log"
grep -q "submitted array .*: 7 tasks of up to 3 runs (20 runs in all)" "$WORK/submit.log" ||
  fail "the submission did not make 7 tasks"
grep -q -- "--array" "$WORK/slurm/slurm/job.sh" && fail "the job script holds the array itself"
timeout 300 "$HRISIM" sweep --collect "$WORK/slurm" --wait --no-figures
[ "$(without_wall "$WORK/slurm/results.csv")" = "$(without_wall "$WORK/local/results.csv")" ] ||
  fail "the collected results.csv differs from the local one: diff $WORK/slurm/results.csv $WORK/local/results.csv"
[ "$(wc -l <"$WORK/slurm/results.csv")" = 21 ] || fail "results.csv has not 20 runs"
echo "run_slurm_test: collected results.csv equals the local one (20 runs)"

echo "run_slurm_test: a task on another build fails loudly"
cp -r "$WORK/slurm" "$WORK/other"
rm -f "$WORK/other/slurm/job_ids" "$WORK/other/runs/000004.json" "$WORK/other/slurm/"task-*.out
sed -i 's/"hrisim_version": "[^"]*"/"hrisim_version": "0.0.0-other"/' "$WORK/other/sweep.json"
"$HRISIM" sweep "$WORK/sweep.yaml" --out "$WORK/other" --slurm --resume | tee "$WORK/resume.log"
grep -q "1 tasks of up to 3 runs" "$WORK/resume.log" || fail "--resume did not resubmit one task"
timeout 300 "$HRISIM" sweep --collect "$WORK/other" --wait --no-figures >"$WORK/other.log" 2>&1 &&
  fail "a sweep with a failed task collected as complete"
grep -q "the sweep was submitted with hrisim 0.0.0-other; every node must run the same build" \
  "$WORK/other/slurm/"task-*_1.out || fail "the task did not say that its build differs"
grep -q "19 of 20 runs have a result" "$WORK/other.log" || fail "--collect did not count 19 runs"

echo "run_slurm_test: a task on a rebuilt hrisim of the same version fails loudly"
cp -r "$WORK/slurm" "$WORK/rebuilt"
rm -f "$WORK/rebuilt/slurm/job_ids" "$WORK/rebuilt/runs/000007.json" "$WORK/rebuilt/slurm/"task-*.out
sed -i 's/"hrisim_executable_hash": "[^"]*"/"hrisim_executable_hash": "0123456789abcdef"/' \
  "$WORK/rebuilt/sweep.json"
"$HRISIM" sweep "$WORK/sweep.yaml" --out "$WORK/rebuilt" --slurm --resume >/dev/null
timeout 300 "$HRISIM" sweep --collect "$WORK/rebuilt" --wait --no-figures >"$WORK/rebuilt.log" 2>&1 &&
  fail "a sweep with a task on another build collected as complete"
grep -q "is not the build the sweep was submitted with (.*, hash 0123456789abcdef); every node must run the same build" \
  "$WORK/rebuilt.log" || fail "--collect did not repeat that the task's build differs"

echo "run_slurm_test: a lost result resubmitted with --resume"
rm -f "$WORK/slurm/runs/000013.json"
"$HRISIM" sweep "$WORK/sweep.yaml" --out "$WORK/slurm" --slurm --resume | tee "$WORK/resume2.log"
grep -q "1 tasks of up to 3 runs" "$WORK/resume2.log" || fail "--resume did not resubmit one task"
timeout 300 "$HRISIM" sweep --collect "$WORK/slurm" --wait --no-figures
[ "$(without_wall "$WORK/slurm/results.csv")" = "$(without_wall "$WORK/local/results.csv")" ] ||
  fail "after --resume the results differ from the local ones"
echo "run_slurm_test: passed"
