# Fuzz targets of the parsers at the edges (README.md here). With FIVEBAR_FUZZ (clang) each is a
# libFuzzer executable fuzz/<target> that tools/fuzz.sh runs; in every test build each is also a
# ctest, fuzz.<target>, that runs it once on its seed corpus and on the crashes fixed since.
function(fivebar_add_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  set(executables)
  if(FIVEBAR_FUZZ)
    add_executable(fuzz_${name} ${name}.cpp)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    set_target_properties(fuzz_${name} PROPERTIES OUTPUT_NAME ${name} RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
    add_dependencies(fivebar_fuzz_targets fuzz_${name})
    list(APPEND executables fuzz_${name})
  endif()
  if(FIVEBAR_BUILD_TESTS)
    add_executable(fuzz_replay_${name} ${name}.cpp replay_main.cpp)
    set_target_properties(fuzz_replay_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bin)
    set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/crashes/${name})
      list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/crashes/${name})
    endif()
    add_test(NAME fuzz.${name} COMMAND fuzz_replay_${name} ${inputs})
    set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz)
    list(APPEND executables fuzz_replay_${name})
  endif()
  foreach(executable IN LISTS executables)
    target_link_libraries(${executable} PRIVATE ${ARG_LIBS} fivebar::warnings)
    target_compile_definitions(${executable} PRIVATE FIVEBAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endforeach()
endfunction()

if(FIVEBAR_FUZZ)
  add_custom_target(fivebar_fuzz_targets)
endif()
# The CLI's parsers live in its executable: compiled once here for the targets and the seeds.
set(cli_dir ${PROJECT_SOURCE_DIR}/tools/fivebar)
add_library(fivebar_fuzz_cli STATIC ${cli_dir}/cli_support.cpp ${cli_dir}/plan_json.cpp ${cli_dir}/log_decode.cpp)
target_include_directories(fivebar_fuzz_cli PUBLIC ${PROJECT_SOURCE_DIR}/tools)
target_link_libraries(fivebar_fuzz_cli PUBLIC fivebar::trajectory fivebar::workspace fivebar::wire fivebar::contract
                      CLI11::CLI11 nlohmann_json::nlohmann_json PRIVATE fivebar::warnings)

fivebar_add_fuzz_target(robot_yaml LIBS fivebar::model)
fivebar_add_fuzz_target(obstacle_yaml LIBS fivebar::workspace)
fivebar_add_fuzz_target(service_config_yaml LIBS fivebar::service fivebar::contract fivebar::model)
foreach(executable fuzz_service_config_yaml fuzz_replay_service_config_yaml)
  if(TARGET ${executable})
    target_include_directories(${executable} PRIVATE ${PROJECT_SOURCE_DIR}/services ${PROJECT_BINARY_DIR}/tools/generated)
  endif()
endforeach()
fivebar_add_fuzz_target(trajectory_json LIBS fivebar_fuzz_cli)
fivebar_add_fuzz_target(cli_numbers LIBS fivebar_fuzz_cli)
fivebar_add_fuzz_target(plan_request_cdr LIBS fivebar::wire fivebar::contract)
fivebar_add_fuzz_target(execution_command_cdr LIBS fivebar::wire fivebar::execution fivebar::drives_sim
                        fivebar::contract)
fivebar_add_fuzz_target(plan_response_serdata LIBS fivebar::contract)
fivebar_add_fuzz_target(run_log LIBS fivebar::recorder fivebar_fuzz_cli)

# The generated part of the seed corpora (seed_corpus.cpp says how to run it).
add_executable(fuzz_seed_corpus seed_corpus.cpp)
target_link_libraries(fuzz_seed_corpus PRIVATE fivebar_fuzz_cli fivebar::execution fivebar::recorder
                      fivebar::warnings)
set_target_properties(fuzz_seed_corpus PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bin)
add_test(NAME fuzz.seed_corpus_is_current
         COMMAND ${CMAKE_COMMAND} -DGENERATOR=$<TARGET_FILE:fuzz_seed_corpus>
                 -DCORPUS=${CMAKE_CURRENT_SOURCE_DIR}/corpus -DOUT=${CMAKE_CURRENT_BINARY_DIR}/seeds_now
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_seed_corpus.cmake)
set_tests_properties(fuzz.seed_corpus_is_current PROPERTIES LABELS fuzz)
