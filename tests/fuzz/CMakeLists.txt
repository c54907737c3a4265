# libFuzzer targets (docs/reliability.md): one per reader of outside data. Built with ROVBENCH_FUZZ
# (the asan preset); `make fuzz` runs them, and CTest replays each over its corpus once (fuzz_replay_*,
# no mutation) under the sanitizers.
#
# rovbench_fuzz_target(NAME SOURCE SEEDS dir... DICT file [LIBS lib...]): fuzz_NAME, whose replay reads
# tests/fuzz/corpus/NAME, tests/fuzz/regressions/NAME and the SEEDS folders (shipped examples).
set(ROVBENCH_FUZZ_TARGETS "" CACHE INTERNAL "")
function(rovbench_fuzz_target name)
  cmake_parse_arguments(F "" "SOURCE;DICT" "SEEDS;LIBS" ${ARGN})
  add_executable(fuzz_${name} ${F_SOURCE})
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${name} PRIVATE rovbench::rovbench ${F_LIBS})
  target_compile_definitions(fuzz_${name} PRIVATE ROVBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # libFuzzer refuses a folder that does not exist; a target without findings has no regressions yet.
  set(dirs "")
  foreach(dir ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    if(IS_DIRECTORY ${dir})
      list(APPEND dirs ${dir})
    endif()
  endforeach()
  foreach(seed ${F_SEEDS})
    list(APPEND dirs ${PROJECT_SOURCE_DIR}/${seed})
  endforeach()
  if(NOT dirs)
    message(FATAL_ERROR "fuzz target ${name}: no corpus (tests/fuzz/corpus/${name}) and no seeds")
  endif()
  # What `make fuzz` (scripts/fuzz.sh) reads back: the target's seed folders and dictionary.
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/${name}.seeds "${dirs}")
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/${name}.dict-path "${CMAKE_CURRENT_SOURCE_DIR}/dict/${F_DICT}")
  add_test(NAME fuzz_replay_${name} COMMAND fuzz_${name} -runs=0 -rss_limit_mb=2048 -timeout=30 ${dirs})
  set_tests_properties(fuzz_replay_${name} PROPERTIES TIMEOUT 600 LABELS fuzz)
  set(ROVBENCH_FUZZ_TARGETS ${ROVBENCH_FUZZ_TARGETS} ${name} CACHE INTERNAL "")
endfunction()

rovbench_fuzz_target(vehicle_yaml SOURCE vehicle_yaml_fuzz.cc DICT yaml.dict SEEDS vehicles)
rovbench_fuzz_target(scenario_yaml SOURCE scenario_yaml_fuzz.cc DICT yaml.dict SEEDS examples/scenarios scenarios)
rovbench_fuzz_target(control_scenario_yaml SOURCE control_scenario_yaml_fuzz.cc DICT yaml.dict
  SEEDS examples/control scenarios)
rovbench_fuzz_target(uncertainty_yaml SOURCE uncertainty_yaml_fuzz.cc DICT yaml.dict SEEDS examples/montecarlo)
rovbench_fuzz_target(suite_yaml SOURCE suite_yaml_fuzz.cc DICT yaml.dict SEEDS suites)
rovbench_fuzz_target(identification_csv SOURCE identification_csv_fuzz.cc DICT csv.dict)
rovbench_fuzz_target(result_csv SOURCE result_csv_fuzz.cc DICT csv.dict)
rovbench_fuzz_target(drag_table SOURCE drag_table_fuzz.cc DICT csv.dict)
rovbench_fuzz_target(result_mat SOURCE result_mat_fuzz.cc DICT mat.dict)
rovbench_fuzz_target(vehicle_mat SOURCE vehicle_mat_fuzz.cc DICT mat.dict)
rovbench_fuzz_target(scorecard SOURCE scorecard_fuzz.cc DICT json.dict)
rovbench_fuzz_target(fuzzy_rulebase SOURCE fuzzy_rulebase_fuzz.cc DICT fll.dict SEEDS data/fuzzy)
rovbench_fuzz_target(live_message SOURCE live_message_fuzz.cc DICT json.dict)
rovbench_fuzz_target(exec_reply SOURCE exec_reply_fuzz.cc DICT json.dict)
rovbench_fuzz_target(server_http SOURCE server_http_fuzz.cc DICT http.dict LIBS Threads::Threads)
rovbench_fuzz_target(server_ws SOURCE server_ws_fuzz.cc DICT json.dict LIBS Threads::Threads)

add_custom_target(fuzz_targets)
foreach(t ${ROVBENCH_FUZZ_TARGETS})
  add_dependencies(fuzz_targets fuzz_${t})
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/targets.txt "${ROVBENCH_FUZZ_TARGETS}")
