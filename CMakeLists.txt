cmake_minimum_required(VERSION 3.25)
project(fivebar_mesh VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(FIVEBAR_WERROR "Treat warnings as errors (on in CI)" OFF)
option(FIVEBAR_BUILD_TESTS "Build the tests" ON)
option(FIVEBAR_REQUIRE_FASTDDS "Fail when Fast DDS, which the interop test needs, is missing (on in CI)" OFF)
option(FIVEBAR_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; tools/fuzz.sh)" OFF)
set(FIVEBAR_SANITIZE "" CACHE STRING "Sanitizers of every target: address,undefined or thread (tools/test.sh)")

# Sanitizer builds: every target instrumented, undefined behaviour fatal (tests/sanitizers).
if(FIVEBAR_SANITIZE)
  add_compile_options(-fsanitize=${FIVEBAR_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${FIVEBAR_SANITIZE})
  if(FIVEBAR_SANITIZE MATCHES undefined)
    add_compile_options(-fno-sanitize-recover=undefined)
  endif()
  if(FIVEBAR_SANITIZE MATCHES thread AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC warns that TSan does not model std::atomic_thread_fence, which only asio uses here
    # (libs/foxglove's server): an order it misses there would show as a report, not a build error.
    add_compile_options(-Wno-tsan)
  endif()
endif()
if(FIVEBAR_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FIVEBAR_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)  # coverage of the libraries the targets call
endif()

add_library(fivebar_warnings INTERFACE)
target_compile_options(fivebar_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion $<$<BOOL:${FIVEBAR_WERROR}>:-Werror>)
add_library(fivebar::warnings ALIAS fivebar_warnings)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fcl REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(spdlog REQUIRED)
find_package(benchmark REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(SQLite3 REQUIRED)

# Version string with the git commit, for `--version` of every executable.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE FIVEBAR_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT FIVEBAR_GIT_COMMIT)
  set(FIVEBAR_GIT_COMMIT unknown)
endif()

include(CTest)
if(FIVEBAR_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

add_subdirectory(libs)
add_subdirectory(tools)
add_subdirectory(services)
add_subdirectory(deploy)
if(FIVEBAR_BUILD_TESTS)
  add_subdirectory(tests)
elseif(FIVEBAR_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
