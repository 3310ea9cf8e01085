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
option(HOV_FUZZ "Build the libFuzzer targets of tests/fuzz (needs clang; tools/fuzz.sh)" OFF)

# Every program in <build>/bin, so the launcher finds the components next to itself.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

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

if(HOV_FUZZ)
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
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(components)
add_subdirectory(tools)

if(HOV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HOV_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
