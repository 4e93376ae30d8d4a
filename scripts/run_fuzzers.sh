#!/usr/bin/env bash
# Runs every libFuzzer harness of a fuzzer build (cmake -DUNIRELO_BUILD_FUZZERS=ON, clang) for a
# fixed time each, starting from the committed seed corpus (fuzz/corpus/<name>, copied so the
# repository is not modified). Exits non-zero on the first finding (crash, sanitizer report, leak,
# a single input slower than 10 s or using more than 2 GB); the reproducer is left in
# <build>/fuzz_runs/<name>/. Usage: scripts/run_fuzzers.sh <build dir> [seconds per fuzzer, default 20]
set -euo pipefail
build=${1:?usage: run_fuzzers.sh <build dir> [seconds]}
seconds=${2:-20}
root=$(cd "$(dirname "$0")/.." && pwd)
status=0
for corpus in "$root"/fuzz/corpus/*/; do
  name=$(basename "$corpus")
  bin="$build/fuzz/fuzz_$name"
  [ -x "$bin" ] || { echo "run_fuzzers: $bin is missing (build the fuzzers first)" >&2; exit 2; }
  work="$build/fuzz_runs/$name"
  rm -rf "$work" && mkdir -p "$work/corpus"
  cp -r "$corpus". "$work/corpus/"
  if "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
       -artifact_prefix="$work/" "$work/corpus" >"$work/log.txt" 2>&1; then
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$work/log.txt" | grep -o '[0-9]*$' || echo '?')
    echo "fuzz_$name: ${seconds} s, ${runs} inputs, no finding"
  else
    echo "fuzz_$name: FINDING (reproducer and log in $work/)" >&2
    tail -n 40 "$work/log.txt" >&2
    status=1
  fi
done
exit $status
