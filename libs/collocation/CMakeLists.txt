# The independent minimum-time optimum (direct single shooting, SLSQP) of `fivebar bench limit`
# and of the tests that check the planners against it: its own library, so that it shares no code
# with the planners it checks.
find_package(NLopt REQUIRED)

add_library(fivebar_collocation src/collocation.cpp)
add_library(fivebar::collocation ALIAS fivebar_collocation)
target_include_directories(fivebar_collocation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fivebar_collocation
  PUBLIC fivebar::dynamics fivebar::workspace fivebar::trajectory
  PRIVATE NLopt::nlopt fivebar::warnings)
