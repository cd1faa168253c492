# The services of the mesh (DESIGN.md §1): a main and a thin service class each.
function(fivebar_add_service name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/tools/generated)
  target_link_libraries(${name} PRIVATE fivebar::service fivebar::contract fivebar::model ${ARG_LIBS}
                        fivebar::warnings)
endfunction()

fivebar_add_service(fivebar-envd
  SOURCES envd/main.cpp envd/environment_service.cpp envd/environment_state.cpp envd/map_cache.cpp
  LIBS fivebar::wire fivebar::workspace nlohmann_json::nlohmann_json)

fivebar_add_service(fivebar-plannerd
  SOURCES plannerd/main.cpp plannerd/planner_service.cpp
  LIBS fivebar::wire fivebar::trajectory fivebar::planning)

fivebar_add_service(fivebar-execd
  SOURCES execd/main.cpp execd/execution_service.cpp execd/robot_claim_watch.cpp
  LIBS fivebar::wire fivebar::execution fivebar::drives_sim fivebar::drives_log)

fivebar_add_service(fivebar-logd
  SOURCES logd/main.cpp logd/logger_service.cpp logd/recording.cpp
  LIBS fivebar::recorder fivebar::foxglove)

fivebar_add_service(fivebar-bridge
  SOURCES bridge/main.cpp bridge/bridge_service.cpp bridge/panel_actions.cpp
  LIBS fivebar::foxglove_server fivebar::kinematics fivebar::wire fivebar::trajectory
       fivebar::plot fivebar::mesh_client)
# The control panel's page (web/), served by the bridge from the source tree unless --web-dir.
target_compile_definitions(fivebar-bridge PRIVATE FIVEBAR_WEB_DIR="${PROJECT_SOURCE_DIR}/web")
