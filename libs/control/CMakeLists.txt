add_library(fivebar_control
  src/encoder.cpp
  src/controller.cpp
  src/supervisor.cpp)
add_library(fivebar::control ALIAS fivebar_control)
target_include_directories(fivebar_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fivebar_control PUBLIC fivebar::dynamics fivebar::trajectory_core PRIVATE fivebar::warnings)
