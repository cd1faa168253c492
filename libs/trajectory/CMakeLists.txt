find_package(NLopt REQUIRED)  # SLSQP/COBYLA for the NLP timing (thesis 6.6.4)

add_library(fivebar_trajectory
  src/profile.cpp
  src/ramped_timing.cpp
  src/straight_line.cpp
  src/cubic_spline.cpp
  src/nlp_timing.cpp
  src/cartesian_path.cpp
  src/random_splines.cpp
  src/joint_path.cpp
  src/topp.cpp
  src/time_optimal.cpp
  src/validator.cpp
  src/trajectory_planner.cpp)
add_library(fivebar::trajectory ALIAS fivebar_trajectory)
target_include_directories(fivebar_trajectory PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fivebar_trajectory
  PUBLIC fivebar::trajectory_core fivebar::planning
  PRIVATE NLopt::nlopt fivebar::warnings)
