#!/usr/bin/env bash
# Runs one libFuzzer harness of fuzz/ (built by `make fuzz-build` in build-fuzz/) for SECONDS on
# its seed corpus (fuzz/corpus/HARNESS, read only) and a working corpus (build-fuzz/corpus/HARNESS),
# and prints executions, coverage (edges) and findings. Findings (crash-*, leak-*, oom-*,
# timeout-*) are saved in build-fuzz/findings/HARNESS/; the exit status is non-zero when there are any.
#   bash scripts/fuzz.sh HARNESS [SECONDS] [extra libFuzzer options]
set -euo pipefail
harness=$1
seconds=${2:-60}
shift $(( $# >= 2 ? 2 : 1 ))
root=$(cd "$(dirname "$0")/.." && pwd)
bin=$root/build-fuzz/fuzz/fuzz_$harness
[ -x "$bin" ] || { echo "fuzz.sh: $bin is not built (make fuzz-build)" >&2; exit 1; }
work=$root/build-fuzz/corpus/$harness
findings=$root/build-fuzz/findings/$harness
mkdir -p "$work" "$findings"
log=$root/build-fuzz/fuzz_$harness.log
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=suppressions=$root/scripts/lsan.supp:print_suppressions=0
# Seeds kept elsewhere in the repository, used as they are.
extra=()
[ "$harness" = ies ] && extra+=("$root/tests/data/ies")
[ "$harness" = ldt ] && extra+=("$root/tests/data/ldt")
# The JSON harnesses' dictionaries (tokens and their readers' keys): libFuzzer cannot build deep
# nesting or a known key byte by byte in a campaign's time without them.
dict=()
[ -f "$root/fuzz/dict/$harness.dict" ] && dict+=("-dict=$root/fuzz/dict/$harness.dict")
set +e
"$bin" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=4096 -malloc_limit_mb=3072 -max_len=65536 \
  "${dict[@]}" -print_final_stats=1 -artifact_prefix="$findings/" "$@" "$work" "$root/fuzz/corpus/$harness" "${extra[@]}" > "$log" 2>&1
status=$?
set -e
runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1 || true)
edges=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || true)
found=$(find "$findings" -type f | wc -l)
printf '%-14s %10s executions  %6s edges  %s findings  (%s s, log %s)\n' "$harness" "${runs:-?}" "${edges:-?}" "$found" "$seconds" "$log"
[ "$status" -eq 0 ] && [ "$found" -eq 0 ]
