# Fuzz targets (libFuzzer; configure with clang and -DHOV_FUZZ=ON, see tools/fuzz.sh). Each
# tests/fuzz/NAME_fuzz.cpp is a program NAME_fuzz; its seed corpus is tests/fuzz/corpus/NAME/.
file(GLOB HOV_FUZZ_TARGETS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
foreach(fuzz_source ${HOV_FUZZ_TARGETS})
  get_filename_component(fuzz_name ${fuzz_source} NAME_WE)
  add_executable(${fuzz_name} ${fuzz_source})
  target_link_options(${fuzz_name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${fuzz_name} PRIVATE hov_core hov_middleware)
  target_compile_definitions(${fuzz_name} PRIVATE HOV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
# The binary seeds (payloads, a small recording) are made, not kept: tools/fuzz.sh runs this first.
add_executable(make_seeds ${CMAKE_CURRENT_SOURCE_DIR}/make_seeds.cpp)
target_link_libraries(make_seeds PRIVATE hov_core hov_middleware)
