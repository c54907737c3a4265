# Every dependency is a Debian 12 package (scripts/install-deps.sh). rovbenchConfig.cmake finds the
# same ones for a project that uses the installed libraries.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
# xsimd (libxsimd-dev) is header-only; its CMake target would link xtl, which Debian's xsimd does not
# need for what src/sim uses, so only its headers are looked for.
find_path(XSIMD_INCLUDE_DIR xsimd/xsimd.hpp REQUIRED)
find_package(LAPACK REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET GLOBAL matio)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET GLOBAL plplot-c++)
pkg_check_modules(DLIB REQUIRED IMPORTED_TARGET GLOBAL dlib-1)
pkg_check_modules(FUZZYLITE REQUIRED IMPORTED_TARGET GLOBAL fuzzylite)
find_library(ALGLIB_LIBRARY alglib REQUIRED)
find_path(ALGLIB_INCLUDE_DIR libalglib/optimization.h REQUIRED)
find_library(SLICOT_LIBRARY slicot REQUIRED)
