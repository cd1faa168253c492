add_library(fivebar_workspace
  src/area.cpp
  src/grid.cpp
  src/joint_map.cpp
  src/obstacles.cpp
  src/obstacles_yaml.cpp
  src/parallel.cpp
  src/paving.cpp
  src/singularity_loci.cpp)
add_library(fivebar::workspace ALIAS fivebar_workspace)
target_include_directories(fivebar_workspace PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fivebar_workspace PUBLIC fivebar::kinematics
                      PRIVATE fcl fivebar::yaml fivebar::warnings)
