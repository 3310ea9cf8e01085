# Command-line tools. Each tools/<name>/main.cpp becomes the program hov_<name>, with the other
# .cpp files of its directory; for the tools in HOV_TOOL_LIBRARIES those are instead the static
# library hov_<name>_lib (include directory tools/<name>), which the unit tests link too:
# hov_launch_lib (stack files, placement, discovery, security, systemd units, supervision;
# tests/unit/launch_test.cpp). The other tools stay one program each.
set(HOV_TOOL_LIBRARIES launch)
file(GLOB HOV_TOOL_DIRS LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(tool_dir ${HOV_TOOL_DIRS})
  if(IS_DIRECTORY ${tool_dir} AND EXISTS ${tool_dir}/main.cpp)
    get_filename_component(tool_name ${tool_dir} NAME)
    file(GLOB tool_sources CONFIGURE_DEPENDS ${tool_dir}/*.cpp)
    if(tool_name IN_LIST HOV_TOOL_LIBRARIES)
      list(REMOVE_ITEM tool_sources ${tool_dir}/main.cpp)
      add_library(hov_${tool_name}_lib STATIC ${tool_sources})
      target_include_directories(hov_${tool_name}_lib PUBLIC ${tool_dir})
      target_link_libraries(hov_${tool_name}_lib PUBLIC hov_core)
      set(tool_sources ${tool_dir}/main.cpp)
    endif()
    add_executable(hov_${tool_name} ${tool_sources})
    target_link_libraries(hov_${tool_name} PRIVATE hov_core hov_middleware CLI11::CLI11)
    if(tool_name IN_LIST HOV_TOOL_LIBRARIES)
      target_link_libraries(hov_${tool_name} PRIVATE hov_${tool_name}_lib)
    endif()
    install(TARGETS hov_${tool_name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()

# hov_latency looks its baselines' programs up in $PATH as the launcher does.
target_link_libraries(hov_latency PRIVATE hov_launch_lib)

# hov_pki (tools/pki/hov_pki, a bash script: the DDS Security PKI) is copied to bin/ and installed
# beside the programs. It finds its default policy and governance template in the data directory
# (security/ of ../share/hov_ftc from itself, as the programs do) and reads the policy files with
# hov_pki_policy (tools/pki_policy, built by the loop above), which it finds next to itself.
file(COPY ${CMAKE_CURRENT_SOURCE_DIR}/pki/hov_pki DESTINATION ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
     FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
install(PROGRAMS ${CMAKE_CURRENT_SOURCE_DIR}/pki/hov_pki DESTINATION ${CMAKE_INSTALL_BINDIR})
