#include "rovbench/bridge/plugin.h"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "rovbench/common/errors.h"
#include "rovbench/control/allocation.h"
#include "rovbench/model/dynamics.h"
#include "rovbench/model/vehicle.h"
#include "rovbench/sim/closed_loop.h"
#include "rovbench/sim/control_scenario.h"

namespace rovbench {
namespace {

const std::string kPlugin = ROVBENCH_TEST_PLUGIN;

bool Registered(const std::string& type) {
  const std::vector<std::string> types = ControllerTypes();
  return std::find(types.begin(), types.end(), type) != types.end();
}

// The registry is global and a name registers once, and ctest runs each test in a process of its
// own while a plain run of the binary runs them all in one: each test loads the plugin when
// "test-hold" is not there yet.
void EnsureLoaded() {
  if (!Registered("test-hold")) {
    ASSERT_EQ(LoadControllerPlugin(kPlugin), std::vector<std::string>{"test-hold"});
  }
}

std::string InputErrorOf(const std::string& path) {
  try {
    LoadControllerPlugin(path);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError loading " << path;
  return "";
}

::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << part << "' not in:\n" << text;
}

TEST(ControllerPlugin, RegisteredTypeRunsInTheClosedLoop) {
  EnsureLoaded();
  const std::vector<std::string> gains = ControllerGainNames("test-hold");
  EXPECT_NE(std::find(gains.begin(), gains.end(), "kp [N/m, N m/rad] (1 or 6)"), gains.end());
  const Model model = MakeModel(BenchmarkVehicle());
  const Allocator allocator(model, AllocationMethod::PseudoInverse);
  ClosedLoopScenario s = BookTaskScenario();
  s.duration_s = 20.0;
  std::unique_ptr<Controller> c = MakeController("test-hold", model);
  EXPECT_EQ(c->name(), "test-hold");
  const ClosedLoopResult r = RunClosedLoop(model, *c, allocator, s);
  const Eigen::Index last = r.samples() - 1;
  EXPECT_LT(std::hypot(r.states(0, last) - 2.0, r.states(1, last) - 2.0), 0.1 * std::hypot(2.0, 2.0))
      << "x = " << r.states(0, last) << ", y = " << r.states(1, last);

  // A gain override reaches the plugin's builder: without stiffness nothing pulls it to the target.
  ControllerSpec limp;
  limp.type = "test-hold";
  limp.gains = {{"kp", VecX::Constant(1, 0.0)}};
  std::unique_ptr<Controller> c0 = MakeController(limp, model);
  const ClosedLoopResult r0 = RunClosedLoop(model, *c0, allocator, s);
  EXPECT_LT(std::hypot(r0.states(0, last), r0.states(1, last)), 1e-6);
}

TEST(ControllerPlugin, LoadingTwiceIsATakenName) {
  EnsureLoaded();
  const std::string m = InputErrorOf(kPlugin);
  EXPECT_TRUE(Contains(m, "'test-hold'"));
  EXPECT_TRUE(Contains(m, "taken"));
  EXPECT_TRUE(Contains(m, kPlugin));
  EXPECT_TRUE(Registered("test-hold"));  // the first load's type stays
}

TEST(ControllerPlugin, DuplicateOfABuiltInFailsAndRegistersNothing) {
  UnregisterControllerType("test-hold");
  ASSERT_EQ(::setenv("ROVBENCH_TEST_PLUGIN_DUPLICATE", "1", 1), 0);
  const std::string m = InputErrorOf(kPlugin);
  ::unsetenv("ROVBENCH_TEST_PLUGIN_DUPLICATE");
  EXPECT_TRUE(Contains(m, "'pid-p'"));
  EXPECT_TRUE(Contains(m, "built-in"));
  EXPECT_TRUE(Contains(m, kPlugin));
  EXPECT_FALSE(Registered("test-hold")) << "a failed load left part of its types";
  EXPECT_EQ(LoadControllerPlugin(kPlugin), std::vector<std::string>{"test-hold"});  // fine without it
}

TEST(ControllerPlugin, MissingFileNamesIt) {
  const std::string path = std::string(ROVBENCH_SOURCE_DIR) + "/no/such/plugin.so";
  const std::string m = InputErrorOf(path);
  EXPECT_TRUE(Contains(m, "plugin " + path + ": cannot be loaded"));
}

TEST(ControllerPlugin, NotASharedLibraryNamesIt) {
  const std::string path = std::string(ROVBENCH_SOURCE_DIR) + "/README.md";
  EXPECT_TRUE(Contains(InputErrorOf(path), "plugin " + path + ": cannot be loaded"));
}

TEST(ControllerPlugin, LibraryWithoutTheEntryPointsIsNotAPlugin) {
  const std::string path = "/lib/x86_64-linux-gnu/libm.so.6";
  if (::access(path.c_str(), R_OK) != 0) GTEST_SKIP() << path << " is not here";
  const std::string m = InputErrorOf(path);
  EXPECT_TRUE(Contains(m, "plugin " + path + ": not a rovbench plugin"));
  EXPECT_TRUE(Contains(m, "rovbench_plugin_abi"));
}

}  // namespace
}  // namespace rovbench
