add_library(fivebar_dds
  src/error.cpp
  src/entity.cpp
  src/qos.cpp
  src/domain.cpp
  src/matching.cpp
  src/request_reply.cpp
  src/serialized.cpp
  src/request_writers.cpp
  src/fast_serdata.cpp)
add_library(fivebar::dds ALIAS fivebar_dds)
target_include_directories(fivebar_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fivebar_dds PUBLIC CycloneDDS::ddsc PRIVATE fivebar::warnings)
