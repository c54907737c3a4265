#!/usr/bin/env bash
# Runs every libFuzzer target of tests/fuzz for SECONDS each and prints, per target, executions,
# coverage and findings (docs/reliability.md). `make fuzz FUZZ_SECONDS=N` builds the targets first.
#
#   scripts/fuzz.sh BUILD_DIR SECONDS [TARGET...]
#
# Environment: FUZZ_PARALLEL (targets at once, default 1), FUZZ_MERGE=1 (add the inputs that found new
# coverage to tests/fuzz/corpus/TARGET, minimised by libFuzzer's -merge=1, for CI's replay).
# Each target's working corpus and findings are kept under BUILD_DIR/fuzz/; the table is also written
# to BUILD_DIR/fuzz/report.md. Exits 1 when any target found something (crash-*, leak-*, timeout-*,
# oom-* files in BUILD_DIR/fuzz/findings/TARGET).
set -euo pipefail
build=${1:?usage: fuzz.sh BUILD_DIR SECONDS [TARGET...]}
seconds=${2:?usage: fuzz.sh BUILD_DIR SECONDS [TARGET...]}
shift 2
root=$(cd "$(dirname "$0")/.." && pwd)
meta="$build/tests/fuzz"
[ -f "$meta/targets.txt" ] || { echo "fuzz.sh: $meta/targets.txt missing: build with the asan preset" >&2; exit 2; }
if [ $# -gt 0 ]; then targets=("$@"); else IFS=';' read -r -a targets < "$meta/targets.txt" || true; fi  # the file has no final newline
work="$build/fuzz"
mkdir -p "$work/logs"
parallel=${FUZZ_PARALLEL:-1}

run_one() {
  local t=$1
  local corpus="$work/corpus/$t" findings="$work/findings/$t/"
  mkdir -p "$corpus" "$findings"
  local seeds
  IFS=';' read -r -a seeds < "$meta/$t.seeds" || true
  local existing=()
  for d in "${seeds[@]}"; do [ -d "$d" ] && existing+=("$d"); done
  # The working corpus first: libFuzzer writes what it finds into the first folder only.
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    LSAN_OPTIONS="suppressions=$root/tests/lsan.supp" \
    "$build/tests/fuzz/fuzz_$t" "$corpus" "${existing[@]}" -max_total_time="$seconds" -print_final_stats=1 \
    -dict="$(cat "$meta/$t.dict-path")" -rss_limit_mb=2048 -timeout=10 -artifact_prefix="$findings" \
    > "$work/logs/$t.log" 2>&1 || true
  if [ "${FUZZ_MERGE:-0}" = 1 ]; then
    mkdir -p "$root/tests/fuzz/corpus/$t"
    "$build/tests/fuzz/fuzz_$t" -merge=1 "$root/tests/fuzz/corpus/$t" "$corpus" > "$work/logs/$t.merge.log" 2>&1 || true
  fi
}

running=0
for t in "${targets[@]}"; do
  run_one "$t" &
  running=$((running + 1))
  if [ "$running" -ge "$parallel" ]; then wait -n || true; running=$((running - 1)); fi
done
wait

found=0
{
  echo "| target | seconds | executions | exec/s | coverage (edges) | features | corpus | peak RSS (MB) | findings |"
  echo "|---|---:|---:|---:|---:|---:|---:|---:|---:|"
  for t in "${targets[@]}"; do
    log="$work/logs/$t.log"
    execs=$(grep -oE 'stat::number_of_executed_units: +[0-9]+' "$log" | awk '{print $2}' | tail -1)
    rate=$(grep -oE 'stat::average_exec_per_sec: +[0-9]+' "$log" | awk '{print $2}' | tail -1)
    cov=$(grep -o 'cov: [0-9]*' "$log" | awk '{print $2}' | tail -1)
    ft=$(grep -o 'ft: [0-9]*' "$log" | awk '{print $2}' | tail -1)
    rss=$(grep -oE 'stat::peak_rss_mb: +[0-9]+' "$log" | awk '{print $2}' | tail -1)
    n_corpus=$(find "$work/corpus/$t" -type f | wc -l)
    n_found=$(find "$work/findings/$t" -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' -o -name 'oom-*' \) | wc -l)
    [ "$n_found" -gt 0 ] && found=1
    echo "| $t | $seconds | ${execs:-?} | ${rate:-?} | ${cov:-?} | ${ft:-?} | $n_corpus | ${rss:-?} | $n_found |"
  done
} | tee "$work/report.md"
if [ "$found" -ne 0 ]; then
  echo "fuzz.sh: findings in $work/findings (logs in $work/logs); each becomes a regression in tests/fuzz/regressions/TARGET" >&2
  exit 1
fi
