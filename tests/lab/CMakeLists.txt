# The virtual lab (issue 20, docs/lab.md): network namespaces as PCs, faults, figures. ctest label
# `lab` (ctest -L lab); needs root and `ip netns` (CI runs as root), skipped with the reason
# otherwise. Domains 120-129, 63-66 (test_lab_robots.cpp), 67-68 (test_lab_logging.cpp), and
# 105-109 and 138 for the secured mesh (test_lab_security.cpp; unique namespaces per run keep them
# apart from other runs anyway); test_lab_install runs the installed services on the installed
# configs' domain 0.
add_executable(test_lab
  test_lab_planning.cpp test_lab_execution.cpp test_lab_shutdown.cpp test_lab_install.cpp
  test_lab_security.cpp test_lab_robots.cpp test_lab_logging.cpp
  ${PROJECT_SOURCE_DIR}/tests/unit/control/control_support.cpp)
target_link_libraries(test_lab PRIVATE fivebar::contract fivebar::kinematics fivebar::wire fivebar::control
                      fivebar::sim fivebar::trajectory fivebar::recorder nlohmann_json::nlohmann_json GTest::gtest_main
                      fivebar::warnings)
target_include_directories(test_lab PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(test_lab PRIVATE FIVEBAR_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                           FIVEBAR_CLI="$<TARGET_FILE:fivebar>" FIVEBAR_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
                           FIVEBAR_BUILD_DIR="${CMAKE_BINARY_DIR}")
add_dependencies(test_lab fivebar fivebar-envd fivebar-plannerd fivebar-execd fivebar-logd fivebar-bridge)
set_target_properties(test_lab PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bin)
gtest_discover_tests(test_lab DISCOVERY_TIMEOUT 60 PROPERTIES LABELS lab TIMEOUT 150)
