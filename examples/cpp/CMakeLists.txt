# A project of its own that uses an installed rovbench:
#   cmake -S examples/cpp -B build/example -DCMAKE_PREFIX_PATH=PREFIX && cmake --build build/example
cmake_minimum_required(VERSION 3.25)
project(rovbench_example LANGUAGES CXX)

find_package(rovbench 0.1 CONFIG REQUIRED)

# Everything, through the umbrella header rovbench/rovbench.h.
add_executable(book_runs book_runs.cc)
target_link_libraries(book_runs PRIVATE rovbench::rovbench)

# One layer alone: the dynamics need only rovbench::model (and so only Eigen in its headers).
add_executable(model_only model_only.cc)
target_link_libraries(model_only PRIVATE rovbench::model)
