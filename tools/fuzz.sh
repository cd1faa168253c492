#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz (clang 14, AddressSanitizer + UndefinedBehaviorSanitizer)
# into build-fuzz/ (or $FIVEBAR_FUZZ_BUILD_DIR; tools/test.sh shares its build-asan/) and runs
# each for N seconds on its seed corpus, then prints per target: executions, coverage (libFuzzer's
# cov: edges and ft: features), crashes.
#   tools/fuzz.sh [--seconds N] [target...]     (default 60 s each, every target of tests/fuzz/corpus)
# New inputs that reach new coverage collect in build-fuzz/corpus/<target>/; a crash leaves its input
# in build-fuzz/crashes/<target>/ (replay: build-fuzz/fuzz/<target> FILE). Exit status 1 on a crash.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
seconds=60
targets=()
while [ $# -gt 0 ]; do
  case $1 in
    --seconds) seconds=$2; shift 2 ;;
    --seconds=*) seconds=${1#--seconds=}; shift ;;
    -h | --help) sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) targets+=("$1"); shift ;;
  esac
done
[[ $seconds =~ ^[1-9][0-9]*$ ]] || { echo "fuzz: --seconds takes a positive whole number, not '$seconds'" >&2; exit 2; }
seeds=$root/tests/fuzz/corpus
if [ ${#targets[@]} -eq 0 ]; then
  for dir in "$seeds"/*/; do targets+=("$(basename "$dir")"); done
fi
build_targets=()
for target in "${targets[@]}"; do
  [ -d "$seeds/$target" ] || { echo "fuzz: no target '$target' (tests/fuzz/corpus has no such directory)" >&2; exit 2; }
  build_targets+=("fuzz_$target")
done

build_dir=${FIVEBAR_FUZZ_BUILD_DIR:-$root/build-fuzz}
FIVEBAR_BUILD_DIR=$build_dir FIVEBAR_TARGETS="${build_targets[*]}" "$root/tools/build.sh" \
  -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 -DFIVEBAR_WERROR=ON \
  -DFIVEBAR_FUZZ=ON -DFIVEBAR_SANITIZE=address,undefined >/dev/null

# The CDR targets make a participant (domain 230) for Cyclone's sertype: loopback only.
export CYCLONEDDS_URI=${CYCLONEDDS_URI:-file://$root/deploy/cyclonedds/loopback.xml}
export UBSAN_OPTIONS=print_stacktrace=1
crashed=0
printf '%-24s %12s %8s %8s %8s\n' target executions cov ft crashes
for target in "${targets[@]}"; do
  corpus=$build_dir/corpus/$target
  crashes=$build_dir/crashes/$target
  log=$build_dir/logs/$target.log
  mkdir -p "$corpus" "$crashes" "$(dirname "$log")"
  count_crashes() { find "$crashes" -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' -o -name 'oom-*' \) | wc -l; }
  before=$(count_crashes)
  # Inputs up to 16 kB, or the largest seed (a run log is SQLite pages of 4 kB).
  max_len=$(find "$seeds/$target" -type f -printf '%s\n' | sort -n | tail -1)
  [ "${max_len:-0}" -gt 16384 ] || max_len=16384
  status=0
  # Corpus first: new inputs are written there; the seeds are read only.
  "$build_dir/fuzz/$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len="$max_len" \
    -print_final_stats=1 -artifact_prefix="$crashes/" "$corpus" "$seeds/$target" >"$log" 2>&1 || status=$?
  executions=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  coverage=$(grep -oE 'cov: [0-9]+ ft: [0-9]+' "$log" | tail -1 || true)
  found=$(($(count_crashes) - before))
  printf '%-24s %12s %8s %8s %8s\n' "$target" "${executions:-?}" "$(echo "$coverage" | awk '{print $2}')" \
    "$(echo "$coverage" | awk '{print $4}')" "$found"
  if [ "$status" -ne 0 ] || [ "$found" -gt 0 ]; then
    crashed=1
    echo "fuzz: $target failed (exit $status); log $log, inputs in $crashes" >&2
    grep -m 3 -E 'ERROR: |runtime error:|SUMMARY' "$log" >&2 || true
  fi
done
exit $crashed
