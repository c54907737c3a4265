#include "rovbench/io/vehicle_yaml.h"

#include <gtest/gtest.h>

#include <regex>

#include "rovbench/common/errors.h"
#include "test_util.h"

namespace rovbench {
namespace {

void ExpectSame(const Vehicle& a, const Vehicle& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.mass_kg, b.mass_kg);
  EXPECT_EQ(a.gravity_m_s2, b.gravity_m_s2);
  EXPECT_EQ(a.weight_N, b.weight_N);
  EXPECT_EQ(a.buoyancy_N, b.buoyancy_N);
  EXPECT_TRUE(test::Near(a.inertia_kg_m2, b.inertia_kg_m2, 0.0));
  EXPECT_TRUE(test::Near(a.r_g_m, b.r_g_m, 0.0));
  EXPECT_TRUE(test::Near(a.r_b_m, b.r_b_m, 0.0));
  EXPECT_TRUE(test::Near(a.added_mass, b.added_mass, 0.0));
  EXPECT_TRUE(test::Near(a.linear_damping, b.linear_damping, 0.0));
  EXPECT_TRUE(test::Near(a.quadratic_damping, b.quadratic_damping, 0.0));
  EXPECT_TRUE(test::Near(a.thruster_matrix, b.thruster_matrix, 0.0));
  EXPECT_EQ(a.thruster_gain, b.thruster_gain);
  EXPECT_TRUE(test::Near(a.command_min_V, b.command_min_V, 0.0));
  EXPECT_TRUE(test::Near(a.command_max_V, b.command_max_V, 0.0));
}

const std::string kBenchFile = std::string(ROVBENCH_SOURCE_DIR) + "/vehicles/chin2020_benchmark.yaml";

TEST(VehicleYaml, ShippedBenchmarkFileIsTheBuiltInVehicleExactly) {
  ExpectSame(LoadVehicle(kBenchFile), BenchmarkVehicle());
}

TEST(VehicleYaml, ShowOutputLoadsBackIdentically) {
  Vehicle v = BenchmarkVehicle();
  ExpectSame(VehicleFromYaml(VehicleToYaml(v)), v);
  // Full matrices, an offset CG and awkward numbers survive too.
  v.name = "odd \"name\": with colon";
  v.r_g_m = Vec3(0.1, 1.0 / 3.0, -2e-17);
  v.added_mass(0, 4) = v.added_mass(4, 0) = 0.123456789012345678;
  v.linear_damping(0, 1) = v.linear_damping(1, 0) = 0.7;
  v.thruster_gain = 0.1 + 0.2;
  ExpectSame(VehicleFromYaml(VehicleToYaml(v)), v);
}

TEST(VehicleYaml, FourThrusterGeometryBuildsEq136) {
  std::string text = VehicleToYaml(BenchmarkVehicle());
  const auto pos = text.find("  configuration_matrix:");
  text = text.substr(0, pos) +
         "  four_thruster_geometry: {alpha_m: 0.3, beta_rad: 0.5, gamma_m: 0.2, delta_m: 0.1, epsilon_m: "
         "0.05}\n";
  text = std::regex_replace(text, std::regex(R"(command_min_V: \[[^\]]*\])"),
                            "command_min_V: [-50, -50, -50, -50]");
  text =
      std::regex_replace(text, std::regex(R"(command_max_V: \[[^\]]*\])"), "command_max_V: [50, 50, 50, 50]");
  const Vehicle v = VehicleFromYaml(text);
  EXPECT_TRUE(test::Near(v.thruster_matrix, FourThrusterConfiguration({0.3, 0.5, 0.2, 0.1, 0.05}), 0.0));
}

// Expects an InputError whose message contains every fragment.
void ExpectError(const std::string& text, std::initializer_list<std::string> fragments) {
  try {
    VehicleFromYaml(text, "v.yaml");
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const InputError& e) {
    for (const auto& f : fragments) EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
  }
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  return s.replace(p, from.size(), to);
}

TEST(VehicleYaml, BadInputNamesFileLineAndKey) {
  const std::string good = VehicleToYaml(BenchmarkVehicle());
  ExpectError(good + "colour_rgb: [1, 2, 3]\n", {"v.yaml:", "colour_rgb", "unknown key"});
  ExpectError(Replace(good, "mass_kg: 75\n", ""), {"v.yaml", "mass_kg", "missing"});
  ExpectError(Replace(good, "mass_kg: 75", "mass_kg: heavy"), {"v.yaml:3:", "mass_kg", "not a number"});
  ExpectError(Replace(good, "mass_kg: 75", "mass_kg: nan"), {"v.yaml:3:", "mass_kg", "not a finite number"});
  ExpectError(Replace(good, "mass_kg: 75", "mass_kg: 1e999"), {"v.yaml:3:", "mass_kg", "out of range"});
  ExpectError(Replace(good, "center_of_buoyancy_m: [0, 0, -0.397]", "center_of_buoyancy_m: [0, -0.397]"),
              {"center_of_buoyancy_m", "expected 3 numbers"});
  ExpectError(Replace(good, "added_mass_si: [20.392", "added_mass_si: [-220.392"),
              {"v.yaml", "not positive definite"});
  ExpectError(Replace(good, "command_min_V: [-100, -100,", "command_min_V: [-100,"),
              {"thrusters.command_min_V", "expected 6 numbers"});
  ExpectError("mass_kg: [1, 2\n", {"v.yaml:", "YAML syntax error"});
  ExpectError("- just a list\n", {"v.yaml", "map"});
  ExpectError(Replace(good, "  gain_N_per_V: 1\n", "  gain_N_per_V: 1\n  four_thruster_geometry: {}\n"),
              {"thrusters", "exactly one"});
}

TEST(VehicleYaml, MissingFileIsNamed) {
  try {
    LoadVehicle("/nonexistent/dir/v.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/v.yaml"), std::string::npos);
  }
}

}  // namespace
}  // namespace rovbench
