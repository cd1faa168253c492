add_library(fivebar_model
  src/robot_model.cpp
  src/robot_yaml.cpp)
add_library(fivebar::model ALIAS fivebar_model)
target_include_directories(fivebar_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fivebar_model PRIVATE fivebar::yaml fivebar::warnings)
