# The idlc-generated C types of idl/fivebar/*.idl, compiled once. Consumers include
# "fivebar/plan.h", "fivebar/environment.h", "fivebar/execution.h", "fivebar/status.h",
# "fivebar/topics.h", "fivebar/limits.h".
set(fivebar_idl_dir ${PROJECT_SOURCE_DIR}/idl)
set(fivebar_idl_files
  ${fivebar_idl_dir}/fivebar/plan.idl
  ${fivebar_idl_dir}/fivebar/environment.idl
  ${fivebar_idl_dir}/fivebar/execution.idl
  ${fivebar_idl_dir}/fivebar/status.idl
  ${fivebar_idl_dir}/fivebar/topics.idl
  ${fivebar_idl_dir}/fivebar/limits.idl)
idlc_generate(TARGET fivebar_msgs_idl BASE_DIR ${fivebar_idl_dir} INCLUDES ${fivebar_idl_dir}
              FILES ${fivebar_idl_files})
# The generated sources (an INTERFACE property of fivebar_msgs_idl) are compiled here only.
add_library(fivebar_msgs STATIC)
add_library(fivebar::msgs ALIAS fivebar_msgs)
target_link_libraries(fivebar_msgs PRIVATE fivebar_msgs_idl PUBLIC CycloneDDS::ddsc)
target_include_directories(fivebar_msgs PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
set_target_properties(fivebar_msgs PROPERTIES POSITION_INDEPENDENT_CODE ON)
