find_package(benchmark REQUIRED)
add_executable(rovbench_bench bench_core.cc bench_mpc.cc bench_fuzzy.cc bench_montecarlo.cc bench_suite.cc bench_batch.cc
  bench_learn.cc)
target_link_libraries(rovbench_bench PRIVATE rovbench::study rovbench::io rovbench::learn benchmark::benchmark)
target_compile_definitions(rovbench_bench PRIVATE ROVBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
