# Unit tests per library, integration tests of the executables, and the IDL contract check.
function(fivebar_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main fivebar::warnings)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bin)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

fivebar_add_test(test_model
  SOURCES unit/model/test_robot_model.cpp
  LIBS fivebar::model)
target_compile_definitions(test_model PRIVATE FIVEBAR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

fivebar_add_test(test_kinematics
  SOURCES unit/kinematics/test_five_bar.cpp unit/kinematics/test_link_geometry.cpp
  LIBS fivebar::kinematics)

fivebar_add_test(test_cli_kinematics
  SOURCES integration/cli/test_cli_kinematics.cpp
  LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli_kinematics PRIVATE FIVEBAR_CLI="$<TARGET_FILE:fivebar>"
                           FIVEBAR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(test_cli_kinematics fivebar)

find_program(IDLC_EXECUTABLE idlc REQUIRED)
add_test(NAME idl.compiles_with_idlc
         COMMAND ${CMAKE_COMMAND} -DIDLC=${IDLC_EXECUTABLE} -DIDL_DIR=${CMAKE_SOURCE_DIR}/idl
                 -DOUT_DIR=${CMAKE_CURRENT_BINARY_DIR}/idl_check -P ${CMAKE_CURRENT_SOURCE_DIR}/idl/compile_all.cmake)

fivebar_add_test(test_plot
  SOURCES unit/plot/test_figure.cpp
  LIBS fivebar::plot PkgConfig::CAIRO)

fivebar_add_test(test_trajectory
  SOURCES unit/trajectory/test_straight_line.cpp
  LIBS fivebar::trajectory)

fivebar_add_test(test_service
  SOURCES unit/service/test_service_runtime.cpp
  LIBS fivebar::service)

fivebar_add_test(test_trajectory_nlp
  SOURCES unit/trajectory/test_cubic_spline.cpp
          unit/trajectory/test_nlp_timing.cpp
          unit/trajectory/test_cartesian_path.cpp
  LIBS fivebar::trajectory)
