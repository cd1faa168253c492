# The client side of the contract (plan requests, execution commands and their acks) as the CLI
# and fivebar-bridge's panel make them: one place for how a request is built and sent.
add_library(fivebar_mesh_client src/requests.cpp)
add_library(fivebar::mesh_client ALIAS fivebar_mesh_client)
target_include_directories(fivebar_mesh_client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fivebar_mesh_client PUBLIC fivebar::contract fivebar::kinematics
                      PRIVATE fivebar::warnings)
