cmake_minimum_required(VERSION 3.25)
project(rovbench VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The libraries also go into the Python module (a shared object), so they are built as PIC.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ROVBENCH_BUILD_TESTS "Build the unit tests" ON)
option(ROVBENCH_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)
option(ROVBENCH_BUILD_WEB "Build the browser viewer's page (needs Node.js and npm at build time only)" ON)
option(ROVBENCH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 at -O3 reports -Wrestrict inside libstdc++'s char_traits for ordinary std::string
  # concatenation (GCC bug 105329, fixed in 13); the warning is false and would bury real ones.
  add_compile_options(-Wno-restrict)
endif()
if(ROVBENCH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot-c++)
pkg_check_modules(DLIB REQUIRED IMPORTED_TARGET dlib-1)
pkg_check_modules(FUZZYLITE REQUIRED IMPORTED_TARGET fuzzylite)
find_library(ALGLIB_LIBRARY alglib REQUIRED)
find_path(ALGLIB_INCLUDE_DIR libalglib/optimization.h REQUIRED)

find_package(Threads REQUIRED)

# Model, simulation and analysis: no file formats, no plotting.
add_library(rovbench_core
  src/model/vehicle.cc
  src/model/dynamics.cc
  src/model/reduced_models.cc
  src/sim/scenario.cc
  src/sim/simulator.cc
  src/analysis/state_space.cc
  src/analysis/book_linear.cc
  src/analysis/linearize.cc
  src/analysis/properties.cc
  src/analysis/frequency.cc
  src/analysis/interaction.cc
  src/analysis/time_response.cc
  src/analysis/report.cc
  src/control/allocation.cc
  src/control/backstepping_book.cc
  src/control/controllers.cc
  src/control/factory.cc
  src/control/fuzzy.cc
  src/control/metrics.cc
  src/control/mpc.cc
  src/control/mpc_controllers.cc
  src/control/reference.cc
  src/sim/closed_loop.cc
  src/sim/live.cc
  src/identification/experiments.cc
  src/identification/free_decay.cc
  src/identification/least_squares.cc
  src/identification/methods.cc
  src/study/uncertainty.cc
  src/study/montecarlo.cc
)
add_library(rovbench::core ALIAS rovbench_core)
target_include_directories(rovbench_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
find_library(SLICOT_LIBRARY slicot REQUIRED)
find_package(LAPACK REQUIRED)
target_link_libraries(rovbench_core PUBLIC Eigen3::Eigen Boost::headers fmt::fmt PRIVATE ${SLICOT_LIBRARY} LAPACK::LAPACK gfortran PkgConfig::DLIB ${ALGLIB_LIBRARY})
target_include_directories(rovbench_core PRIVATE ${ALGLIB_INCLUDE_DIR})
# Debian's libfuzzylite.so also exports a main() (its console); every executable here defines its own
# main in an object file or links gtest_main ahead of the core's dependencies, so that one wins.
target_link_libraries(rovbench_core PRIVATE PkgConfig::FUZZYLITE)
target_link_libraries(rovbench_core PUBLIC Threads::Threads)  # the Monte Carlo workers
target_compile_definitions(rovbench_core PRIVATE ROVBENCH_FUZZY_DIR="${PROJECT_SOURCE_DIR}/data/fuzzy")

# File formats and plots.
add_library(rovbench_io
  src/io/yaml_util.cc
  src/io/vehicle_yaml.cc
  src/io/scenario_yaml.cc
  src/io/results.cc
  src/io/plot.cc
  src/io/atomic_file.cc
  src/io/analysis_plots.cc
  src/io/analysis_report.cc
  src/io/comparison_report.cc
  src/io/identification_data.cc
  src/io/identification_plots.cc
  src/io/mat_interchange.cc
  src/io/uncertainty_yaml.cc
  src/io/montecarlo_report.cc
)
add_library(rovbench::io ALIAS rovbench_io)
target_link_libraries(rovbench_io PUBLIC rovbench::core yaml-cpp PRIVATE nlohmann_json::nlohmann_json PkgConfig::MATIO PkgConfig::PLPLOT)
target_compile_definitions(rovbench_io PRIVATE ROVBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The viewer's server (Boost.Beast, header-only in Debian's libboost-dev) and what it sends.
add_library(rovbench_web
  src/web/server.cc
  src/web/viewer_data.cc
)
add_library(rovbench::web ALIAS rovbench_web)
target_link_libraries(rovbench_web PUBLIC rovbench::io PRIVATE Boost::headers Threads::Threads nlohmann_json::nlohmann_json)

# The page: three.js and uPlot from npm, bundled by Vite into build/<preset>/web, which the server
# reads at start; users need no Node.js at run time. node_modules lives in web/ (git-ignored) and is
# refreshed by `npm ci` only when the lock file changes.
set(ROVBENCH_WEB_OUT ${CMAKE_BINARY_DIR}/web)
if(ROVBENCH_BUILD_WEB)
  find_program(NPM_EXECUTABLE npm REQUIRED)
  find_program(NODE_EXECUTABLE node REQUIRED)
  set(web_dir ${PROJECT_SOURCE_DIR}/web)
  file(GLOB_RECURSE web_sources CONFIGURE_DEPENDS ${web_dir}/src/*)
  add_custom_command(
    OUTPUT ${web_dir}/node_modules/.package-lock.json
    COMMAND ${NPM_EXECUTABLE} ci --no-audit --no-fund --loglevel=error
    DEPENDS ${web_dir}/package.json ${web_dir}/package-lock.json
    WORKING_DIRECTORY ${web_dir}
    COMMENT "npm ci: the viewer's packages")
  add_custom_command(
    OUTPUT ${ROVBENCH_WEB_OUT}/index.html
    COMMAND ${CMAKE_COMMAND} -E env ROVBENCH_WEB_OUT=${ROVBENCH_WEB_OUT} ${NPM_EXECUTABLE} run --silent build
    DEPENDS ${web_dir}/node_modules/.package-lock.json ${web_dir}/index.html ${web_dir}/vite.config.js ${web_sources}
    WORKING_DIRECTORY ${web_dir}
    COMMENT "vite build: the viewer's page")
  add_custom_target(web_page ALL DEPENDS ${ROVBENCH_WEB_OUT}/index.html)
endif()

add_executable(rovbench
  apps/rovbench/main.cc
  apps/rovbench/cmd_simulate.cc
  apps/rovbench/cmd_vehicle.cc
  apps/rovbench/cmd_analyze.cc
  apps/rovbench/cmd_control.cc
  apps/rovbench/cmd_compare.cc
  apps/rovbench/cmd_experiment.cc
  apps/rovbench/cmd_identify.cc
  apps/rovbench/cli_util.cc
  apps/rovbench/closed_loop_setup.cc
  apps/rovbench/cmd_view.cc
  apps/rovbench/cmd_live.cc
  apps/rovbench/web_util.cc
  apps/rovbench/cmd_montecarlo.cc
)
target_link_libraries(rovbench PRIVATE rovbench::io rovbench::web CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(rovbench PRIVATE ROVBENCH_WEB_DIR_DEFAULT="${ROVBENCH_WEB_OUT}")
if(ROVBENCH_BUILD_WEB)
  add_dependencies(rovbench web_page)
endif()

# The Python module `rovbench` (pybind11, numpy): build/<preset>/python/rovbench/{__init__.py,
# _rovbench*.so}, imported with PYTHONPATH=build/<preset>/python (docs/python.md). Not in the sanitizer
# build: an ASan extension needs libasan preloaded into the interpreter.
option(ROVBENCH_BUILD_PYTHON "Build the Python module rovbench (pybind11, numpy)" ON)
if(ROVBENCH_BUILD_PYTHON AND NOT ROVBENCH_SANITIZE)
  # Debian's interpreter, where python3-numpy and python3-pytest live (the `python3` first on PATH
  # may be another one without them).
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the rovbench module")
  find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.10 CONFIG REQUIRED)
  # NO_EXTRAS: no LTO; the static libraries are not LTO objects, and the LTO link costs a minute here.
  pybind11_add_module(rovbench_python MODULE NO_EXTRAS python/rovbench_py.cc)
  set_target_properties(rovbench_python PROPERTIES OUTPUT_NAME _rovbench
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/rovbench)
  target_link_libraries(rovbench_python PRIVATE rovbench::io)
  # The package's pure-Python files (__init__.py, dask.py) beside the extension.
  file(GLOB rovbench_py_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/python/rovbench/*.py)
  add_custom_command(TARGET rovbench_python POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${rovbench_py_files} ${CMAKE_BINARY_DIR}/python/rovbench/)
endif()

if(ROVBENCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ROVBENCH_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
