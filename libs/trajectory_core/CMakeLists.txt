# The trajectory core: sampled trajectories, their caps, and the one motion checker. What the
# executor and the A* planner need, without the timing methods and NLopt.
add_library(fivebar_trajectory_core
  src/limits.cpp
  src/trajectory.cpp
  src/motion_checker.cpp)
add_library(fivebar::trajectory_core ALIAS fivebar_trajectory_core)
target_include_directories(fivebar_trajectory_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fivebar_trajectory_core
  PUBLIC fivebar::kinematics fivebar::dynamics fivebar::workspace
  PRIVATE fivebar::warnings)
