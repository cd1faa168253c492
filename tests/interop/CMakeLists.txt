# Interop with another DDS vendor (issues 6 and 18): a client on eProsima Fast DDS 2.x, with C++ types
# that fastddsgen makes from idl/ at build time, asks a real fivebar-plannerd for a plan (the test
# checks the answer with our own validator) and calls every request/reply pair of the mesh at
# Fast DDS's default resource limits. Built when Fast DDS is found; FIVEBAR_REQUIRE_FASTDDS
# (tools/test.sh turns it on, tools/setup.sh installs the packages) makes a missing Fast DDS an error.
find_package(fastrtps 2 QUIET)
find_package(fastcdr QUIET)
if(NOT fastrtps_FOUND OR NOT fastcdr_FOUND)
  if(FIVEBAR_REQUIRE_FASTDDS)
    message(FATAL_ERROR "Fast DDS (Debian libfastrtps-dev) not found; tools/setup.sh installs it")
  endif()
  message(STATUS "Fast DDS not found: the Fast DDS interop test is not built")
  return()
endif()

# The contract's IDL files into generated/fivebar/ (included as "fivebar/planPubSubTypes.h").
set(generated_dir ${CMAKE_CURRENT_BINARY_DIR}/generated/fivebar)
set(contract_files plan environment execution status)
set(contract_idl)
set(generated_sources)
set(generated_headers)
foreach(name IN LISTS contract_files)
  list(APPEND contract_idl ${PROJECT_SOURCE_DIR}/idl/fivebar/${name}.idl)
  list(APPEND generated_sources ${generated_dir}/${name}.cxx ${generated_dir}/${name}PubSubTypes.cxx)
  list(APPEND generated_headers ${generated_dir}/${name}.h ${generated_dir}/${name}PubSubTypes.h)
endforeach()
add_custom_command(
  OUTPUT ${generated_sources} ${generated_headers}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${generated_dir}
  COMMAND ${FASTDDSGEN_EXECUTABLE} -I ${PROJECT_SOURCE_DIR}/idl -d ${generated_dir} -replace ${contract_idl}
  DEPENDS ${contract_idl}
  COMMENT "fastddsgen: Fast DDS C++ types of idl/fivebar/*.idl"
  VERBATIM)
# Generated code, compiled without our warning flags; its headers count as system headers.
add_library(fivebar_fastdds_types STATIC ${generated_sources})
target_include_directories(fivebar_fastdds_types SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(fivebar_fastdds_types PUBLIC fastrtps fastcdr)

add_executable(fivebar-fastdds-plan-client fastdds_plan_client.cpp)
target_link_libraries(fivebar-fastdds-plan-client PRIVATE fivebar_fastdds_types CLI11::CLI11
                      nlohmann_json::nlohmann_json fivebar::warnings)
set_target_properties(fivebar-fastdds-plan-client PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bin)

fivebar_add_test(test_fastdds_interop
  USES_CLI
  SOURCES test_fastdds_interop.cpp
  LIBS fivebar::contract fivebar::wire fivebar::trajectory fivebar::kinematics nlohmann_json::nlohmann_json)
target_include_directories(test_fastdds_interop PRIVATE ${PROJECT_SOURCE_DIR}/tests/integration/services)
fivebar_runs_services(test_fastdds_interop fivebar-envd fivebar-plannerd fivebar-execd fivebar-logd
                      fivebar-fastdds-plan-client)
target_compile_definitions(test_fastdds_interop PRIVATE
                           FIVEBAR_FASTDDS_CLIENT="$<TARGET_FILE:fivebar-fastdds-plan-client>")
