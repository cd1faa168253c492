# The robot's drives behind one interface (enable, read the encoders, write torques, a clock: the
# role of ros2_control's hardware components), and the playback of a recorded run as one. The
# executor links this only; the backends that need more are apart.
add_library(fivebar_drives
  src/drive.cpp
  src/playback_drive.cpp)
add_library(fivebar::drives ALIAS fivebar_drives)
target_include_directories(fivebar_drives PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fivebar_drives PUBLIC fivebar::control PRIVATE fivebar::warnings)

# The simulated plant (libs/sim) as a drive.
add_library(fivebar_drives_sim
  src/simulated_drive.cpp)
add_library(fivebar::drives_sim ALIAS fivebar_drives_sim)
target_link_libraries(fivebar_drives_sim PUBLIC fivebar::drives fivebar::sim PRIVATE fivebar::warnings)

# A recorded run for the playback drive, read from a run log (libs/recorder, the CDR decoded by
# libs/dds).
add_library(fivebar_drives_log
  src/recorded_run.cpp)
add_library(fivebar::drives_log ALIAS fivebar_drives_log)
target_link_libraries(fivebar_drives_log PUBLIC fivebar::drives fivebar::recorder
                      PRIVATE fivebar::contract fivebar::warnings)
