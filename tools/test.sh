#!/usr/bin/env bash
# Sets up, builds with warnings as errors, and runs every test. Exit status 0 only when all pass.
# The CI (.ci/run) runs these stages in order; FIVEBAR_CI_STAGES chooses (default: build fuzz,
# what fits the CI's 45 minutes from a cold compiler cache; asan and tsan on request):
#   build  build/ with -Werror, every test (ctest)
#   asan   build-asan/: clang, AddressSanitizer + UndefinedBehaviorSanitizer, every test
#   tsan   build-tsan/: ThreadSanitizer, the dds, services and execution tests (ctest labels)
#   fuzz   tools/fuzz.sh: each libFuzzer target for FIVEBAR_FUZZ_SECONDS (default 20) seconds,
#          built in build-asan/ (same flags: its libraries carry the fuzzer's coverage too)
# Sanitizer reports fail the tests; tests/sanitizers/ holds the suppressions (Cyclone only).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
stages=${FIVEBAR_CI_STAGES:-build fuzz}
"$root/tools/setup.sh"
export CYCLONEDDS_URI="file://$root/deploy/cyclonedds/loopback.xml"
configure=(-DFIVEBAR_WERROR=ON -DFIVEBAR_BUILD_TESTS=ON -DFIVEBAR_REQUIRE_FASTDDS=ON)
sanitizers=$root/tests/sanitizers
jobs=$(nproc)

# Prints a stage's wall time when it ends.
timed() {
  local stage=$1 started=$SECONDS
  shift
  echo "test.sh: stage $stage"
  "$@"
  echo "test.sh: stage $stage passed in $((SECONDS - started)) s"
}

build_stage() {
  "$root/tools/build.sh" "${configure[@]}"
  (cd "${FIVEBAR_BUILD_DIR:-$root/build}" && ctest --output-on-failure -j"$jobs" --timeout 600)
}

asan_stage() {
  FIVEBAR_BUILD_DIR=$root/build-asan "$root/tools/build.sh" "${configure[@]}" -DFIVEBAR_SANITIZE=address,undefined \
    -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 -DFIVEBAR_FUZZ=ON
  (cd "$root/build-asan" &&
    ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1 \
    LSAN_OPTIONS=suppressions=$sanitizers/lsan.supp:print_suppressions=0 \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --output-on-failure -j"$jobs" --timeout 1200)
}

# Only what the dds, services and execution tests run (their executables build the services they start).
tsan_stage() {
  FIVEBAR_BUILD_DIR=$root/build-tsan \
    FIVEBAR_TARGETS="test_dds test_dds_serialized test_service test_services test_execution test_execution_service test_logger test_bridge" \
    "$root/tools/build.sh" "${configure[@]}" -DFIVEBAR_SANITIZE=thread
  (cd "$root/build-tsan" &&
    TSAN_OPTIONS=suppressions=$sanitizers/tsan.supp:halt_on_error=1:second_deadlock_stack=1:print_suppressions=0 \
    ctest --output-on-failure -j"$jobs" --timeout 1200 -L 'dds|services|execution')
}

fuzz_stage() {
  FIVEBAR_FUZZ_BUILD_DIR=$root/build-asan "$root/tools/fuzz.sh" --seconds "${FIVEBAR_FUZZ_SECONDS:-20}"
}

for stage in $stages; do
  case $stage in
    build | asan | tsan | fuzz) timed "$stage" "${stage}_stage" ;;
    *) echo "test.sh: unknown stage '$stage' in FIVEBAR_CI_STAGES (build, asan, tsan, fuzz)" >&2; exit 2 ;;
  esac
done
