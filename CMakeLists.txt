cmake_minimum_required(VERSION 3.25)
project(rovbench VERSION 0.1.0 LANGUAGES CXX
  DESCRIPTION "Benchmark simulator and control-design workbench for remotely operated underwater vehicles")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The libraries also go into the Python module (a shared object), so they are built as PIC.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Tests, benchmarks, the page and the Python module are for this project's own build: a project that
# adds rovbench with add_subdirectory gets the libraries and the command line only.
option(ROVBENCH_BUILD_TESTS "Build the unit tests" ${PROJECT_IS_TOP_LEVEL})
option(ROVBENCH_BUILD_BENCHMARKS "Build the Google Benchmark suite" ${PROJECT_IS_TOP_LEVEL})
option(ROVBENCH_BUILD_WEB "Build the browser viewer's page (needs Node.js and npm at build time only)"
  ${PROJECT_IS_TOP_LEVEL})
option(ROVBENCH_BUILD_PYTHON "Build the Python module rovbench (pybind11, numpy)" ${PROJECT_IS_TOP_LEVEL})
option(ROVBENCH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# The libFuzzer targets of tests/fuzz (docs/reliability.md): clang only; every library is built with
# coverage instrumentation (-fsanitize=fuzzer-no-link) and the sanitizers, so that the unit tests of the
# same build run under them too.
option(ROVBENCH_FUZZ "Build the libFuzzer targets (clang; implies ROVBENCH_SANITIZE)" OFF)
option(ROVBENCH_TSAN "Build with ThreadSanitizer (the threaded code's tests, docs/reliability.md)" OFF)
if(ROVBENCH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ROVBENCH_FUZZ needs clang (libFuzzer): configure with the 'asan' preset or "
                        "-DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(ROVBENCH_SANITIZE ON)
endif()
if(ROVBENCH_SANITIZE AND ROVBENCH_TSAN)
  message(FATAL_ERROR "ThreadSanitizer cannot be combined with AddressSanitizer")
endif()

if(PROJECT_IS_TOP_LEVEL)
  add_compile_options(-Wall -Wextra -Wpedantic)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    # GCC 12 at -O3 reports -Wrestrict inside libstdc++'s char_traits for ordinary std::string
    # concatenation (GCC bug 105329, fixed in 13); the warning is false and would bury real ones.
    add_compile_options(-Wno-restrict)
  endif()
endif()
if(ROVBENCH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(ROVBENCH_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(ROVBENCH_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC warns that TSan does not model the std::atomic_thread_fence inside libstdc++'s and Asio's
    # headers; TSan then relies on the atomics around it, which is what the code's own ordering uses.
    add_compile_options(-Wno-tsan)
  endif()
  add_link_options(-fsanitize=thread)
endif()

include(GNUInstallDirs)
include(cmake/rovbench_dependencies.cmake)

# version.h from project(VERSION): the one place the version is typed.
configure_file(cmake/version.h.in ${PROJECT_BINARY_DIR}/include/rovbench/version.h @ONLY)

# The page: three.js and uPlot from npm, bundled by Vite into build/<preset>/web, which the server
# reads at start; users need no Node.js at run time.
set(ROVBENCH_WEB_OUT ${PROJECT_BINARY_DIR}/web)
if(ROVBENCH_BUILD_WEB)
  # Its own binary folder: vite empties ${ROVBENCH_WEB_OUT} on every build, CMake's files included.
  add_subdirectory(web ${PROJECT_BINARY_DIR}/web-build)
endif()

add_subdirectory(src)
add_subdirectory(apps/rovbench)
if(ROVBENCH_BUILD_PYTHON AND NOT ROVBENCH_SANITIZE AND NOT ROVBENCH_TSAN)
  add_subdirectory(python)
endif()
if(ROVBENCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ROVBENCH_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

include(cmake/rovbench_install.cmake)
