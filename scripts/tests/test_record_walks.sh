#!/usr/bin/env bash
# test_record_walks.sh — scripts/record_walks.sh end to end (ctest `record_walks_script`):
#   test_record_walks.sh UNIRELO_CLI PYTHON SOURCE_DIR WORK_DIR
# 1. bad arguments exit 2 with a message naming what was wrong, and write nothing;
# 2. the shipped flat get-up policy, which stands still from a standing start (and falls when told
#    to go fast), records eight rollouts and has every walk refused, by its speed or by its fall
#    (--no-fall): 0 clips, an empty manifest, exit 0.
set -uo pipefail
cli=$1 py=$2 src=$3 work=$4
fail() { echo "FAIL: $*"; exit 1; }
cd "$src"
rm -rf "$work" && mkdir -p "$work"

out=$(UNIRELO_CLI="$cli" PYTHON="$py" bash scripts/record_walks.sh 2>&1); rc=$?
[[ $rc -eq 2 && $out == *usage:* ]] || fail "no arguments: rc $rc, '$out'"
out=$(UNIRELO_CLI="$cli" PYTHON="$py" bash scripts/record_walks.sh "$work/none.pt" "$work/a" 2>&1); rc=$?
[[ $rc -eq 2 && $out == *"policy '$work/none.pt' not found"* ]] || fail "missing policy: rc $rc, '$out'"
[[ ! -e "$work/a" ]] || fail "a refused call wrote $work/a"
policy=examples/policies/g1_getup_flat/policy.pt
out=$(UNIRELO_CLI="$cli" PYTHON="$py" bash scripts/record_walks.sh "$policy" "$work/b" 7x 2>&1); rc=$?
[[ $rc -eq 2 && $out == *"BASE_SEED '7x'"* ]] || fail "bad seed: rc $rc, '$out'"
out=$(UNIRELO_CLI="$work/no_cli" PYTHON="$py" bash scripts/record_walks.sh "$policy" "$work/c" 2>&1); rc=$?
[[ $rc -eq 2 && $out == *"is not built"* ]] || fail "missing cli: rc $rc, '$out'"

out=$(UNIRELO_CLI="$cli" PYTHON="$py" bash scripts/record_walks.sh "$policy" "$work/walks" 2>&1); rc=$?
[[ $rc -eq 0 ]] || fail "get-up policy: rc $rc, '$out'"
[[ $out == *"0 of 8 walks written"* ]] || fail "get-up policy: '$out'"
[[ $(grep -c "left out: " <<<"$out") -eq 8 ]] || fail "every walk refused: '$out'"
[[ $out == *"below --min-speed"* ]] || fail "a standing trial refused by its speed: '$out'"
[[ -f "$work/walks/walks.txt" && ! -s "$work/walks/walks.txt" ]] || fail "walks.txt missing or not empty"
[[ $(ls "$work/walks/rollouts"/*.rollout | wc -l) -eq 8 ]] || fail "eight rollouts expected"
[[ -z $(ls "$work/walks"/*.csv 2>/dev/null) ]] || fail "a refused walk left a clip"
echo "record_walks.sh: all checks passed"
