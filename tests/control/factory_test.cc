// Controllers by name: presets, gain overrides, labels and the errors for bad ones.
#include "rovbench/control/factory.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <regex>
#include <string>
#include <vector>

#include "rovbench/common/errors.h"
#include "rovbench/control/controllers.h"
#include "rovbench/model/vehicle.h"
#include "test_util.h"

namespace rovbench {
namespace {

const Model& Bench() {
  static const Model m = MakeModel(BenchmarkVehicle());
  return m;
}

std::string ErrorOf(const ControllerSpec& spec) {
  try {
    MakeController(spec, Bench());
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// A state and reference at which every gain matters (errors and velocities in every DOF).
Vec6 TauAt(Controller& c) {
  Vec12 x;
  x << 0.3, -0.2, 0.1, 0.02, -0.03, 0.4, 0.1, -0.05, 0.02, 0.01, -0.02, 0.03;
  Reference ref;
  ref.eta << 2, 2, 0.5, 0, 0, 0;
  c.Reset();
  return c.Update(0.0, 0.01, x, ref);
}

TEST(Factory, EveryTypeBuildsWithItsDefaultPreset) {
  for (const std::string& type : ControllerTypes()) {
    const auto c = MakeController(type, Bench());
    EXPECT_EQ(c->name(), type);
    EXPECT_TRUE(TauAt(*c).allFinite()) << type;
    ControllerSpec spec;
    spec.type = type;
    EXPECT_EQ(ControllerLabel(spec), type);
    spec.preset = "default";
    EXPECT_EQ(ControllerLabel(spec), type);
    EXPECT_FALSE(ControllerGainNames(type).empty());
  }
}

TEST(Factory, PresetsGiveTheDocumentedGains) {
  ControllerSpec book;
  book.preset = "book";
  EXPECT_EQ(ControllerLabel(book), "pid-p:book");
  const auto from_factory = MakeController(book, Bench());
  PidPController direct(Bench(), PidPGains::Book());
  EXPECT_TRUE(test::Near(TauAt(*from_factory), TauAt(direct), 0.0));
  PidPController tuned(Bench(), PidPGains::Tuned(Bench()));
  EXPECT_TRUE(test::Near(TauAt(*MakeController("pid-p", Bench())), TauAt(tuned), 0.0));
  EXPECT_GT((TauAt(direct) - TauAt(tuned)).norm(), 1.0);  // the presets differ where it shows
}

TEST(Factory, BookBacksteppingPresetsChooseThePlane) {
  // Station keeping acts on u, v, w, r; the horizontal laws on u, v, r; the vertical on u, w, q.
  const std::vector<std::pair<std::string, std::vector<int>>> cases = {
      {"book", {0, 1, 2, 5}}, {"horizontal", {0, 1, 5}}, {"vertical", {0, 2, 4}}};
  for (const auto& [preset, dofs] : cases) {
    ControllerSpec spec;
    spec.type = "backstepping-book";
    spec.preset = preset;
    const Vec6 tau = TauAt(*MakeController(spec, Bench()));
    for (int i = 0; i < 6; ++i) {
      const bool acts = std::find(dofs.begin(), dofs.end(), i) != dofs.end();
      EXPECT_EQ(tau(i) != 0.0, acts) << preset << " dof " << i << " tau " << tau.transpose();
    }
  }
  ControllerSpec bad;
  bad.type = "backstepping-book";
  bad.gains = {{"epsilon", VecX::Constant(1, 0.0)}};
  EXPECT_NE(ErrorOf(bad).find("gain 'epsilon' of controller 'backstepping-book': must be > 0"),
            std::string::npos)
      << ErrorOf(bad);
}

TEST(Factory, OverridesReplaceOneGainOrOneDof) {
  ControllerSpec spec;
  spec.type = "pd-gravity";
  spec.gains = {{"kp", VecX::Constant(1, 3.0)}, {"kd", (VecX(6) << 1, 2, 3, 4, 5, 6).finished()}};
  PdGravityGains g;
  g.kp.setConstant(3.0);
  g.kd << 1, 2, 3, 4, 5, 6;
  PdGravityController direct(Bench(), g);
  EXPECT_TRUE(test::Near(TauAt(*MakeController(spec, Bench())), TauAt(direct), 0.0));
  spec.label = "stiff pd";
  EXPECT_EQ(ControllerLabel(spec), "stiff pd");
}

// A fixed sequence of measured states with errors in every degree of freedom, the heading drifting
// through the angle wrap; against the reference below the thrusters saturate, so the MPCs' constrained
// QPs (which warm-start) run and the integrators' anti-windup holds engage.
Vec12 SequenceState(int k) {
  Vec12 x;
  for (int i = 0; i < 12; ++i) x(i) = (i < 6 ? 0.8 : 0.3) * std::sin(0.37 * k + 1.3 * i);
  x(5) += 3.0 + 0.01 * k;
  return x;
}

struct SequenceRun {
  std::vector<Vec6> wrenches;
  std::string diagnostics;
};

// 80 updates at 20 Hz from t = 0 (40 samples of the 10 Hz MPCs), a saturation report after each as
// the harness gives one (an unmet wrench on every third). The diagnostics line with its wall-clock
// figure ("longest N us") masked: the only part that may differ between identical runs.
SequenceRun RunSequence(Controller& c) {
  constexpr int kUpdates = 80;
  constexpr double kDt = 0.05;
  Reference ref;
  ref.eta << 6, -5, 3, 0.1, -0.1, -2.5;
  ref.eta_dot << 0.2, -0.1, 0.05, 0, 0, 0.05;
  SequenceRun r;
  for (int k = 0; k < kUpdates; ++k) {
    r.wrenches.push_back(c.Update(k * kDt, k == 0 ? 0.0 : kDt, SequenceState(k), ref));
    Vec6 unmet = Vec6::Zero();
    if (k % 3 == 0) unmet(k % 6) = 5.0;
    c.OnSaturation(unmet);
  }
  r.diagnostics = std::regex_replace(c.Diagnostics(), std::regex("longest [0-9]+ us"), "longest (time) us");
  return r;
}

bool BitwiseEqual(const Vec6& a, const Vec6& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * 6) == 0;
}

// Every type with every preset; a type with a rate limit among its gains once more with it set
// (5 V per step), which moves the MPCs from QuickQP to BLEIC, a solver with memory of its own.
std::vector<ControllerSpec> EverySpec() {
  std::vector<ControllerSpec> out;
  for (const std::string& type : ControllerTypes()) {
    const std::vector<std::string> gains = ControllerGainNames(type);
    const bool has_rate_limit = std::any_of(
        gains.begin(), gains.end(), [](const std::string& g) { return g.rfind("du_max_V ", 0) == 0; });
    for (const std::string& preset : ControllerPresets(type)) {
      ControllerSpec spec;
      spec.type = type;
      spec.preset = preset;
      out.push_back(spec);
      if (has_rate_limit) {
        spec.gains = {{"du_max_V", VecX::Constant(1, 5.0)}};
        out.push_back(spec);
      }
    }
  }
  return out;
}

TEST(Factory, ResetRestoresEveryControllerToItsStateBeforeTheFirstUpdate) {
  // Controller A runs the sequence twice (without a Reset in between, so that whatever it keeps
  // piles up), is Reset and runs it a third time; B is new and runs it once. A Reset that missed
  // anything (an integrator, a filter, a warm start, solver statistics) shows as a difference.
  int stateful = 0;
  const std::vector<ControllerSpec> specs = EverySpec();
  ASSERT_GT(specs.size(), ControllerTypes().size());  // presets and rate limits were found
  for (const ControllerSpec& spec : specs) {
    SCOPED_TRACE(spec.type + ":" + spec.preset + (spec.gains.empty() ? "" : " with a rate limit"));
    const auto a = MakeController(spec, Bench());
    const SequenceRun first = RunSequence(*a);
    const SequenceRun second = RunSequence(*a);
    a->Reset();
    const SequenceRun after_reset = RunSequence(*a);
    const auto b = MakeController(spec, Bench());
    const SequenceRun fresh = RunSequence(*b);
    ASSERT_EQ(after_reset.wrenches.size(), fresh.wrenches.size());
    for (std::size_t k = 0; k < fresh.wrenches.size(); ++k) {
      ASSERT_TRUE(fresh.wrenches[k].allFinite()) << "update " << k;
      EXPECT_TRUE(BitwiseEqual(after_reset.wrenches[k], fresh.wrenches[k]))
          << "update " << k << ": after Reset " << after_reset.wrenches[k].transpose() << ", new "
          << fresh.wrenches[k].transpose();
    }
    EXPECT_EQ(after_reset.diagnostics, fresh.diagnostics);
    EXPECT_EQ(first.diagnostics, fresh.diagnostics);
    bool differs = false;
    for (std::size_t k = 0; k < first.wrenches.size(); ++k)
      differs = differs || !BitwiseEqual(first.wrenches[k], second.wrenches[k]);
    stateful += differs;
  }
  // The sequence does leave state behind (PID-P's and the fuzzy controller's integrals, the MPCs'
  // estimates and plans), so the comparison above is not vacuous.
  EXPECT_GE(stateful, 3);
}

TEST(Factory, BadTypesPresetsAndGainsNameWhatIsWrong) {
  ControllerSpec s;
  s.type = "lqr";
  EXPECT_NE(ErrorOf(s).find("unknown controller 'lqr' (known: pid-p, pd-gravity"), std::string::npos)
      << ErrorOf(s);
  s.type = "pd-gravity";
  s.preset = "fast";
  EXPECT_NE(ErrorOf(s).find("unknown preset 'fast' for controller 'pd-gravity' (known: book)"),
            std::string::npos)
      << ErrorOf(s);
  s.preset = "";
  s.gains = {{"ki", VecX::Constant(1, 1.0)}};
  EXPECT_NE(ErrorOf(s).find("unknown gain 'ki' for controller 'pd-gravity' (known: kp, kd)"),
            std::string::npos)
      << ErrorOf(s);
  s.gains = {{"kp", VecX::Constant(1, -1.0)}};
  EXPECT_NE(ErrorOf(s).find("gain 'kp' of controller 'pd-gravity': must be finite and >= 0"),
            std::string::npos)
      << ErrorOf(s);
  s.gains = {{"kp", VecX::Constant(1, std::numeric_limits<double>::quiet_NaN())}};
  EXPECT_NE(ErrorOf(s).find("must be finite"), std::string::npos) << ErrorOf(s);
  s.gains = {{"kp", VecX::Constant(3, 1.0)}};
  EXPECT_NE(ErrorOf(s).find("takes 1 number (every degree of freedom) or 6, got 3"), std::string::npos)
      << ErrorOf(s);
  s.type = "pid-p";
  s.gains = {{"integral_limit", VecX::Constant(6, 1.0)}};
  EXPECT_NE(ErrorOf(s).find("takes one number"), std::string::npos) << ErrorOf(s);
  EXPECT_THROW(CheckControllerGain("pid-p", "outer_kq", VecX::Constant(1, 1.0)), InputError);
  EXPECT_NO_THROW(CheckControllerGain("pid-p", "outer_kp", VecX::Constant(1, 1.0)));
}

// A registered type: a PD on the pose error whose gain kp the spec may set.
class RegisteredPd : public Controller {
 public:
  explicit RegisteredPd(Vec6 kp) : kp_(kp) {}
  std::string name() const override { return "registered-pd"; }
  void Reset() override {}
  Vec6 Update(double, double, const Vec12& x, const Reference& ref) override {
    return kp_.cwiseProduct(PoseError(ref.eta, x.head<6>()));
  }
  Vec6 kp_;
};

ControllerType RegisteredPdType(const std::string& name) {
  ControllerType t;
  t.name = name;
  t.presets = {"default", "stiff"};
  t.gains = {{"kp", "N/m, N m/rad", 6}, {"scale", "-", 1}};
  t.origin = "factory_test";
  t.make = [](const ControllerSpec& spec, const Model&) {
    Vec6 kp = Vec6::Constant(spec.preset == "stiff" ? 10.0 : 1.0);
    for (const auto& [g, v] : spec.gains)
      if (g == "kp") kp = v.size() == 1 ? Vec6::Constant(v(0)) : Vec6(v);
    return std::make_unique<RegisteredPd>(kp);
  };
  return t;
}

TEST(Factory, RegisteredTypesAreNamesLikeTheBuiltInOnes) {
  RegisterControllerType(RegisteredPdType("registered-pd"));
  const std::vector<std::string> types = ControllerTypes();
  EXPECT_EQ(types.back(), "registered-pd");  // after the built-in ones
  EXPECT_EQ(ControllerPresets("registered-pd"), (std::vector<std::string>{"default", "stiff"}));
  EXPECT_EQ(ControllerTypeOrigin("registered-pd"), "factory_test");
  EXPECT_EQ(ControllerTypeOrigin("pid-p"), "");
  const Model model = MakeModel(BenchmarkVehicle());
  ControllerSpec s;
  s.type = "registered-pd";
  s.preset = "stiff";
  EXPECT_EQ(ControllerLabel(s), "registered-pd:stiff");
  // The controller is kept: a pointer into the temporary unique_ptr would dangle (UBSan found it).
  const std::unique_ptr<Controller> made = MakeController(s, model);
  auto* c = dynamic_cast<RegisteredPd*>(made.get());
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->kp_, Vec6::Constant(10.0));
  s.gains = {{"kp", VecX::Constant(1, 3.0)}};
  EXPECT_EQ(dynamic_cast<RegisteredPd&>(*MakeController(s, model)).kp_, Vec6::Constant(3.0));
  // The factory checks overrides against the declared gains before the builder sees them.
  s.gains = {{"kd", VecX::Constant(1, 1.0)}};
  EXPECT_NE(ErrorOf(s).find("unknown gain 'kd' for controller 'registered-pd' (known: kp, scale)"),
            std::string::npos)
      << ErrorOf(s);
  s.gains = {{"scale", VecX::Constant(6, 1.0)}};
  EXPECT_NE(ErrorOf(s).find("takes one number"), std::string::npos) << ErrorOf(s);
  s.gains = {{"kp", VecX::Constant(1, std::numeric_limits<double>::infinity())}};
  EXPECT_NE(ErrorOf(s).find("must be finite"), std::string::npos) << ErrorOf(s);
  s.gains.clear();
  s.preset = "soft";
  EXPECT_NE(ErrorOf(s).find("unknown preset 'soft'"), std::string::npos) << ErrorOf(s);
  EXPECT_THROW(CheckControllerGain("registered-pd", "kd", VecX::Constant(1, 1.0)), InputError);
  // Taken names, malformed names and incomplete types are refused, naming the earlier origin.
  try {
    RegisterControllerType(RegisteredPdType("registered-pd"));
    ADD_FAILURE() << "registered a name twice";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("taken (registered by factory_test)"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(RegisterControllerType(RegisteredPdType("pid-p")), InputError);
  EXPECT_THROW(RegisterControllerType(RegisteredPdType("Has Space")), InputError);
  ControllerType no_builder = RegisteredPdType("no-builder");
  no_builder.make = nullptr;
  EXPECT_THROW(RegisterControllerType(no_builder), InputError);
  ControllerType no_presets = RegisteredPdType("no-presets");
  no_presets.presets.clear();
  EXPECT_THROW(RegisterControllerType(no_presets), InputError);
  EXPECT_TRUE(UnregisterControllerType("registered-pd"));
  EXPECT_FALSE(UnregisterControllerType("registered-pd"));
  EXPECT_FALSE(UnregisterControllerType("pid-p"));  // built-in types stay
  EXPECT_THROW(ControllerPresets("registered-pd"), InputError);
}

TEST(Factory, ASpecMayCarryItsOwnType) {
  ControllerSpec s;
  s.type = "own";
  s.custom = std::make_shared<const ControllerType>(RegisteredPdType("own"));
  const Model model = MakeModel(BenchmarkVehicle());
  EXPECT_EQ(dynamic_cast<RegisteredPd&>(*MakeController(s, model)).kp_, Vec6::Constant(1.0));
  // Not registered: the name is unknown to the registry.
  EXPECT_THROW(ControllerPresets("own"), InputError);
}

}  // namespace
}  // namespace rovbench
