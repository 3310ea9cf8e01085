cmake_minimum_required(VERSION 3.22)
project(hov_ftc VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HOV_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HOV_BUILD_TESTS "Build the unit and integration tests" ON)
option(HOV_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(HOV_WERROR "Treat warnings as errors" OFF)
option(HOV_TSAN "Build with ThreadSanitizer (not with HOV_SANITIZE); tests run with tests/tsan.supp" OFF)
option(HOV_FUZZ "Build the libFuzzer targets of tests/fuzz (needs clang; tools/fuzz.sh)" OFF)

include(GNUInstallDirs)
# Every program in <build>/bin, so the launcher finds the components next to itself; the
# deployable files (deploy/) in <build>/share/hov_ftc, a link, where an installed program finds
# them (common/core/data_files.hpp): the build tree has the layout of an installation.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(HOV_DATA_SUBDIR ${CMAKE_INSTALL_DATADIR}/${PROJECT_NAME})
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_DATADIR})
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/deploy ${CMAKE_BINARY_DIR}/${HOV_DATA_SUBDIR} SYMBOLIC)

add_compile_options(-Wall -Wextra)
if(HOV_WERROR)
  add_compile_options(-Werror)
endif()
if(HOV_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  # GCC 12 reports false -Wmaybe-uninitialized inside libstdc++'s std::regex when sanitizers change
  # its inlining (the tests' log parsing); the Release build keeps the warning on.
  add_compile_options(-Wno-maybe-uninitialized)
  add_link_options(-fsanitize=address,undefined)
endif()

if(HOV_TSAN)
  if(HOV_SANITIZE)
    message(FATAL_ERROR "HOV_TSAN and HOV_SANITIZE exclude each other (ThreadSanitizer cannot run with ASan)")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(HOV_FUZZ)
  if(HOV_TSAN)
    message(FATAL_ERROR "HOV_FUZZ (ASan) and HOV_TSAN exclude each other")
  endif()
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HOV_FUZZ needs clang (libFuzzer): CC=clang CXX=clang++ cmake -DHOV_FUZZ=ON ...")
  endif()
  # Everything instrumented for coverage and checked by ASan/UBSan; the targets link libFuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3 REQUIRED)   # the study's run records (JSON lines)
find_package(Boost 1.74 REQUIRED)        # Boost.Math (header-only): Student-t quantiles of the study
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(components)
add_subdirectory(tools)

# cmake --install and the Debian package (cpack -G DEB): the programs (components/ and tools/
# install theirs) in bin/, the deployable files in share/hov_ftc/ (deploy/ less what a site makes
# itself, plus the IDL), the documentation in share/doc/hov-ftc/. README.md, "Install".
install(DIRECTORY deploy/ DESTINATION ${HOV_DATA_SUBDIR}
        PATTERN security/local EXCLUDE
        PATTERN netns/*.sh PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
install(DIRECTORY idl/ DESTINATION ${HOV_DATA_SUBDIR}/idl FILES_MATCHING PATTERN *.idl)
set(HOV_DOC_DIR ${CMAKE_INSTALL_DATADIR}/doc/hov-ftc)   # the Debian package's name
install(FILES README.md DESTINATION ${HOV_DOC_DIR})
install(DIRECTORY docs/ DESTINATION ${HOV_DOC_DIR})

set(CPACK_PACKAGE_NAME hov-ftc)
set(CPACK_PACKAGE_VENDOR "HOV fault-tolerant control project")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Fault-tolerant trajectory tracking for a human-occupied underwater vehicle over Fast DDS")
set(CPACK_PACKAGE_DESCRIPTION "The control stages of the vehicle (simulator, reference, current observer, QPSO-MPC\nkinematics, adaptive dynamics, fault-tolerant thrust allocation, fault detection) as Fast DDS\nprograms, with the launcher, fault, topic, recording and PKI tools and the deployable files\n(vehicle models, scenarios, stacks, node configs, QoS profiles, the IDL, the security policy).")
set(CPACK_PACKAGE_CONTACT "HOV FTC maintainers <hov-ftc@localhost>")
set(CPACK_PACKAGE_INSTALL_DIRECTORY /usr)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
# The shared libraries the programs link (Fast DDS 2.9, spdlog, fmt, yaml-cpp, zstd, ...) as
# dpkg-shlibdeps computes them; the rest is what the scripts and the launcher run.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "bash, openssl")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "fastdds-tools, iproute2")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "openssh-client, systemd")
set(CPACK_STRIP_FILES ON)
set(CPACK_SOURCE_GENERATOR "")
include(CPack)

if(HOV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HOV_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
