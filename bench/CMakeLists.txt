# Google Benchmark micro-benchmarks of the engine kernels (not run by CTest: benchmarks
# are measured, never timed inside unit tests).
find_package(benchmark REQUIRED)
add_executable(arenite_microbench kernels_bench.cpp)
target_link_libraries(arenite_microbench PRIVATE arenite_sample benchmark::benchmark)
