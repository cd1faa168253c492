# The services of the mesh (DESIGN.md §1): a main and a thin service class each.
add_executable(fivebar-envd
  envd/main.cpp
  envd/environment_service.cpp
  envd/map_cache.cpp)
target_include_directories(fivebar-envd PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/tools/generated)
target_link_libraries(fivebar-envd PRIVATE fivebar::wire fivebar::service fivebar::dds fivebar::workspace
                      fivebar::warnings)

add_executable(fivebar-plannerd
  plannerd/main.cpp
  plannerd/planner_service.cpp)
target_include_directories(fivebar-plannerd PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/tools/generated)
target_link_libraries(fivebar-plannerd PRIVATE fivebar::wire fivebar::service fivebar::dds fivebar::trajectory
                      fivebar::planning fivebar::warnings)

add_executable(fivebar-execd
  execd/main.cpp
  execd/execution_service.cpp)
target_include_directories(fivebar-execd PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/tools/generated)
target_link_libraries(fivebar-execd PRIVATE fivebar::wire fivebar::service fivebar::dds fivebar::execution
                      fivebar::warnings)
add_executable(fivebar-logd
  logd/main.cpp
  logd/logger_service.cpp
  logd/recording.cpp)
target_include_directories(fivebar-logd PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/tools/generated)
target_link_libraries(fivebar-logd PRIVATE fivebar::service fivebar::dds fivebar::recorder fivebar::warnings)
