# The Foxglove WebSocket protocol (libs/foxglove): the protocol's messages and the IDL schema texts
# (fivebar::foxglove), and the server on websocketpp + standalone asio (fivebar::foxglove_server,
# C++17: websocketpp 0.8 does not compile as C++20). Neither knows anything of DDS.
find_path(WEBSOCKETPP_INCLUDE_DIR websocketpp/server.hpp REQUIRED)
find_path(ASIO_INCLUDE_DIR asio.hpp REQUIRED)
find_package(Threads REQUIRED)

set(fivebar_contract_idl fivebar/plan.idl fivebar/environment.idl fivebar/execution.idl
                         fivebar/status.idl)
set(idl_sources)
foreach(file ${fivebar_contract_idl})
  list(APPEND idl_sources ${PROJECT_SOURCE_DIR}/idl/${file})
endforeach()
string(REPLACE ";" "," idl_file_list "${fivebar_contract_idl}")
set(inlined_dir ${CMAKE_CURRENT_BINARY_DIR}/inlined_idl)
set(schemas_cpp ${CMAKE_CURRENT_BINARY_DIR}/idl_schemas.cpp)
add_custom_command(
  OUTPUT ${schemas_cpp}
  COMMAND ${CMAKE_COMMAND} -DIDL_DIR=${PROJECT_SOURCE_DIR}/idl -DFILES=${idl_file_list}
          -DOUT_DIR=${inlined_dir} -DOUTPUT=${schemas_cpp}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/inline_idl.cmake
  DEPENDS ${idl_sources} ${CMAKE_CURRENT_SOURCE_DIR}/inline_idl.cmake
  COMMENT "Inlining idl/ into self-contained schema texts" VERBATIM)

add_library(fivebar_foxglove STATIC src/protocol.cpp ${schemas_cpp})
add_library(fivebar::foxglove ALIAS fivebar_foxglove)
target_include_directories(fivebar_foxglove PUBLIC include)
target_link_libraries(fivebar_foxglove PUBLIC nlohmann_json::nlohmann_json
                      PRIVATE fivebar::warnings)

add_library(fivebar_foxglove_server STATIC src/server.cpp)
add_library(fivebar::foxglove_server ALIAS fivebar_foxglove_server)
set_target_properties(fivebar_foxglove_server PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
target_include_directories(fivebar_foxglove_server SYSTEM PRIVATE ${WEBSOCKETPP_INCLUDE_DIR}
                           ${ASIO_INCLUDE_DIR})
target_link_libraries(fivebar_foxglove_server PUBLIC fivebar::foxglove spdlog::spdlog
                      Threads::Threads PRIVATE fivebar::warnings)
