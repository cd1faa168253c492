configure_file(fivebar/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/fivebar/version.hpp @ONLY)

add_executable(fivebar
  fivebar/main.cpp
  fivebar/cli_support.cpp
  fivebar/kinematics_commands.cpp
  fivebar/bench_command.cpp
  bench/bench_kinematics.cpp)
target_include_directories(fivebar PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(fivebar PRIVATE fivebar::kinematics CLI11::CLI11 nlohmann_json::nlohmann_json
                      benchmark::benchmark fivebar::warnings)

# fivebar dynamics and the "dynamics" benchmark suite.
target_sources(fivebar PRIVATE fivebar/dynamics_command.cpp bench/bench_dynamics.cpp)
target_link_libraries(fivebar PRIVATE fivebar::dynamics)

# The "control" benchmark suite (executor loop, supervisor check, simulated plant).
target_sources(fivebar PRIVATE bench/bench_control.cpp)
target_link_libraries(fivebar PRIVATE fivebar::control fivebar::sim)
