// Controllers by name: presets, gain overrides, labels and the errors for bad ones.
#include "rovbench/control/factory.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "rovbench/control/controllers.h"
#include "rovbench/model/errors.h"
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

}  // namespace
}  // namespace rovbench
