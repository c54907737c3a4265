#include "rovbench/model/vehicle.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>

#include "rovbench/common/errors.h"
#include "rovbench/model/dynamics.h"
#include "test_util.h"

namespace rovbench {
namespace {

TEST(Vehicle, BenchmarkThrusterMatrixRoundsToTable311) {
  Mat6X t = BenchmarkThrusterConfiguration();
  Mat6 table;                                      // Table 3.11, printed to 3 decimals
  table << 0, 0, 0, 0, 0.707, 0.707,               //
      -0.707, 0.707, 0, 0, 0.707, -0.707,          //
      0.707, 0.707, 1, 1, 0, 0,                    //
      0.109, -0.109, -0.275, 0.275, 0, 0,          //
      0.278, 0.278, -0.035, -0.035, 0.304, 0.304,  //
      -0.278, 0.278, 0, 0, -0.466, 0.466;
  // The table truncates rather than rounds in places (0.0355 -> 0.035, 0.46704 -> 0.466), so
  // allow a little over one unit in the third decimal.
  EXPECT_TRUE(test::Near(t, table, 1.1e-3));
  EXPECT_DOUBLE_EQ(t(4, 4), 0.4305 * std::cos(std::numbers::pi / 4));
}

TEST(Vehicle, FourThrusterGeometryFollowsEq136) {
  FourThrusterGeometry g{0.3, 0.5, 0.2, 0.1, 0.05};
  const Mat6X t = FourThrusterConfiguration(g);
  ASSERT_EQ(t.cols(), 4);
  // Eq. 1.35 term by term for u = (1, 2, 3, 4).
  const Eigen::Vector4d u(1, 2, 3, 4);
  const Vec6 tau = t * u;
  const double sb = std::sin(0.5), cb = std::cos(0.5);
  EXPECT_NEAR(tau(0), 1 + 2, 1e-15);
  EXPECT_NEAR(tau(1), 3 * sb - 4 * sb, 1e-15);
  EXPECT_NEAR(tau(2), 3 * cb + 4 * cb, 1e-15);
  EXPECT_NEAR(tau(3), 3 * 0.1 - 4 * 0.1, 1e-15);
  EXPECT_NEAR(tau(4), -1 * 0.05 - 2 * 0.05 + 3 * 0.3 * cb - 4 * 0.3 * cb, 1e-15);
  EXPECT_NEAR(tau(5), 1 * 0.2 - 2 * 0.2 + 3 * 0.3 * sb - 4 * 0.3 * sb, 1e-15);
}

TEST(Vehicle, RigidBodyMassWithOffsetCentreOfGravityIsSymmetricPositiveDefinite) {
  Vehicle v = BenchmarkVehicle();
  v.r_g_m = Vec3(0.05, -0.02, 0.1);
  const Mat6 m = RigidBodyMass(v);
  EXPECT_TRUE(test::Near(m, Mat6(m.transpose()), 0.0));
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat6>(m).eigenvalues().minCoeff(), 0.0);
  EXPECT_DOUBLE_EQ(m(0, 4), 75.0 * 0.1);   // m z_G (Eq. 1.3)
  EXPECT_DOUBLE_EQ(m(1, 3), -75.0 * 0.1);  // -m z_G
}

TEST(Vehicle, ValidationRejectsNonPositiveDefiniteMass) {
  Vehicle v = BenchmarkVehicle();
  v.added_mass(2, 2) = -300.0;  // m - Z_wdot < 0
  try {
    ValidateVehicle(v, "test.yaml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("test.yaml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("not positive definite"), std::string::npos);
  }
}

TEST(Vehicle, ValidationRejectsBadSizesLimitsAndNumbers) {
  Vehicle v = BenchmarkVehicle();
  v.command_min_V = VecX::Constant(5, -100);
  EXPECT_THROW(ValidateVehicle(v, "x"), InputError);
  v = BenchmarkVehicle();
  v.command_min_V(2) = 200;
  EXPECT_THROW(ValidateVehicle(v, "x"), InputError);
  v = BenchmarkVehicle();
  v.mass_kg = std::nan("");
  EXPECT_THROW(ValidateVehicle(v, "x"), InputError);
  v = BenchmarkVehicle();
  v.linear_damping(0, 0) = -1;
  EXPECT_THROW(ValidateVehicle(v, "x"), InputError);
  v = BenchmarkVehicle();
  v.inertia_kg_m2(0, 1) = 0.5;  // not symmetric
  EXPECT_THROW(ValidateVehicle(v, "x"), InputError);
  EXPECT_NO_THROW(ValidateVehicle(BenchmarkVehicle(), "x"));
}

// W = m g is not enforced (a vehicle may be given its weight in water) but a mismatch beyond 0.1 %
// is reported; the benchmark's 735.75 N is 75 kg * 9.81 m/s^2 exactly.
TEST(Vehicle, WarnsWhenTheWeightIsNotMassTimesGravity) {
  Vehicle v = BenchmarkVehicle();
  EXPECT_TRUE(VehicleWarnings(v, "x").empty());
  v.weight_N *= 1.0005;
  EXPECT_TRUE(VehicleWarnings(v, "x").empty());
  v.weight_N = 700.0;
  const auto w = VehicleWarnings(v, "rov.yaml");
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("rov.yaml: weight_N = 700 N differs from mass_kg * gravity_m_s2 = 735.75 N"),
            std::string::npos)
      << w[0];
  EXPECT_NO_THROW(ValidateVehicle(v, "x"));
}

}  // namespace
}  // namespace rovbench
