find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

add_library(fivebar_service
  src/runtime.cpp
  src/yaml_config.cpp)
add_library(fivebar::service ALIAS fivebar_service)
target_include_directories(fivebar_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fivebar_service PUBLIC CLI11::CLI11 spdlog::spdlog
                      PRIVATE fivebar::yaml PkgConfig::SYSTEMD fivebar::warnings)
