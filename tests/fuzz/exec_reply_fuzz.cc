// The exec protocol's replies as the harness reads them (src/bridge/exec_protocol.h): the input is
// split into lines as the child's stdout is (a '\r' before the '\n' dropped); the first line is the
// ready message, the others step replies for 6 wrench entries, or 6 commands (the benchmark's thrusters) when
// ready declared so. Every refusal is a ProtocolFault with a reason; any other exception is a finding.
#include <string_view>

#include "../../src/bridge/exec_protocol.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rovbench;
  std::string_view rest(reinterpret_cast<const char*>(data), size);
  bool first = true;
  ControllerOutput output = ControllerOutput::Wrench;
  while (!rest.empty()) {
    const std::size_t nl = rest.find('\n');
    std::string line(rest.substr(0, nl));
    rest.remove_prefix(nl == std::string_view::npos ? rest.size() : nl + 1);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    try {
      if (first) {
        output = bridge::ParseReady(line, 1);
      } else {
        const bool commands = output == ControllerOutput::Commands;
        const VecX v = bridge::ParseStepReply(line, commands ? "commands" : "wrench", 6);
        if (!v.allFinite()) fuzz::Finding("a non-finite value accepted", line);
      }
    } catch (const bridge::ProtocolFault& e) {
      if (std::string_view(e.what()).empty()) fuzz::Finding("a refusal without a reason", line);
    } catch (const std::exception& e) {
      fuzz::Finding(typeid(e).name(), e.what());
    }
    first = false;
  }
  return 0;
}
