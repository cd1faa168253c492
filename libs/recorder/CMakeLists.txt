# Run log storage (MCAP or SQLite, rosbag2-like), its reader and replay timing; knows nothing of DDS.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
add_library(fivebar_recorder
  src/sqlite.cpp
  src/mcap.cpp
  src/mcap_log.cpp
  src/log_writer.cpp
  src/log_reader.cpp
  src/replay.cpp
  src/sequence_gaps.cpp)
add_library(fivebar::recorder ALIAS fivebar_recorder)
target_include_directories(fivebar_recorder PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fivebar_recorder PRIVATE SQLite::SQLite3 PkgConfig::ZSTD fivebar::warnings)
