// Identification records (io/identification_data.h), with and without a required thruster count.
#include "fuzz_util.h"
#include "rovbench/io/identification_data.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = rovbench::fuzz::WriteInput(data, size, "input_record.csv");
  rovbench::fuzz::ExpectInputErrorOnly(path, [&] { rovbench::ReadIdentificationCsv(path); });
  rovbench::IdentificationReadOptions options;
  options.thruster_count = 6;
  options.required_columns = {"w_m_s"};
  rovbench::fuzz::ExpectInputErrorOnly(path, [&] { rovbench::ReadIdentificationCsv(path, options); });
  return 0;
}
