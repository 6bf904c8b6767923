# Google Benchmark micro-benchmarks: bench/*_bench.cc, one binary.
file(GLOB _bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
if(_bench_srcs)
  add_executable(loadkit_benchmarks ${_bench_srcs})
  target_link_libraries(loadkit_benchmarks PRIVATE loadkit_agent loadkit_kitchen loadkit_nets
                        loadkit_engine loadkit_arena benchmark::benchmark benchmark::benchmark_main)
endif()
