add_library(fivebar_dynamics
  src/arm_model.cpp
  src/dynamic_model.cpp
  src/time_scaling.cpp)
add_library(fivebar::dynamics ALIAS fivebar_dynamics)
target_include_directories(fivebar_dynamics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fivebar_dynamics PUBLIC fivebar::kinematics PRIVATE fivebar::warnings)
