configure_file(fivebar/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/fivebar/version.hpp @ONLY)

# The fivebar CLI; every benchmark suite is linked into it (`fivebar bench SUITE`).
add_executable(fivebar
  fivebar/main.cpp
  fivebar/cli_support.cpp
  fivebar/bench_command.cpp
  fivebar/kinematics_commands.cpp
  fivebar/dynamics_command.cpp
  fivebar/workspace_commands.cpp
  fivebar/workspace_pictures.cpp
  fivebar/thesis_moves.cpp
  fivebar/thesis_bench.cpp
  fivebar/limit_bench.cpp
  fivebar/jerk_bench.cpp
  fivebar/lab_bench.cpp
  bench/bench_kinematics.cpp
  bench/bench_dynamics.cpp
  bench/bench_workspace.cpp
  bench/bench_dds.cpp
  bench/bench_control.cpp
  bench/bench_nlp.cpp
  bench/bench_topp.cpp)
target_include_directories(fivebar PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(fivebar PRIVATE
  fivebar::kinematics fivebar::dynamics fivebar::workspace fivebar::planning fivebar::contract
  fivebar::sim fivebar::control fivebar::trajectory fivebar::collocation fivebar::plot
  CLI11::CLI11 nlohmann_json::nlohmann_json benchmark::benchmark fivebar::warnings)

# Clients of the services: `fivebar plan`, `fivebar obstacles`, `fivebar status`.
target_sources(fivebar PRIVATE fivebar/mesh_commands.cpp fivebar/mesh_support.cpp fivebar/plan_client.cpp
                               fivebar/plan_json.cpp fivebar/plan_offline.cpp bench/bench_mesh.cpp)
target_link_libraries(fivebar PRIVATE fivebar::wire fivebar::mesh_client)

# Clients of fivebar-execd: `fivebar execute`, `stop`, `hold`, `reset`, `estop`, `monitor`; and
# `fivebar bench loop`, the execd loop body beside a bare sleeping loop.
target_sources(fivebar PRIVATE fivebar/execution_client.cpp fivebar/execution_commands.cpp fivebar/loop_bench.cpp)
target_link_libraries(fivebar PRIVATE fivebar::execution fivebar::drives_sim)
target_compile_definitions(fivebar PRIVATE FIVEBAR_DEPLOY_DIR="${CMAKE_SOURCE_DIR}/deploy"
                           FIVEBAR_LAB_TESTS="${CMAKE_BINARY_DIR}/tests/bin/test_lab")

# Run logs: `fivebar log ...`, `fivebar replay`, and the suite "logger".
target_sources(fivebar PRIVATE fivebar/log_commands.cpp fivebar/log_decode.cpp fivebar/run_plot.cpp
                               bench/bench_logger.cpp)
target_link_libraries(fivebar PRIVATE fivebar::recorder SQLite::SQLite3)

# DDS Security material of a lab: `fivebar security init|add|show|revoke` (the openssl tool; libcrypto
# for the GUID prefix `show` derives from each certificate); `fivebar bench security`: plain and
# secured meshes side by side.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
target_sources(fivebar PRIVATE fivebar/security_commands.cpp bench/bench_security.cpp)
target_link_libraries(fivebar PRIVATE OpenSSL::Crypto)

# `fivebar bench bridge`: fivebar-bridge's added latency, its Foxglove clients on websocketpp's
# asio client (C++17, as libs/foxglove's server).
find_path(WEBSOCKETPP_CLIENT_DIR websocketpp/client.hpp REQUIRED)
add_library(fivebar_bench_foxglove_clients STATIC bench/foxglove_clients.cpp)
set_target_properties(fivebar_bench_foxglove_clients PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
target_include_directories(fivebar_bench_foxglove_clients SYSTEM PRIVATE ${WEBSOCKETPP_CLIENT_DIR})
target_link_libraries(fivebar_bench_foxglove_clients PRIVATE fivebar::foxglove Threads::Threads fivebar::warnings)
target_sources(fivebar PRIVATE bench/bench_bridge.cpp)
target_link_libraries(fivebar PRIVATE fivebar_bench_foxglove_clients)
