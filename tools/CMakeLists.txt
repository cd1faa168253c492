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
# Suite "nlp": NLP timing of fixed paths and Cartesian path following (libs/trajectory).
target_sources(fivebar PRIVATE bench/bench_nlp.cpp)
target_link_libraries(fivebar PRIVATE fivebar::trajectory)
