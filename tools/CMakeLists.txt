configure_file(fivebar/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/fivebar/version.hpp @ONLY)

add_executable(fivebar
  fivebar/main.cpp
  fivebar/cli_support.cpp
  fivebar/kinematics_commands.cpp
  fivebar/bench_command.cpp
  bench/bench_kinematics.cpp
  bench/bench_dds.cpp)
target_include_directories(fivebar PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(fivebar PRIVATE fivebar::kinematics fivebar::dds CLI11::CLI11 nlohmann_json::nlohmann_json
                      benchmark::benchmark fivebar::warnings)
