add_library(fivebar_yaml
  src/duplicate_keys.cpp)
add_library(fivebar::yaml ALIAS fivebar_yaml)
target_include_directories(fivebar_yaml PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fivebar_yaml PUBLIC yaml-cpp PRIVATE fivebar::warnings)
