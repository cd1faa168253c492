# Conversions between the wire types (libs/msgs) and the library value types, and the stable
# content hashes of environments. Used by the services and the CLI at their DDS edge.
add_library(fivebar_wire
  src/hash.cpp
  src/environment.cpp
  src/plan.cpp
  src/execution.cpp
  src/names.cpp)
add_library(fivebar::wire ALIAS fivebar_wire)
target_include_directories(fivebar_wire PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fivebar_wire PUBLIC fivebar::contract fivebar::execution fivebar::trajectory fivebar::planning fivebar::workspace fivebar::model
                      PRIVATE fivebar::warnings)
