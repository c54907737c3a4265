find_package(benchmark REQUIRED)
add_executable(rovbench_bench bench_core.cc bench_mpc.cc bench_fuzzy.cc bench_montecarlo.cc bench_suite.cc bench_batch.cc
  bench_learn.cc)
target_link_libraries(rovbench_bench PRIVATE rovbench::study rovbench::io rovbench::learn benchmark::benchmark)
target_compile_definitions(rovbench_bench PRIVATE ROVBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The viewer and live server under load, and the live soak (make load, make soak; docs/reliability.md):
# a client of `rovbench live`, so it needs no rovbench library.
add_executable(server_load server_load.cc)
target_include_directories(server_load PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(server_load PRIVATE Boost::headers Threads::Threads)
