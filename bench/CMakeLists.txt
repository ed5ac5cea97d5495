# SPDX-License-Identifier: MIT
# Micro-benchmarks (google/benchmark). Each bench/<name>.cpp becomes the program <name>.
find_package(benchmark REQUIRED)

file(GLOB curio_benchmarks CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(bench_source ${curio_benchmarks})
  get_filename_component(bench_name ${bench_source} NAME_WE)
  add_executable(${bench_name} ${bench_source})
  target_link_libraries(${bench_name} PRIVATE curio_nn benchmark::benchmark
                                              benchmark::benchmark_main)
endforeach()
