# The command line: flags and printing, one file per subcommand; the work is library calls.
add_executable(rovbench
  main.cc
  cmd_simulate.cc
  cmd_vehicle.cc
  cmd_analyze.cc
  cmd_control.cc
  cmd_compare.cc
  cmd_experiment.cc
  cmd_identify.cc
  cli_util.cc
  closed_loop_setup.cc
  cmd_view.cc
  cmd_live.cc
  web_util.cc
  cmd_montecarlo.cc
  cmd_suite.cc
  external_flags.cc
  interrupt.cc
)
# build/<preset>/rovbench, where the README, make demo and the tests look for it.
set_target_properties(rovbench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(rovbench PRIVATE rovbench::rovbench CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt
  Threads::Threads)
# The page of the build tree; an installed rovbench finds its own beside it (web_util.cc).
target_compile_definitions(rovbench PRIVATE ROVBENCH_WEB_DIR_DEFAULT="${ROVBENCH_WEB_OUT}")
if(ROVBENCH_BUILD_WEB)
  add_dependencies(rovbench web_page)
endif()
