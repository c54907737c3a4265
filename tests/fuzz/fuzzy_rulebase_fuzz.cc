// Fuzzy rule bases (.fll, control/fuzzy.h): the check, the controller built on the input as its surge
// rule base, and one update through it. fuzzylite parses; rovbench must refuse what fuzzylite would
// only drop, and an accepted rule base gives a finite wrench or a RunError naming the file.
#include <cmath>

#include "fuzz_util.h"
#include "rovbench/control/fuzzy.h"
#include "rovbench/model/dynamics.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rovbench;
  static const Model model = MakeModel(BenchmarkVehicle());
  static const FuzzyGains tuned = FuzzyGains::Tuned(model);
  const std::string path = fuzz::WriteInput(data, size, "input_surge.fll");
  fuzz::ExpectInputErrorOnly(path, [&] {
    CheckFuzzyRuleBase(path);
    FuzzyGains gains = tuned;
    gains.rule_files = {path, "", "", "", "", ""};
    FuzzyController controller(gains);
    controller.Reset();
    Vec12 x = Vec12::Zero();
    Reference ref;
    ref.eta(0) = 0.7;  // a surge error of 0.7 normalised units: inside the rule base's range
    x(6) = -0.05;
    try {
      const Vec6 tau = controller.Update(0.0, 0.0, x, ref);
      if (!tau.allFinite()) fuzz::Finding("a non-finite wrench from an accepted rule base", path);
    } catch (const RunError& e) {
      // A rule base that fires no rule for this input: the run fails with the reason, as designed
      // (Fuzzy.NoRuleFiredIsARunErrorNeverANan), and no number reaches the thrusters.
      if (std::string(e.what()).find(path) == std::string::npos)
        fuzz::Finding("a RunError that does not name the file", e.what());
    }
  });
  return 0;
}
