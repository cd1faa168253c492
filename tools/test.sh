#!/usr/bin/env bash
# Sets up, builds with warnings as errors, and runs every test. Exit status 0 only when all pass.
# The CI (.ci/run) runs these stages in order; FIVEBAR_CI_STAGES chooses (default: format build
# asan-edges tsan-core fuzz, what fits the CI's 45 minutes on 2 cores from a cold compiler cache;
# asan and tsan, hours here, on request):
#   format      every C++ file of the tree as .clang-format has it (clang-format 14; fix with
#               tools/format.sh)
#   build       build/ with -Werror, every test (ctest)
#   asan-edges  build-asan/: clang, AddressSanitizer + UndefinedBehaviorSanitizer, the unit tests
#               of what reads untrusted input or shares memory between threads ($asan_edge_tests)
#   tsan-core   build-tsan/: ThreadSanitizer, the unit tests of the threaded libraries
#               ($tsan_core_tests: the DDS layer, the service runtime, the execution loop)
#   asan        build-asan/: every test (ctest)
#   tsan        build-tsan/: the dds, services and execution tests (ctest labels), services included
#   fuzz        tools/fuzz.sh: each libFuzzer target for FIVEBAR_FUZZ_SECONDS (default 20) seconds,
#               built in build-asan/ (same flags: its libraries carry the fuzzer's coverage too)
# Sanitizer reports fail the tests; tests/sanitizers/ holds the suppressions (Cyclone only).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
stages=${FIVEBAR_CI_STAGES:-format build asan-edges tsan-core fuzz}
asan_edge_tests="test_yaml test_model test_dds test_dds_serialized test_service test_wire test_recorder test_foxglove_protocol test_kinematics test_sim test_execution"
tsan_core_tests="test_dds test_dds_serialized test_service test_execution"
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

format_stage() {
  "$root/tools/format.sh" --check
}

build_stage() {
  "$root/tools/build.sh" "${configure[@]}"
  (cd "${FIVEBAR_BUILD_DIR:-$root/build}" && ctest --output-on-failure -j"$jobs" --timeout 600)
}

export ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1
export LSAN_OPTIONS=suppressions=$sanitizers/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export TSAN_OPTIONS=suppressions=$sanitizers/tsan.supp:halt_on_error=1:second_deadlock_stack=1:print_suppressions=0

# build-asan/ (FIVEBAR_TARGETS: only those).
build_asan() {
  FIVEBAR_BUILD_DIR=$root/build-asan "$root/tools/build.sh" "${configure[@]}" -DFIVEBAR_SANITIZE=address,undefined \
    -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 -DFIVEBAR_FUZZ=ON
}
build_tsan() {
  FIVEBAR_BUILD_DIR=$root/build-tsan "$root/tools/build.sh" "${configure[@]}" -DFIVEBAR_SANITIZE=thread
}

# Runs each test executable of build_dir/tests/bin named in the list, one after the other.
run_tests() {
  local build_dir=$1 test
  shift
  for test in "$@"; do
    echo "test.sh: $test"
    timeout 1200 "$build_dir/tests/bin/$test" --gtest_brief=1
  done
}

asan_edges_stage() {
  # shellcheck disable=SC2086
  FIVEBAR_TARGETS="$asan_edge_tests" build_asan
  # shellcheck disable=SC2086
  run_tests "$root/build-asan" $asan_edge_tests
}

tsan_core_stage() {
  # shellcheck disable=SC2086
  FIVEBAR_TARGETS="$tsan_core_tests" build_tsan
  # shellcheck disable=SC2086
  run_tests "$root/build-tsan" $tsan_core_tests
}

asan_stage() {
  build_asan
  (cd "$root/build-asan" && ctest --output-on-failure -j"$jobs" --timeout 1200)
}

# Only what the dds, services and execution tests run (their executables build the services they start).
tsan_stage() {
  FIVEBAR_TARGETS="test_dds test_dds_serialized test_service test_services test_execution test_execution_service test_logger test_bridge" \
    build_tsan
  (cd "$root/build-tsan" && ctest --output-on-failure -j"$jobs" --timeout 1200 -L 'dds|services|execution')
}

fuzz_stage() {
  FIVEBAR_FUZZ_BUILD_DIR=$root/build-asan "$root/tools/fuzz.sh" --seconds "${FIVEBAR_FUZZ_SECONDS:-20}"
}

for stage in $stages; do
  case $stage in
    format | build | asan-edges | tsan-core | asan | tsan | fuzz) timed "$stage" "${stage//-/_}_stage" ;;
    *) echo "test.sh: unknown stage '$stage' in FIVEBAR_CI_STAGES (format, build, asan-edges, tsan-core, asan, tsan, fuzz)" >&2; exit 2 ;;
  esac
done
