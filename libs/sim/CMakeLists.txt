add_library(fivebar_sim
  src/plant.cpp)
add_library(fivebar::sim ALIAS fivebar_sim)
target_include_directories(fivebar_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fivebar_sim PUBLIC fivebar::dynamics PRIVATE fivebar::warnings)
