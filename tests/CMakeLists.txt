find_package(GTest REQUIRED)
include(GoogleTest)

# Every tests/unit/*_test.cpp is its own test program, linked with the control core.
file(GLOB HOV_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cpp)
add_library(hov_test_support STATIC ${CMAKE_CURRENT_SOURCE_DIR}/support/alloc_counter.cpp)
target_include_directories(hov_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(hov_test_support PUBLIC hov_core GTest::gtest)

find_library(GLPK_LIBRARY glpk)
find_path(GLPK_INCLUDE_DIR glpk.h)

foreach(test_source ${HOV_UNIT_TESTS})
  get_filename_component(test_name ${test_source} NAME_WE)
  add_executable(${test_name} ${test_source})
  target_link_libraries(${test_name} PRIVATE hov_core hov_test_support GTest::gtest_main)
  if(test_name MATCHES "^launch_")  # the launcher's library (tools/CMakeLists.txt)
    target_link_libraries(${test_name} PRIVATE hov_launch_lib)
  endif()
  if(GLPK_LIBRARY AND GLPK_INCLUDE_DIR)
    target_include_directories(${test_name} PRIVATE ${GLPK_INCLUDE_DIR})
    target_link_libraries(${test_name} PRIVATE ${GLPK_LIBRARY})
    target_compile_definitions(${test_name} PRIVATE HOV_HAVE_GLPK=1)
  endif()
  target_compile_definitions(${test_name} PRIVATE HOV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${test_name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
endforeach()

if(HOV_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# The announcement flood of issue 21 (tests/support/spdp_flood.cpp): a test program in bin/, not installed.
add_executable(hov_spdp_flood ${CMAKE_CURRENT_SOURCE_DIR}/support/spdp_flood.cpp)
target_link_libraries(hov_spdp_flood PRIVATE hov_core CLI11::CLI11 Threads::Threads)  # hov_core: middleware/participant_limits.hpp

# Tests that talk over Fast DDS: each test uses its own domain id (see the test files).
# (Under ASan, one check is off for everything that links the middleware: common/middleware/dds.cpp.)
set(HOV_DDS_TEST_ENV SKIP_DEFAULT_XML_FILE=1)
file(GLOB HOV_DDS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dds/*_test.cpp)
foreach(test_source ${HOV_DDS_TESTS})
  get_filename_component(test_name ${test_source} NAME_WE)
  add_executable(${test_name} ${test_source})
  target_link_libraries(${test_name} PRIVATE hov_middleware GTest::gtest_main Threads::Threads)
  target_compile_definitions(${test_name} PRIVATE HOV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                  HOV_ALLOCATOR_BIN="$<TARGET_FILE:hov_allocator>"
                                                  HOV_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  target_link_libraries(${test_name} PRIVATE hov_core hov_test_support)
  add_dependencies(${test_name} hov_allocator hov_vehicle hov_reference hov_observer hov_kinematics hov_dynamics
                   hov_monitor hov_launch hov_fault hov_topic hov_record hov_bag hov_latency hov_latency_probe hov_pingpong
                   hov_pki_policy hov_fdi hov_spdp_flood)
  gtest_discover_tests(${test_name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS dds ENVIRONMENT "${HOV_DDS_TEST_ENV}")
endforeach()

# A recorded lockstep run read back by independent MCAP/CDR readers from npm (DDS domain 78).
add_test(NAME mcap_recording_independent_reader
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mcap/recording_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/mcap_node 78)
set_tests_properties(mcap_recording_independent_reader PROPERTIES LABELS dds ENVIRONMENT "${HOV_DDS_TEST_ENV}" TIMEOUT 600)

# Test hosts (network namespaces) for multi-host runs (DDS domain 91; needs root).
add_test(NAME test_hosts COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_hosts.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} 91)
set_tests_properties(test_hosts PROPERTIES LABELS cli ENVIRONMENT "${HOV_DDS_TEST_ENV}" TIMEOUT 120)

# Host firewall rules (deploy/firewall/hov_nft.sh) against issue 21's flood on test hosts hovfw1-3
# (10.77.82.0/24, DDS domain 82; needs root and nft).
add_test(NAME firewall_rules COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/firewall_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} 82)
set_tests_properties(firewall_rules PROPERTIES LABELS cli ENVIRONMENT "${HOV_DDS_TEST_ENV}" TIMEOUT 240)

# Command-line behaviour of the scenario runner.
add_test(NAME scenario_cli_errors
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/scenario_errors.sh $<TARGET_FILE:hov_scenario> ${PROJECT_SOURCE_DIR})
set_tests_properties(scenario_cli_errors PROPERTIES LABELS cli)
# The paper study's batch runner and report, end to end, with headless Chromium (no DDS).
add_test(NAME report_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/report_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
set_tests_properties(report_cli PROPERTIES LABELS cli TIMEOUT 300)
# Command line of the stack's programs (DDS domain 65).
add_test(NAME node_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/node_cli.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} 65)
set(HOV_NODE_CLI_ENV ${HOV_DDS_TEST_ENV})
if(HOV_SANITIZE OR HOV_TSAN)  # both runtimes intercept mlockall and report success
  list(APPEND HOV_NODE_CLI_ENV HOV_SANITIZED=1)
endif()
set_tests_properties(node_cli PROPERTIES LABELS cli ENVIRONMENT "${HOV_NODE_CLI_ENV}")
# hov_record -o FILE started again writes FILE.1.mcap, ..., never overwrites (DDS domain 57).
add_test(NAME record_no_overwrite
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/record_no_overwrite.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} 57)
set_tests_properties(record_no_overwrite PROPERTIES LABELS cli ENVIRONMENT "${HOV_DDS_TEST_ENV}" TIMEOUT 120)

# The Debian package (cpack -G DEB), built once (fixture hov_package), then used from an extracted
# copy (DDS domain 222) and, as root, installed into a throw-away root on three test hosts
# (domain 223, test hosts hpk1-3 on 10.77.98.0/24): tests/cli/package_test.sh.
add_test(NAME package_build COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/package_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} 0 build)
set_tests_properties(package_build PROPERTIES LABELS cli TIMEOUT 300 FIXTURES_SETUP hov_package)
add_test(NAME package_extracted COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/package_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} 222 extracted)
add_test(NAME package_installed COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/package_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} 223 installed)
set_tests_properties(package_extracted package_installed PROPERTIES LABELS "cli;dds" TIMEOUT 600 FIXTURES_REQUIRED hov_package
                     SKIP_RETURN_CODE 77)

# --- launcher tests ---
# The library (stack files, commands, hosts, discovery, security, systemd units) is tested by
# tests/unit/launch_test.cpp; here hov_launch itself, with fake components
# (tests/cli/launch_fixtures/fake_node.sh): supervision and one dry run and --emit-systemd run, one
# case per behaviour, each in its own temporary directory (safe under ctest -j).
foreach(launch_case argv streams ends_stack restart restart_limit restart_always failure sigterm watchdog second_signal
                    escaped_helper start_failure dry_run discovery_run netns_run emit_systemd)
  add_test(NAME launch_${launch_case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/launch_test.sh $<TARGET_FILE:hov_launch> ${PROJECT_SOURCE_DIR}
                   ${launch_case})
  set_tests_properties(launch_${launch_case} PROPERTIES LABELS cli TIMEOUT 90)
endforeach()
# --- launcher tests ---

# The DDS Security PKI tool (bin/hov_pki, from tools/pki/hov_pki) and its policy reader
# (bin/hov_pki_policy, from tools/pki_policy, which hov_pki runs from its own directory): openssl, no DDS.
add_test(NAME pki_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/pki_test.sh ${CMAKE_BINARY_DIR}/bin/hov_pki ${PROJECT_SOURCE_DIR})
set_tests_properties(pki_cli PROPERTIES LABELS cli TIMEOUT 300 REQUIRED_FILES $<TARGET_FILE:hov_pki_policy>)

# --- interoperability with another DDS implementation ---
# A Cyclone DDS 0.10 participant built from idl/hov_msgs.idl with Cyclone's own IDL compiler (no
# -f case-sensitive: the IDL's names are distinct ignoring case) reads the Fast DDS vehicle's
# states and writes a thruster fault the vehicle applies (DDS domain 187). Debian 12 packages
# cyclonedds-dev and cyclonedds-tools (tools/setup.sh); without them the test is not built.
find_package(CycloneDDS QUIET)
if(CycloneDDS_FOUND)
  idlc_generate(TARGET hov_msgs_cyclone FILES ${PROJECT_SOURCE_DIR}/idl/hov_msgs.idl)
  add_executable(hov_cyclone_peer ${CMAKE_CURRENT_SOURCE_DIR}/interop/cyclone_peer.c)
  target_link_libraries(hov_cyclone_peer PRIVATE hov_msgs_cyclone CycloneDDS::ddsc m)
  set_target_properties(hov_cyclone_peer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  add_test(NAME cyclone_interop
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/interop/cyclone_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} 187)
  set_tests_properties(cyclone_interop PROPERTIES LABELS dds ENVIRONMENT "${HOV_DDS_TEST_ENV}" TIMEOUT 120)
else()
  message(STATUS "Cyclone DDS not found: the interoperability test (tests/interop) is not built")
endif()

# Repository hygiene: no core dump, recording or file over 1 MB outside tests/data/ is tracked.
add_test(NAME tracked_files COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/tracked_files_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(tracked_files PROPERTIES LABELS cli SKIP_RETURN_CODE 77)
