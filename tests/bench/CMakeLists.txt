find_package(benchmark REQUIRED)
# Every tests/bench/*_bench.cpp is its own Google Benchmark program (not run by ctest).
file(GLOB HOV_BENCHMARKS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(bench_source ${HOV_BENCHMARKS})
  get_filename_component(bench_name ${bench_source} NAME_WE)
  add_executable(${bench_name} ${bench_source})
  target_link_libraries(${bench_name} PRIVATE hov_core benchmark::benchmark benchmark::benchmark_main)
  target_compile_definitions(${bench_name} PRIVATE HOV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(bench_name MATCHES "^cdr_")  # the generated topic types
    target_link_libraries(${bench_name} PRIVATE hov_idl)
  endif()
endforeach()
