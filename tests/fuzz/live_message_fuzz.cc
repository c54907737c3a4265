// The live protocol's client messages (web/live_protocol.h): parsed and applied to a manual and a
// controller-mode simulation, then a step; no refused message may change the state, and no
// accepted one may make it non-finite.
#include <memory>

#include "fuzz_util.h"
#include "rovbench/control/factory.h"
#include "rovbench/model/dynamics.h"
#include "rovbench/web/live_protocol.h"

namespace {

void Drive(rovbench::LiveSimulation& sim, const std::string& text) {
  using namespace rovbench;
  const Vec12 before = sim.state();
  const double t_before = sim.time();
  try {
    ApplyLiveMessage(web::ParseLiveMessage(text, 6), sim);
  } catch (const InputError&) {
    if (sim.state() != before || sim.time() != t_before)
      fuzz::Finding("a refused message changed the simulation", text);
    return;
  } catch (const std::exception& e) {
    fuzz::Finding(typeid(e).name(), e.what());
  }
  sim.Advance(0.05);
  if (!sim.state().allFinite() || !sim.command().allFinite())
    fuzz::Finding("an accepted message made the state or the commands non-finite", text);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rovbench;
  static const Model model = MakeModel(BenchmarkVehicle());
  const std::string text(reinterpret_cast<const char*>(data), size);
  LiveSimulation manual(model, nullptr, LiveOptions{});
  Drive(manual, text);
  LiveSimulation controlled(model, MakeController("pid-p", model), LiveOptions{});
  Drive(controlled, text);
  return 0;
}
