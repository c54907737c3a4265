# Controllers, thrust allocation and references. ALGLIB (the MPC's QP), SLICOT (the MPC's Riccati
# equation, SB02OD), dlib (box-constrained allocation) and fuzzylite (the fuzzy rule bases) stay
# inside.
add_rovbench_layer(control
  SOURCES allocation.cc backstepping_book.cc controllers.cc factory.cc fuzzy.cc mpc.cc
          mpc_controllers.cc reference.cc
  PUBLIC rovbench::analysis
  PRIVATE fmt::fmt ${ALGLIB_LIBRARY} ${SLICOT_LIBRARY} LAPACK::LAPACK gfortran PkgConfig::DLIB PkgConfig::FUZZYLITE)
target_include_directories(rovbench_control PRIVATE ${ALGLIB_INCLUDE_DIR})
# Debian's libfuzzylite.so also exports a main() (its console); every executable here defines its own
# main in an object file or links gtest_main ahead of the libraries, so that one wins.
target_compile_definitions(rovbench_control PRIVATE ROVBENCH_FUZZY_DIR="${PROJECT_SOURCE_DIR}/data/fuzzy")
