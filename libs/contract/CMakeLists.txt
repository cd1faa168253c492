# The contract's messages on DDS (idl/, libs/msgs): a TypeSupport per type, the fast serdata of
# PlanResponse, the topic catalog, the service heartbeat; libs/dds stays generic.
add_library(fivebar_contract
  src/catalog.cpp
  src/heartbeat.cpp
  src/plan_response_type.cpp)
add_library(fivebar::contract ALIAS fivebar_contract)
target_include_directories(fivebar_contract PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fivebar_contract PUBLIC fivebar::dds fivebar::msgs PRIVATE fivebar::warnings)
