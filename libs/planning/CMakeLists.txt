add_library(fivebar_planning
  src/planner.cpp
  src/search.cpp)
add_library(fivebar::planning ALIAS fivebar_planning)
target_include_directories(fivebar_planning PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fivebar_planning PUBLIC fivebar::trajectory_core PRIVATE fivebar::warnings)
