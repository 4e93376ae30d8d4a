#!/usr/bin/env bash
# test_ship_policy.sh — scripts/ship_policy.sh end to end (ctest `ship_policy_script`):
#   test_ship_policy.sh UNIRELO_CLI SOURCE_DIR WORK_DIR
# 1. bad arguments exit 2 with a message naming what was wrong, and write nothing;
# 2. the flat get-up run's checkpoint, 1 seed × 1 trial: the export, one Protocol A and one
#    Protocol B trial per terrain and start (32 lines of trials.csv), the sim2sim table of both
#    engines and the 15° prone rollout;
# 3. a second call into the same directory is refused and leaves the first one's files as they were.
set -uo pipefail
cli=$1 src=$2 work=$3
fail() { echo "FAIL: $*"; exit 1; }
cd "$src"
rm -rf "$work" && mkdir -p "$work"
ship() { UNIRELO="$cli" bash scripts/ship_policy.sh "$@" 2>&1; }
ckpt=examples/policies/g1_getup_flat/run/checkpoint.bin

out=$(ship); rc=$?
[[ $rc -eq 2 && $out == *usage:* ]] || fail "no arguments: rc $rc, '$out'"
out=$(ship "$work/none.bin" "$work/a"); rc=$?
[[ $rc -eq 2 && $out == *"checkpoint '$work/none.bin' does not exist"* ]] || fail "missing checkpoint: rc $rc, '$out'"
out=$(ship "$ckpt" "$work/b" 3 0); rc=$?
[[ $rc -eq 2 && $out == *"(got '0')"* ]] || fail "zero trials: rc $rc, '$out'"
out=$(ship "$ckpt" "$work/c" 2x); rc=$?
[[ $rc -eq 2 && $out == *"(got '2x')"* ]] || fail "bad seeds: rc $rc, '$out'"
out=$(UNIRELO="$work/no_cli" bash scripts/ship_policy.sh "$ckpt" "$work/d" 2>&1); rc=$?
[[ $rc -eq 2 && $out == *"is not built"* ]] || fail "missing cli: rc $rc, '$out'"
for d in a b c d; do [[ ! -e "$work/$d" ]] || fail "a refused call wrote $work/$d"; done

out=$(ship "$ckpt" "$work/shipped" 1 1 1); rc=$?
[[ $rc -eq 0 ]] || fail "ship: rc $rc, '$out'"
for f in policy.pt policy.onnx policy.json config.yaml eval/report.md eval/table2.md eval/table3.md \
         eval/trials.csv sim2sim/sim2sim.md eval/prone_slope15_command.rollout; do
  [[ -s "$work/shipped/$f" ]] || fail "missing $f"
done
[[ $(($(wc -l < "$work/shipped/eval/trials.csv") - 1)) -eq 32 ]] || fail "trials.csv: expected 32 trials"
for t in flat gravel slope10 slope15; do
  grep -q ",$t," "$work/shipped/eval/trials.csv" || fail "no $t trial"
done
grep -q "mujoco\|MuJoCo" "$work/shipped/sim2sim/sim2sim.md" || fail "sim2sim.md names no MuJoCo column"
sum_before=$(cd "$work/shipped" && find . -type f -exec md5sum {} + | sort | md5sum)
out=$(ship "$ckpt" "$work/shipped" 1 1 1); rc=$?
[[ $rc -eq 2 && $out == *"exists; ship into a new directory"* ]] || fail "existing destination: rc $rc, '$out'"
sum_after=$(cd "$work/shipped" && find . -type f -exec md5sum {} + | sort | md5sum)
[[ "$sum_before" == "$sum_after" ]] || fail "a refused call changed the shipped files"
echo "ship_policy.sh: all checks passed"
