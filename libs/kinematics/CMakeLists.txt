add_library(fivebar_kinematics
  src/five_bar.cpp
  src/link_geometry.cpp)
add_library(fivebar::kinematics ALIAS fivebar_kinematics)
target_include_directories(fivebar_kinematics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fivebar_kinematics PUBLIC fivebar::model Eigen3::Eigen
                      PRIVATE fcl fivebar::warnings)
