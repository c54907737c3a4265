# File formats: YAML vehicles and scenarios, CSV and MAT results, identification records.
add_rovbench_layer(io
  SOURCES yaml_util.cc vehicle_yaml.cc scenario_yaml.cc results.cc atomic_file.cc identification_data.cc
          mat_interchange.cc uncertainty_yaml.cc drag_table.cc identification_patch.cc suite_yaml.cc
          scorecard.cc
  PUBLIC rovbench::suite rovbench::identification
  PRIVATE fmt::fmt yaml-cpp PkgConfig::MATIO nlohmann_json::nlohmann_json OpenSSL::Crypto)
target_compile_definitions(rovbench_io PRIVATE ROVBENCH_SUITE_DIR="${PROJECT_SOURCE_DIR}/suites")
