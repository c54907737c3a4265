# A controller plugin built out of tree against an installed rovbench (docs/plugins.md):
#   cmake -S examples/plugin -B build/plugin -DCMAKE_PREFIX_PATH=PREFIX && cmake --build build/plugin
#   PREFIX/bin/rovbench suite run --plugin build/plugin/libexample_controllers.so \
#       --controller example-sliding-mode --out results/sliding-mode
cmake_minimum_required(VERSION 3.25)
project(rovbench_plugin_example LANGUAGES CXX)

find_package(rovbench 0.1 CONFIG REQUIRED)

# MODULE: loaded with dlopen, never linked against. rovbench::control brings the Controller base
# class, the factory's types and the model (the static libraries are linked into the plugin).
add_library(example_controllers MODULE sliding_mode.cc)
target_link_libraries(example_controllers PRIVATE rovbench::control)
# Only the two entry points of ROVBENCH_PLUGIN need to be visible.
set_target_properties(example_controllers PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
