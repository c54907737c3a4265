// The patch an identification writes: its base, relative to the patch, and a given patch extended.
#include "rovbench/io/identification_patch.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "test_util.h"

namespace rovbench {
namespace {

namespace fs = std::filesystem;

VehiclePatch Identified() {
  VehiclePatch p;
  p.base = "ignored";
  p.name = "ignored";
  p.added_mass[2] = 50.0;
  p.linear_damping[2] = 1.5;
  p.quadratic_damping[2] = 0.0;
  return p;
}

TEST(ExtendVehiclePatch, TheBuiltInVehicleIsTheBase) {
  test::TempDir dir;
  const VehiclePatch p = ExtendVehiclePatch("", dir.Path("out.yaml"), Identified());
  EXPECT_EQ(p.base, "built-in");
  EXPECT_EQ(p.name, "");
  EXPECT_EQ(p.added_mass, Identified().added_mass);
  EXPECT_EQ(p.linear_damping, Identified().linear_damping);
  EXPECT_EQ(p.quadratic_damping, Identified().quadratic_damping);
  // What it writes reads back as the built-in vehicle with the entries set.
  const std::string text = VehiclePatchToYaml(p);
  const Vehicle v = VehicleFromYaml(text, dir.Path("out.yaml"));
  EXPECT_EQ(v.added_mass(2, 2), 50.0);
  EXPECT_EQ(v.linear_damping(2, 2), 1.5);
}

TEST(ExtendVehiclePatch, APlainVehicleFileBecomesTheBaseRelativeToThePatch) {
  test::TempDir dir;
  fs::create_directories(dir.path() / "vehicles");
  fs::create_directories(dir.path() / "out" / "deep");
  const std::string vehicle = dir.Path("vehicles/rov.yaml");
  std::ofstream(vehicle) << VehicleToYaml(BenchmarkVehicle());
  const VehiclePatch p = ExtendVehiclePatch(vehicle, dir.Path("out/deep/id.yaml"), Identified());
  EXPECT_EQ(p.base, "../../vehicles/rov.yaml");
  EXPECT_EQ(ExtendVehiclePatch(vehicle, dir.Path("vehicles/id.yaml"), Identified()).base, "rov.yaml");
}

TEST(ExtendVehiclePatch, AGivenPatchIsExtendedNotChained) {
  test::TempDir dir;
  fs::create_directories(dir.path() / "a");
  const std::string vehicle = dir.Path("rov.yaml");
  std::ofstream(vehicle) << VehicleToYaml(BenchmarkVehicle());
  // A heave patch next to the vehicle, then a yaw identification against it, written into a/.
  VehiclePatch heave;
  heave.base = "rov.yaml";
  heave.name = "tank ROV";
  heave.added_mass[2] = 40.0;
  heave.linear_damping[2] = 9.0;
  const std::string heave_file = dir.Path("heave.yaml");
  std::ofstream(heave_file) << VehiclePatchToYaml(heave);
  VehiclePatch yaw;
  yaw.linear_damping[5] = 0.0;
  yaw.quadratic_damping[5] = 5.5;
  yaw.linear_damping[2] = 8.0;  // a newer estimate wins
  const VehiclePatch p = ExtendVehiclePatch(heave_file, dir.Path("a/both.yaml"), yaw);
  EXPECT_EQ(p.base, "../rov.yaml");  // the heave patch's base, seen from a/
  EXPECT_EQ(p.name, "tank ROV");
  EXPECT_EQ(p.added_mass.at(2), 40.0);
  EXPECT_EQ(p.linear_damping.at(2), 8.0);
  EXPECT_EQ(p.linear_damping.at(5), 0.0);
  EXPECT_EQ(p.quadratic_damping.at(5), 5.5);
  // A patch on the built-in vehicle stays on it.
  VehiclePatch builtin;
  builtin.added_mass[0] = 1.0;
  std::ofstream(dir.Path("b.yaml")) << VehiclePatchToYaml(builtin);
  EXPECT_EQ(ExtendVehiclePatch(dir.Path("b.yaml"), dir.Path("a/c.yaml"), yaw).base, "built-in");
}

TEST(ExtendVehiclePatch, ABadPatchIsAnInputError) {
  test::TempDir dir;
  const std::string bad = dir.Path("bad.yaml");
  std::ofstream(bad) << "base: built-in\npatch:\n  added_mass_si: {x: 1}\n";
  EXPECT_TRUE(
      test::Contains(test::ErrorOf([&] { ExtendVehiclePatch(bad, dir.Path("o.yaml"), Identified()); }),
                     bad + ":3: patch.added_mass_si.x: unknown key"));
}

}  // namespace
}  // namespace rovbench
