# The executor of one robot without DDS: its drives (libs/drives) and the supervisor stepped by a
# real-time loop (absolute deadlines, SCHED_FIFO when permitted), wait-free queues to the service
# threads, loop timing statistics.
add_library(fivebar_execution
  src/realtime.cpp
  src/loop_statistics.cpp
  src/executor.cpp
  src/execution_loop.cpp
  src/control_ownership.cpp
  src/robot_claim.cpp)
add_library(fivebar::execution ALIAS fivebar_execution)
target_include_directories(fivebar_execution PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fivebar_execution PUBLIC fivebar::control fivebar::drives PRIVATE fivebar::warnings)
