add_subdirectory(model)
add_subdirectory(kinematics)
add_subdirectory(msgs)
add_subdirectory(dds)
