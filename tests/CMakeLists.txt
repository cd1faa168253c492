# Unit tests per library, integration tests of the executables, and the IDL contract check.
# Every test knows FIVEBAR_SOURCE_DIR; USES_CLI ones also FIVEBAR_CLI, the fivebar binary they run.
# LABELS group them for ctest -L: dds, services, execution (the ThreadSanitizer build runs those).
function(fivebar_add_test name)
  cmake_parse_arguments(ARG "USES_CLI" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main fivebar::warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${name} PRIVATE FIVEBAR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  if(ARG_USES_CLI)
    target_compile_definitions(${name} PRIVATE FIVEBAR_CLI="$<TARGET_FILE:fivebar>")
    add_dependencies(${name} fivebar)
  endif()
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bin)
  set(properties)
  if(ARG_LABELS)
    set(properties PROPERTIES LABELS "${ARG_LABELS}")
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 ${properties})
endfunction()

fivebar_add_test(test_model
  SOURCES unit/model/test_robot_model.cpp
  LIBS fivebar::model)

fivebar_add_test(test_yaml
  SOURCES unit/yaml/test_duplicate_keys.cpp
  LIBS fivebar::yaml)

fivebar_add_test(test_kinematics
  SOURCES unit/kinematics/test_five_bar.cpp unit/kinematics/test_link_geometry.cpp
  LIBS fivebar::kinematics)

fivebar_add_test(test_cli_kinematics
  USES_CLI
  SOURCES integration/cli/test_cli_kinematics.cpp
  LIBS nlohmann_json::nlohmann_json)

find_program(IDLC_EXECUTABLE idlc REQUIRED)
add_test(NAME idl.compiles_with_idlc
         COMMAND ${CMAKE_COMMAND} -DIDLC=${IDLC_EXECUTABLE} -DIDL_DIR=${CMAKE_SOURCE_DIR}/idl
                 -DOUT_DIR=${CMAKE_CURRENT_BINARY_DIR}/idl_check -P ${CMAKE_CURRENT_SOURCE_DIR}/idl/compile_all.cmake)

fivebar_add_test(test_plot
  SOURCES unit/plot/test_figure.cpp
  LIBS fivebar::plot PkgConfig::CAIRO)

fivebar_add_test(test_trajectory
  SOURCES unit/trajectory/test_straight_line.cpp unit/trajectory/test_validator.cpp
          unit/trajectory/test_trajectory_planner.cpp unit/trajectory/test_trajectory.cpp
          unit/trajectory/test_friction_planning.cpp
  LIBS fivebar::trajectory)
# Starts and goals free by the exact kinematics in cells blocked at their centre (issue 21).
fivebar_add_test(test_goals_near_interference
  SOURCES unit/trajectory/test_goals_near_interference.cpp
  LIBS fivebar::trajectory)

# Every thesis method on moves 1-5 and on seeded random moves of both robots (issue 4).
fivebar_add_test(test_thesis_methods
  SOURCES unit/trajectory/test_thesis_methods.cpp
  LIBS fivebar::trajectory)
# The thesis moves of `fivebar bench thesis` and `bench limit` (tools/fivebar/thesis_moves.hpp).
target_include_directories(test_thesis_methods PRIVATE ${CMAKE_SOURCE_DIR}/tools)

fivebar_add_test(test_service
  SOURCES unit/service/test_service_runtime.cpp unit/service/test_teardown_deadline.cpp
  LIBS fivebar::service
  LABELS services)

fivebar_add_test(test_dynamics
  SOURCES unit/dynamics/test_dynamics.cpp unit/dynamics/test_time_scaling.cpp
  LIBS fivebar::dynamics)

fivebar_add_test(test_cli_dynamics
  USES_CLI
  SOURCES integration/cli/test_cli_dynamics.cpp
  LIBS nlohmann_json::nlohmann_json)

fivebar_add_test(test_workspace
  SOURCES unit/workspace/test_joint_map.cpp unit/workspace/test_obstacles.cpp
          unit/workspace/test_paving.cpp unit/workspace/test_area.cpp
          unit/workspace/test_singularity_loci.cpp
  LIBS fivebar::workspace)

fivebar_add_test(test_planning
  SOURCES unit/planning/test_search.cpp unit/planning/test_planner.cpp
  LIBS fivebar::planning)

fivebar_add_test(test_cli_workspace
  USES_CLI
  SOURCES integration/cli/test_cli_workspace.cpp
  LIBS fivebar::kinematics nlohmann_json::nlohmann_json)
# The contract must also compile for Fast DDS: the proof that other vendors can use it (DESIGN.md §6).
find_program(FASTDDSGEN_EXECUTABLE fastddsgen REQUIRED)
add_test(NAME idl.compiles_with_fastddsgen
         COMMAND ${CMAKE_COMMAND} -DCOMPILER=fastddsgen -DEXECUTABLE=${FASTDDSGEN_EXECUTABLE}
                 -DIDL_DIR=${CMAKE_SOURCE_DIR}/idl -DOUT_DIR=${CMAKE_CURRENT_BINARY_DIR}/idl_check_fastdds
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/idl/compile_all.cmake)

fivebar_add_test(test_dds
  SOURCES unit/dds/test_error.cpp unit/dds/test_pubsub.cpp unit/dds/test_request_reply.cpp
          unit/dds/test_heartbeat.cpp unit/dds/test_plan_response_type.cpp
  LIBS fivebar::contract
  LABELS dds)
fivebar_add_test(test_sim
  SOURCES unit/sim/test_plant.cpp
  LIBS fivebar::sim)

fivebar_add_test(test_drives
  SOURCES unit/drives/test_drives.cpp
  LIBS fivebar::drives_sim fivebar::drives_log fivebar::contract)

fivebar_add_test(test_control
  SOURCES unit/control/control_support.cpp unit/control/test_encoder.cpp
          unit/control/test_controller.cpp unit/control/test_supervisor.cpp
          unit/control/test_tracking.cpp unit/control/test_friction_plan.cpp
          unit/control/test_no_allocation.cpp support/allocation_counter.cpp
  LIBS fivebar::control fivebar::sim fivebar::trajectory)

# fivebar-envd and fivebar-plannerd as processes on loopback, with the CLI as a client.
# A test that starts the service binaries (tests/support/service_process.hpp).
function(fivebar_runs_services name)
  target_compile_definitions(${name} PRIVATE FIVEBAR_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  add_dependencies(${name} ${ARGN})
endfunction()

fivebar_add_test(test_services
  USES_CLI
  SOURCES integration/services/test_services.cpp
  LIBS fivebar::contract fivebar::kinematics nlohmann_json::nlohmann_json
  LABELS services)
fivebar_runs_services(test_services fivebar-envd fivebar-plannerd)

# envd restarts: obstacles and versions kept, planners never going back (issue 18).
fivebar_add_test(test_environment_restart
  USES_CLI
  SOURCES integration/services/test_environment_restart.cpp
  LIBS fivebar::contract fivebar::kinematics fivebar::workspace nlohmann_json::nlohmann_json)
fivebar_runs_services(test_environment_restart fivebar-envd fivebar-plannerd)
fivebar_add_test(test_trajectory_nlp
  SOURCES unit/trajectory/test_cubic_spline.cpp
          unit/trajectory/test_nlp_timing.cpp
          unit/trajectory/test_cartesian_path.cpp
  LIBS fivebar::trajectory)

fivebar_add_test(test_cli_workspace_png
  USES_CLI
  SOURCES integration/cli/test_cli_workspace_png.cpp
  LIBS fivebar::kinematics fivebar::plot PkgConfig::CAIRO)
fivebar_add_test(test_random_splines
  SOURCES unit/trajectory/test_random_splines.cpp
  LIBS fivebar::trajectory fivebar::planning)

fivebar_add_test(test_time_optimal
  SOURCES unit/trajectory/test_topp.cpp unit/trajectory/test_time_optimal.cpp
    unit/trajectory/test_ramped_timing.cpp unit/trajectory/test_topp_elimination.cpp
  LIBS fivebar::trajectory)

fivebar_add_test(test_collocation
  SOURCES unit/trajectory/test_collocation.cpp
  LIBS fivebar::collocation)

fivebar_add_test(test_wire
  SOURCES unit/wire/test_plan_wire.cpp
  LIBS fivebar::wire)

fivebar_add_test(test_cli_plan_offline
  USES_CLI
  SOURCES integration/cli/test_cli_plan_offline.cpp
  LIBS nlohmann_json::nlohmann_json)

fivebar_add_test(test_cli_bench_jerk
  USES_CLI
  SOURCES integration/cli/test_cli_bench_jerk.cpp)

fivebar_add_test(test_execution
  SOURCES unit/control/control_support.cpp unit/execution/test_realtime.cpp
          unit/execution/test_executor.cpp unit/execution/test_execution_loop.cpp
          support/allocation_counter.cpp unit/execution/test_control_ownership.cpp
          unit/execution/test_robot_claim.cpp
  LIBS fivebar::execution fivebar::drives_sim fivebar::trajectory
  LABELS execution)

# fivebar-execd as a process (with envd and plannerd for execute --goal), the CLI as its client.
fivebar_add_test(test_execution_service
  USES_CLI
  SOURCES integration/services/test_execution.cpp unit/control/control_support.cpp
  LIBS fivebar::wire fivebar::contract fivebar::control fivebar::sim fivebar::drives_log
       nlohmann_json::nlohmann_json
  LABELS execution)
fivebar_runs_services(test_execution_service fivebar-envd fivebar-plannerd fivebar-execd)
# Every service's exit status on a bad robot or config file (domain 149).
fivebar_add_test(test_service_exit_codes
  SOURCES integration/services/test_service_exit_codes.cpp)
fivebar_runs_services(test_service_exit_codes fivebar-envd fivebar-plannerd fivebar-execd fivebar-logd)

# `fivebar replay` beside a live mesh of all four services (domain 150).
fivebar_add_test(test_replay_isolation
  USES_CLI
  SOURCES integration/services/test_replay_isolation.cpp
  LIBS fivebar::contract fivebar::kinematics fivebar::recorder nlohmann_json::nlohmann_json)
fivebar_runs_services(test_replay_isolation fivebar-envd fivebar-plannerd fivebar-execd fivebar-logd)
# A Fast DDS client of the mesh (built when Fast DDS is found).
add_subdirectory(interop)
# Run logs: serialized samples (domain 210), the recorder library, and fivebar-logd, replay and
# `fivebar log` as processes on loopback (domains 211-219, 80).
fivebar_add_test(test_dds_serialized
  SOURCES unit/dds/test_serialized.cpp
  LIBS fivebar::contract
  LABELS dds)
fivebar_add_test(test_recorder
  SOURCES unit/recorder/test_log_file.cpp unit/recorder/test_replay.cpp
  LIBS fivebar::recorder)

add_executable(fivebar-test-publisher support/test_publisher.cpp)
target_link_libraries(fivebar-test-publisher PRIVATE fivebar::contract CLI11::CLI11 fivebar::warnings)
set_target_properties(fivebar-test-publisher PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bin)
fivebar_add_test(test_logger
  USES_CLI
  SOURCES integration/logger/test_logd.cpp integration/logger/test_replay_cli.cpp
  LIBS fivebar::contract fivebar::recorder nlohmann_json::nlohmann_json PkgConfig::CAIRO
  LABELS services)
fivebar_runs_services(test_logger fivebar-logd fivebar-test-publisher)
fivebar_add_test(test_cli_log_export
  USES_CLI
  SOURCES integration/cli/test_cli_log_export.cpp
  LIBS fivebar::contract fivebar::recorder nlohmann_json::nlohmann_json)
target_compile_definitions(test_logger PRIVATE FIVEBAR_TEST_PUBLISHER="$<TARGET_FILE:fivebar-test-publisher>")

# Fuzz targets replayed on their corpora (libFuzzer builds: tools/fuzz.sh).
add_subdirectory(fuzz)
# The virtual lab: services in network namespaces, faults (label `lab`, domains 120-129 and 63-70).
add_subdirectory(lab)

# DDS Security (issue 19): a lab made by `fivebar security`, the services and the CLI secured by
# their identities' configs or --security on loopback (domains 104, 110-119; the bench's count,
# 226).
fivebar_add_test(test_security
  USES_CLI
  SOURCES integration/security/test_security.cpp
  LIBS fivebar::contract fivebar::recorder nlohmann_json::nlohmann_json)
fivebar_runs_services(test_security fivebar-envd fivebar-plannerd fivebar-execd fivebar-logd
                      fivebar-test-publisher)
target_compile_definitions(test_security PRIVATE FIVEBAR_TEST_PUBLISHER="$<TARGET_FILE:fivebar-test-publisher>")

# The Foxglove bridge (issue 22): the protocol library, the inlined IDL schema texts compiled by
# idlc, and fivebar-bridge checked with Foxglove's npm libraries (domains 60-62); fivebar-logd's MCAP
# run logs read by the MCAP project's TypeScript reader @mcap/core (domain 81). The npm packages
# of tests/bridge/package-lock.json are installed (npm ci) beside a copy of the node script in the
# build tree; without node the process tests skip.
fivebar_add_test(test_foxglove_protocol
  SOURCES unit/foxglove/test_protocol.cpp
  LIBS fivebar::foxglove)
add_test(NAME idl.bridge_schemas_compile_with_idlc
         COMMAND ${CMAKE_COMMAND} -DIDLC=${IDLC_EXECUTABLE}
                 -DIDL_DIR=${CMAKE_BINARY_DIR}/libs/foxglove/inlined_idl
                 -DOUT_DIR=${CMAKE_CURRENT_BINARY_DIR}/idl_check_inlined
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/idl/compile_all.cmake)
find_program(NODE_EXECUTABLE node)
find_program(NPM_EXECUTABLE npm)
# A copy of the node scripts of tests/SOURCE in the build tree, beside the npm packages of its
# package-lock.json (npm ci), made by target TARGET.
function(fivebar_npm_dir target source out_dir comment)
  set(sources ${CMAKE_CURRENT_SOURCE_DIR}/${source}/package.json
              ${CMAKE_CURRENT_SOURCE_DIR}/${source}/package-lock.json)
  set(copies)
  foreach(script ${ARGN})
    list(APPEND sources ${CMAKE_CURRENT_SOURCE_DIR}/${source}/${script})
    list(APPEND copies ${out_dir}/${script})
  endforeach()
  file(MAKE_DIRECTORY ${out_dir})
  add_custom_command(
    OUTPUT ${out_dir}/node_modules/.package-lock.json ${copies}
    COMMAND ${CMAKE_COMMAND} -E copy ${sources} ${out_dir}
    COMMAND ${NPM_EXECUTABLE} ci --no-audit --no-fund --loglevel=error
    WORKING_DIRECTORY ${out_dir}
    DEPENDS ${sources}
    COMMENT "npm ci of tests/${source} (${comment})"
    VERBATIM)
  add_custom_target(${target} ALL DEPENDS ${out_dir}/node_modules/.package-lock.json)
endfunction()
set(bridge_js_dir ${CMAKE_CURRENT_BINARY_DIR}/bridge_js)
if(NODE_EXECUTABLE AND NPM_EXECUTABLE)
  fivebar_npm_dir(fivebar_bridge_npm bridge ${bridge_js_dir} "Foxglove's client and IDL libraries"
                  check_bridge.mjs check_mcap.mjs)
else()
  set(NODE_EXECUTABLE "")
endif()
fivebar_add_test(test_bridge
  USES_CLI
  SOURCES integration/bridge/test_bridge.cpp integration/bridge/test_mcap_log.cpp
  LIBS fivebar::contract fivebar::kinematics nlohmann_json::nlohmann_json
  LABELS services)
fivebar_runs_services(test_bridge fivebar-envd fivebar-plannerd fivebar-execd fivebar-bridge
                      fivebar-logd)
target_compile_definitions(test_bridge PRIVATE FIVEBAR_NODE="${NODE_EXECUTABLE}"
                           FIVEBAR_BRIDGE_JS_DIR="${bridge_js_dir}")
if(TARGET fivebar_bridge_npm)
  add_dependencies(test_bridge fivebar_bridge_npm)
endif()

# The control panel of the bridge (issue 23) in Debian's chromium, driven by puppeteer-core (the
# npm packages of tests/browser/package-lock.json, npm ci at build time beside a copy of the
# script); without node or /usr/bin/chromium the tests skip. Domains 71, 76-79 and 82-89, ports
# 18800 + domain.
set(panel_js_dir ${CMAKE_CURRENT_BINARY_DIR}/panel_js)
if(NODE_EXECUTABLE)
  fivebar_npm_dir(fivebar_panel_npm browser ${panel_js_dir} "puppeteer-core" check_panel.mjs)
endif()
fivebar_add_test(test_panel
  USES_CLI
  SOURCES integration/bridge/test_panel.cpp
  LIBS fivebar::contract fivebar::kinematics nlohmann_json::nlohmann_json
  LABELS services)
fivebar_runs_services(test_panel fivebar-envd fivebar-plannerd fivebar-execd fivebar-bridge)
target_compile_definitions(test_panel PRIVATE FIVEBAR_NODE="${NODE_EXECUTABLE}"
                           FIVEBAR_BRIDGE_JS_DIR="${bridge_js_dir}"
                           FIVEBAR_PANEL_JS_DIR="${panel_js_dir}")
if(TARGET fivebar_panel_npm)
  add_dependencies(test_panel fivebar_panel_npm)
endif()
