add_library(fivebar_trajectory
  src/profile.cpp
  src/straight_line.cpp)
add_library(fivebar::trajectory ALIAS fivebar_trajectory)
target_include_directories(fivebar_trajectory PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fivebar_trajectory PUBLIC fivebar::kinematics PRIVATE fivebar::warnings)
# Cubic splines through waypoints, NLP timing on a fixed path, Cartesian path following (6.6.4, 7.2.6).
target_sources(fivebar_trajectory PRIVATE
  src/cubic_spline.cpp
  src/nlp_timing.cpp
  src/cartesian_path.cpp)
find_package(NLopt REQUIRED)  # SLSQP/COBYLA for the NLP timing (thesis 6.6.4)
target_link_libraries(fivebar_trajectory PRIVATE NLopt::nlopt)
