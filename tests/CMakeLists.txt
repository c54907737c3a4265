find_package(GTest REQUIRED)
include(GoogleTest)

function(rovbench_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE rovbench::rovbench fmt::fmt GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    ROVBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ROVBENCH_CLI="$<TARGET_FILE:rovbench>")
  # A hung test (a blocking socket read, a child that never answers) fails after 15 minutes instead of
  # holding CI to its limit; the longest case takes well under a minute.
  # Labelled with the executable, so that a build of some of them (make tsan) runs just those.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 LABELS ${name})
endfunction()

rovbench_test(test_common
  common/random_test.cc
  common/angles_test.cc
)
rovbench_test(test_model
  model/vehicle_test.cc
  model/dynamics_test.cc
  model/energy_test.cc
  model/reduced_models_test.cc
  model/reduced_state_test.cc
  model/thruster_test.cc
)
rovbench_test(test_sim
  sim/simulator_test.cc
  sim/open_loop_test.cc
  sim/live_test.cc
  sim/plant_test.cc
  sim/current_test.cc
  sim/faults_test.cc
  sim/tether_test.cc
  sim/observation_test.cc
  sim/tethered_plant_test.cc
  sim/batch_plant_test.cc
  sim/batch_closed_loop_test.cc
  sim/closed_loop_test.cc
  sim/metrics_test.cc
)
rovbench_test(test_navigation
  navigation/sensors_test.cc
  navigation/ekf_test.cc
)
target_link_libraries(test_navigation PRIVATE Boost::headers)  # chi-squared quantiles for the NEES bounds
rovbench_test(test_analysis
  analysis/book_linear_test.cc
  analysis/linearize_test.cc
  analysis/properties_test.cc
  analysis/frequency_test.cc
  analysis/interaction_test.cc
  analysis/linear_prediction_test.cc
)
rovbench_test(test_control
  control/allocation_test.cc
  control/backstepping_book_test.cc
  control/book_claim_test.cc
  control/controllers_test.cc
  control/factory_test.cc
  control/fuzzy_test.cc
  control/mpc_test.cc
  control/reference_test.cc
)
target_link_libraries(test_control PRIVATE PkgConfig::FUZZYLITE)  # fuzzy_test reads .fll files directly
rovbench_test(test_io
  io/vehicle_yaml_test.cc
  io/scenario_yaml_test.cc
  io/results_test.cc
  io/identification_data_test.cc
  io/mat_interchange_test.cc
  io/uncertainty_yaml_test.cc
  io/drag_table_test.cc
  io/identification_patch_test.cc
  io/numeric_fields_test.cc
)
target_link_libraries(test_io PRIVATE nlohmann_json::nlohmann_json PkgConfig::MATIO yaml-cpp)  # writes book-style MAT files directly
rovbench_test(test_report
  report/comparison_report_test.cc
  report/suite_report_test.cc
  report/plot_png_test.cc
)
find_package(ZLIB REQUIRED)  # plot_png_test inflates the PNGs' image data to count colours
target_link_libraries(test_report PRIVATE nlohmann_json::nlohmann_json ZLIB::ZLIB)
rovbench_test(test_identification
  identification/experiments_test.cc
  identification/free_decay_test.cc
  identification/least_squares_test.cc
  identification/methods_test.cc
  identification/records_test.cc
  identification/record_fits_test.cc
)
rovbench_test(test_study
  study/uncertainty_test.cc
  study/montecarlo_test.cc
)
rovbench_test(test_suite suite/suite_test.cc)
# Not under clang 14's AddressSanitizer: its runtime aborts at start-up in this one executable
# ("CHECK failed: asan_posix.cpp:124 tsd_key_inited", while looking up __isoc99_printf with glibc
# 2.36, before main), so no test of it could run. make test and make tsan run it.
if(NOT (ROVBENCH_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang"))
  rovbench_test(test_learn learn/batch_simulator_test.cc)
endif()
# The bridge layer: controllers in child processes (exec protocol) and a C++ plugin, built as a
# MODULE the way a user builds one out of tree.
add_library(rovbench_test_plugin MODULE bridge/test_plugin.cc)
target_link_libraries(rovbench_test_plugin PRIVATE rovbench::control)
rovbench_test(test_bridge
  bridge/exec_controller_test.cc
  bridge/plugin_test.cc
)
target_compile_definitions(test_bridge PRIVATE ROVBENCH_TEST_PLUGIN="$<TARGET_FILE:rovbench_test_plugin>")
add_dependencies(test_bridge rovbench_test_plugin)
rovbench_test(test_app
  app/requests_test.cc
)
rovbench_test(test_web
  web/server_test.cc
  web/server_limits_test.cc
  web/viewer_data_test.cc
  web/live_protocol_test.cc
)
target_link_libraries(test_web PRIVATE Boost::headers Threads::Threads nlohmann_json::nlohmann_json)
rovbench_test(test_cli cli/cli_test.cc cli/analyze_test.cc cli/identify_test.cc cli/web_cli_test.cc cli/montecarlo_cli_test.cc
  cli/suite_cli_test.cc)
# --python runs the Python package of the build tree: the CLI tests of it need the module built.
if(TARGET rovbench_python)
  add_dependencies(test_cli rovbench_python)
  target_compile_definitions(test_cli PRIVATE ROVBENCH_TEST_PYTHON=1)
endif()
target_link_libraries(test_cli PRIVATE nlohmann_json::nlohmann_json Boost::headers Threads::Threads)
add_dependencies(test_cli rovbench)

# The viewer in a real browser: Debian's chromium driven by playwright-core (web/tests/). Screenshots
# go to build/<preset>/test-artifacts/web, kept as the CI run's artefacts.
if(ROVBENCH_BUILD_WEB)
  # The files by name: Node 22 reads a bare directory argument as a module path.
  file(GLOB web_test_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/web/tests/*.test.mjs)
  add_test(NAME web_e2e COMMAND ${NODE_EXECUTABLE} --test ${web_test_files})
  set_tests_properties(web_e2e PROPERTIES
    TIMEOUT 300
    ENVIRONMENT "ROVBENCH=$<TARGET_FILE:rovbench>;ROVBENCH_WEB_DIR=${ROVBENCH_WEB_OUT};ROVBENCH_ARTIFACTS=${CMAKE_BINARY_DIR}/test-artifacts/web")
endif()

# The Python module's tests (pytest), with Debian's interpreter.
if(TARGET rovbench_python)
  add_test(NAME python_tests
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/python/tests)
  set_tests_properties(python_tests PROPERTIES TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;ROVBENCH_CLI=$<TARGET_FILE:rovbench>;PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg")
endif()

# cmake --install into a temporary prefix, then examples/cpp built and run against it (and the
# installed CLI and Python package).
if(TARGET rovbench_python AND ROVBENCH_BUILD_WEB)
  add_test(NAME install_tree
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
            /usr/bin/python3)
  set_tests_properties(install_tree PROPERTIES TIMEOUT 600)
endif()

# The script behind the docs' figures of the harder plant runs and writes what they quote.
add_test(NAME plant_effects_script
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_plant_effects.py ${PROJECT_SOURCE_DIR}
          $<TARGET_FILE:rovbench>)
set_tests_properties(plant_effects_script PROPERTIES TIMEOUT 300 ENVIRONMENT "MPLBACKEND=Agg")

# docs/leaderboard.md is what scripts/leaderboard.sh writes from real runs now: scores are
# deterministic, so the page must match byte for byte (a changed suite or controller regenerates it).
# It runs the whole suite for every controller: release builds only (under the sanitizers it takes an
# hour, and clang's rounding is not the release build's, whose page this is).
if(NOT ROVBENCH_SANITIZE AND NOT ROVBENCH_TSAN)
  add_test(NAME leaderboard_script
    COMMAND ${CMAKE_COMMAND} -E env bash -c "d=$(mktemp -d) && trap 'rm -rf $d' EXIT && ${PROJECT_SOURCE_DIR}/scripts/leaderboard.sh $<TARGET_FILE:rovbench> $d/runs $d/leaderboard.md 2>/dev/null && diff -u ${PROJECT_SOURCE_DIR}/docs/leaderboard.md $d/leaderboard.md")
  set_tests_properties(leaderboard_script PROPERTIES TIMEOUT 600)
endif()

# The batched plant's AVX2/AVX-512 kernels leave no vector code in what they share with the SSE2 one.
add_test(NAME batch_kernels_portable
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sim/check_batch_kernels.sh $<TARGET_FILE:rovbench>
          $<TARGET_OBJECTS:rovbench_sim>)

# No layer includes a layer above it (docs/architecture.md).
add_test(NAME layering COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layers.py ${PROJECT_SOURCE_DIR})

if(ROVBENCH_FUZZ)
  add_subdirectory(fuzz)
endif()
