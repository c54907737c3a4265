// Structural properties of the model terms, on random states (seeded).
#include "rovbench/model/dynamics.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <unsupported/Eigen/AutoDiff>

#include "test_util.h"

namespace rovbench {
namespace {

constexpr int kTrials = 200;

// A vehicle with every coupling switched on: offset CG, products of inertia, full added mass.
Vehicle CoupledVehicle() {
  Vehicle v = BenchmarkVehicle();
  v.r_g_m = Vec3(0.03, -0.02, 0.05);
  v.inertia_kg_m2 << 2.51, -0.05, 0.02, -0.05, 3.38, 0.01, 0.02, 0.01, 1.73;
  Mat6 a = v.added_mass;
  a(0, 4) = a(4, 0) = 1.5;
  a(1, 3) = a(3, 1) = -0.8;
  a(2, 5) = a(5, 2) = 0.3;
  v.added_mass = a;
  return v;
}

TEST(Dynamics, MassMatrixIsSymmetricPositiveDefinite) {
  for (const Vehicle& v : {BenchmarkVehicle(), CoupledVehicle()}) {
    const Model m = MakeModel(v);
    EXPECT_TRUE(test::Near(m.M, Mat6(m.M.transpose()), 0.0));
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat6>(m.M).eigenvalues().minCoeff(), 1.0);
  }
}

TEST(Dynamics, CoriolisIsSkewSymmetricAndDoesNoWork) {
  const Model m = MakeModel(CoupledVehicle());
  for (int k = 0; k < kTrials; ++k) {
    const Vec6 nu = test::RandomState().tail<6>();
    for (const Mat6* mp : {&m.M_rb, &m.M_a}) {
      const Mat6 c = CoriolisMatrix<double>(*mp, nu);
      // Entries are O(|M| |nu|) ~ 300: rounding stays below 1e-12 of that.
      EXPECT_TRUE(test::Near(Mat6(c + c.transpose()), Mat6::Zero(), 1e-12));
      EXPECT_NEAR(nu.dot(c * nu), 0.0, 1e-10);
      EXPECT_TRUE(test::Near(CoriolisForce<double>(*mp, nu), Vec6(c * nu), 1e-11));
    }
  }
}

TEST(Dynamics, RigidBodyCoriolisEqualsNewtonEulerEq19) {
  // Eq. 1.9 / Fossen (2011) Eqs. 3.18-3.19, velocity terms: translation m (w x v + w x (w x r_G)),
  // rotation w x (I_O w) + m r_G x (w x v).
  const Vehicle v = CoupledVehicle();
  const Model m = MakeModel(v);
  for (int k = 0; k < kTrials; ++k) {
    const Vec6 nu = test::RandomState().tail<6>();
    const Vec3 lin = nu.head<3>(), w = nu.tail<3>();
    Vec6 ne;
    ne.head<3>() = v.mass_kg * (w.cross(lin) + w.cross(w.cross(v.r_g_m)));
    ne.tail<3>() = w.cross(v.inertia_kg_m2 * w) + v.mass_kg * v.r_g_m.cross(w.cross(lin));
    EXPECT_TRUE(test::Near(Vec6(CoriolisMatrix<double>(m.M_rb, nu) * nu), ne, 1e-11));
  }
}

TEST(Dynamics, AddedMassCoriolisHasTheBooksMunkMomentSigns) {
  // Erratum 1: C_A(1,5) = +126.144 w (Z_wdot = -126.144), and the yaw Munk moment of Eq. 1.50 is
  // -(X_udot - Y_vdot) u v = -33.043 u v on the force side.
  const Model m = MakeModel(BenchmarkVehicle());
  Vec6 nu;
  nu << 0.3, 0.2, 0.1, 0, 0, 0;
  const Mat6 ca = CoriolisMatrix<double>(m.M_a, nu);
  EXPECT_NEAR(ca(0, 4), 126.144 * 0.1, 1e-12);
  const Vec6 f = CoriolisForce<double>(m.M_a, nu);
  EXPECT_NEAR(f(5), 33.043 * 0.3 * 0.2, 1e-12);
}

TEST(Dynamics, DampingIsDissipative) {
  const Vehicle v = BenchmarkVehicle();
  for (int k = 0; k < kTrials; ++k) {
    const Vec6 nu = test::RandomState().tail<6>();
    // Surge, sway, heave and yaw are damped; a random nu has all four non-zero.
    EXPECT_GT(nu.dot(DampingMatrix<double>(v, nu) * nu), 0.0);
    EXPECT_TRUE(test::Near(DampingForce<double>(v, nu), Vec6(DampingMatrix<double>(v, nu) * nu), 1e-12));
  }
  // Pure roll or pitch velocity meets no damping in Table 3.11 (docs/model.md, erratum 11).
  Vec6 roll = Vec6::Zero();
  roll(3) = 1.0;
  EXPECT_EQ(roll.dot(DampingMatrix<double>(v, roll) * roll), 0.0);
}

TEST(Dynamics, RestoringIsARestoringCoupleForTheBenchmark) {
  const Vehicle v = BenchmarkVehicle();
  Vec6 eta = Vec6::Zero();
  EXPECT_TRUE(test::Near(Restoring<double>(v, eta), Vec6::Zero(), 0.0));
  eta(3) = 0.1;
  eta(4) = -0.2;
  const Vec6 g = Restoring<double>(v, eta);
  // Erratum 3: +0.397 W cos(theta) sin(phi) and +0.397 W sin(theta).
  EXPECT_NEAR(g(3), 0.397 * 735.75 * std::cos(-0.2) * std::sin(0.1), 1e-12);
  EXPECT_NEAR(g(4), 0.397 * 735.75 * std::sin(-0.2), 1e-12);
}

TEST(Dynamics, RestoringPowerBalance) {
  // dU/dt along eta_dot = J(eta) nu equals nu' g(eta); U differentiated by central differences
  // (step 1e-6: truncation ~1e-12 U'' and rounding ~1e-10 |U| / 1e-6, about 3e-8 here).
  Vehicle v = CoupledVehicle();
  v.buoyancy_N = 700.0;  // W != B brings in the depth term
  for (int k = 0; k < kTrials; ++k) {
    const Vec12 x = test::RandomState();
    const Vec6 eta = x.head<6>(), nu = x.tail<6>();
    const Vec6 eta_dot = KinematicsMatrix<double>(eta) * nu;
    const double h = 1e-6;
    const double dU =
        (RestoringPotential(v, eta + h * eta_dot) - RestoringPotential(v, eta - h * eta_dot)) / (2 * h);
    EXPECT_NEAR(dU, nu.dot(Restoring<double>(v, eta)), 1e-6);
  }
}

TEST(Dynamics, RotationIsZyxEulerComposition) {
  for (int k = 0; k < kTrials; ++k) {
    const Vec3 e = test::RandomState().segment<3>(3);
    const Mat3 want = (Eigen::AngleAxisd(e(2), Vec3::UnitZ()) * Eigen::AngleAxisd(e(1), Vec3::UnitY()) *
                       Eigen::AngleAxisd(e(0), Vec3::UnitX()))
                          .toRotationMatrix();
    EXPECT_TRUE(test::Near(RotationBodyToNed<double>(e), want, 1e-14));
  }
}

TEST(Dynamics, EulerRatesReproduceTheAngularVelocity) {
  // dR/dt = R S(w) when Theta_dot = T(Theta) w (Fossen 2011 Eq. 2.28); central differences.
  for (int k = 0; k < kTrials; ++k) {
    const Vec12 x = test::RandomState();
    const Vec3 e = x.segment<3>(3), w = x.tail<3>();
    const Vec3 ed = EulerRateTransform<double>(e) * w;
    const double h = 1e-6;
    const Mat3 dR =
        (RotationBodyToNed<double>(Vec3(e + h * ed)) - RotationBodyToNed<double>(Vec3(e - h * ed))) / (2 * h);
    EXPECT_TRUE(test::Near(dR, Mat3(RotationBodyToNed<double>(e) * Skew<double>(w)), 1e-7));
  }
}

TEST(Dynamics, CurrentEntersThroughTheRelativeVelocity) {
  // 1 m/s surge into a 0.5 m/s head current gives the accelerations of 1.5 m/s in still water,
  // at any heading (the current is fixed in NED, opposite to the heading).
  const Model m = MakeModel(BenchmarkVehicle());
  for (double psi : {0.0, 0.7, -2.0}) {
    Vec12 x = Vec12::Zero();
    x(5) = psi;
    x(6) = 1.0;
    const Vec3 current(-0.5 * std::cos(psi), -0.5 * std::sin(psi), 0.0);
    Vec12 still = x;
    still(6) = 1.5;
    const Vec6 tau = Vec6::Zero();
    const Vec12 a = StateDerivative<double>(m, x, tau, current);
    const Vec12 b = StateDerivative<double>(m, still, tau, Vec3::Zero());
    EXPECT_TRUE(test::Near(Vec6(a.tail<6>()), Vec6(b.tail<6>()), 1e-12)) << psi;
  }
}

TEST(Dynamics, CurrentModelEqualsFossensRelativeFormForZeroCg) {
  // For r_G = 0, M_RB nu_dot + C_RB(nu) nu = M_RB nu_r_dot + C_RB(nu_r) nu_r (Fossen 2011
  // Property 10.1), so M nu_r_dot + C(nu_r) nu_r + D(nu_r) nu_r + g = tau must hold.
  const Model m = MakeModel(BenchmarkVehicle());
  for (int k = 0; k < kTrials; ++k) {
    const Vec12 x = test::RandomState();
    const Vec3 vc(test::Uniform(-1, 1), test::Uniform(-1, 1), test::Uniform(-0.3, 0.3));
    const Vec6 tau = test::RandomState().tail<6>() * 20.0;
    const Vec12 xd = StateDerivative<double>(m, x, tau, vc);
    const Mat3 R = RotationBodyToNed<double>(Vec3(x.segment<3>(3)));
    Vec6 nu_r = x.tail<6>();
    nu_r.head<3>() -= R.transpose() * vc;
    Vec6 nur_dot = xd.tail<6>();
    nur_dot.head<3>() += Vec3(x.tail<3>()).cross(R.transpose() * vc);  // - nu_c_dot
    const Vec6 lhs = m.M * nur_dot + CoriolisForce<double>(m.M_rb, nu_r) +
                     CoriolisForce<double>(m.M_a, nu_r) + DampingForce<double>(m.vehicle, nu_r) +
                     Restoring<double>(m.vehicle, Vec6(x.head<6>()));
    EXPECT_TRUE(test::Near(lhs, tau, 1e-9));
  }
}

TEST(Dynamics, AutoDiffJacobianMatchesCentralDifferences) {
  // The AutoDiff instantiation gives the exact Jacobian df/dx; central differences with step
  // 1e-6 agree to ~1e-7 relative (truncation h^2 f''' and rounding eps |f| / h).
  using AD = Eigen::AutoDiffScalar<Eigen::VectorXd>;
  const Model m = MakeModel(CoupledVehicle());
  const Vec3 vc(0.2, -0.1, 0.05);
  for (int k = 0; k < 20; ++k) {
    const Vec12 x = test::RandomState();
    const Vec6 tau = test::RandomState().tail<6>() * 10.0;
    Vec12T<AD> xa;
    for (int i = 0; i < 12; ++i) xa(i) = AD(x(i), 12, i);
    const Vec12T<AD> fa = StateDerivative<AD>(m, xa, tau.cast<AD>(), vc);
    Eigen::Matrix<double, 12, 12> jad, jfd;
    for (int i = 0; i < 12; ++i) jad.row(i) = fa(i).derivatives().transpose();
    for (int j = 0; j < 12; ++j) {
      const double h = 1e-6;
      Vec12 xp = x, xm = x;
      xp(j) += h;
      xm(j) -= h;
      jfd.col(j) =
          (StateDerivative<double>(m, xp, tau, vc) - StateDerivative<double>(m, xm, tau, vc)) / (2 * h);
    }
    EXPECT_TRUE(test::Near(jad, jfd, 1e-6, 1e-6));
    // Values agree to rounding (the AutoDiff expression tree reorders a few operations).
    EXPECT_TRUE(test::Near(Vec12(fa.unaryExpr([](const AD& a) { return a.value(); })),
                           StateDerivative<double>(m, x, tau, vc), 1e-13, 1e-13));
  }
}

TEST(Dynamics, ThrusterWrenchSaturatesEachCommand) {
  const Model m = MakeModel(BenchmarkVehicle());
  VecX cmd(6), sat;
  cmd << 150, -150, 50, 0, 100, -100.5;
  const Vec6 tau = ThrusterWrench(m, cmd, &sat);
  VecX want(6);
  want << 100, -100, 50, 0, 100, -100;
  EXPECT_TRUE(test::Near(sat, want, 0.0));
  EXPECT_TRUE(test::Near(tau, Vec6(m.thrust_map * want), 1e-12));
}

}  // namespace
}  // namespace rovbench
