find_package(benchmark REQUIRED)
add_executable(rovbench_bench bench_core.cc bench_mpc.cc bench_fuzzy.cc bench_montecarlo.cc)
target_link_libraries(rovbench_bench PRIVATE rovbench::study benchmark::benchmark)
