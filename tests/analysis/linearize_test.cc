#include "rovbench/analysis/linearize.h"

#include <gtest/gtest.h>

#include <cmath>

#include "rovbench/common/errors.h"
#include "test_util.h"

namespace rovbench {
namespace {

const Model& Bench() {
  static const Model m = MakeModel(BenchmarkVehicle());
  return m;
}

VecX RandomInputs(int n) {
  VecX u(n);
  for (int i = 0; i < n; ++i) u(i) = test::Uniform(-60, 60);
  return u;
}

TEST(Linearize, FrozenVerticalModelIsEq42) {
  const StateSpace a = BookVelocityModel(Bench(), BookPlane::Vertical, {0.001, 0, 0.05, 0, 1.57});
  // Eq. 1.98 written out entry by entry, as the book prints it, as an independent oracle.
  const double mu = 75 + 20.392, mw = 75 + 126.144, u_o = 0.001, w_o = 0.05;
  Mat6 c = Mat6::Zero();
  c(0, 4) = mw * w_o;
  c(1, 3) = -mw * w_o;
  c(1, 5) = mu * u_o;
  c(2, 4) = -mu * u_o;
  c(3, 1) = mw * w_o;
  c(4, 0) = -mw * w_o;
  c(4, 2) = mu * u_o;
  c(5, 1) = -mu * u_o;
  const MatX want = -Bench().M_inv * (c + Bench().vehicle.linear_damping);
  EXPECT_TRUE(test::Near(a.A, want, 1e-14));
  EXPECT_TRUE(test::Near(a.B, MatX(Bench().M_inv * Bench().thrust_map), 0.0));
  EXPECT_NEAR(a.A(3, 1), -1.8933, 0.5e-4);  // Eq. 4.2
}

TEST(Linearize, FrozenHorizontalCoriolisIsEq1103) {
  const BookOperatingPoint op{0.4, -0.2, 0.0, 0.1, 0.3};
  const Mat6 c = BookFrozenCoriolis(Bench(), BookPlane::Horizontal, op);
  const double mu = 75 + 20.392, mv = 75 + 53.435, mr = 1.73 + 5.263;
  EXPECT_NEAR(c(0, 5), -mv * op.v_o, 1e-12);
  EXPECT_NEAR(c(1, 5), mu * op.u_o, 1e-12);
  EXPECT_NEAR(c(2, 3), mv * op.v_o, 1e-12);
  EXPECT_NEAR(c(2, 4), -mu * op.u_o, 1e-12);
  EXPECT_NEAR(c(3, 4), mr * op.r_o, 1e-12);
  EXPECT_NEAR(c(3, 5), -0.01 * op.r_o, 1e-12);  // the product of inertia entry I_yz r_o
  EXPECT_TRUE(test::Near(Mat6(c + c.transpose()), Mat6::Zero(), 1e-15));
  // The horizontal model ignores w_o, the vertical one v_o and r_o.
  BookOperatingPoint other = op;
  other.w_o = 5.0;
  EXPECT_TRUE(test::Near(BookFrozenCoriolis(Bench(), BookPlane::Horizontal, other), c, 0.0));
}

TEST(Linearize, TwelveStateBookModelHasRestoringAndKinematics) {
  const StateSpace ss = BookPlaneModel(Bench(), BookPlane::Vertical, {0.001, 0, 0.05, 0, 1.57});
  ASSERT_EQ(ss.A.rows(), 12);
  EXPECT_EQ(ss.states[6], "x");
  // -M^-1 G: roll restoring -z_B B / (I_x + m_A,roll) = -292.09 / 5.312 (Eq. 1.99, erratum 3).
  EXPECT_NEAR(ss.A(3, 9), -0.397 * 735.75 / 5.312, 1e-9);
  // J(psi_o) in the position rows (Eq. 1.100), J* = 0.
  EXPECT_NEAR(ss.A(6, 0), std::cos(1.57), 1e-15);
  EXPECT_NEAR(ss.A(6, 1), -std::sin(1.57), 1e-15);
  EXPECT_EQ(ss.A.bottomRightCorner(6, 6).norm(), 0.0);
  EXPECT_EQ(ss.B.bottomRows(6).norm(), 0.0);
}

TEST(Linearize, ExactJacobianMatchesCentralDifferences) {
  // Central differences with h = 1e-6: truncation ~h^2 |f'''| and rounding ~1e-16 |f| / h give
  // about 1e-8 absolute here; 1e-6 abs + 1e-6 rel leaves margin.
  const Model& m = Bench();
  const Vec3 current(0.3, -0.1, 0.05);
  for (int trial = 0; trial < 25; ++trial) {
    const Vec12 x0 = test::RandomState();
    const VecX u0 = RandomInputs(6);
    for (const Vec3& vc : {Vec3(Vec3::Zero()), current}) {
      const StateSpace ss = LinearizeFull(m, x0, u0, vc);
      auto f = [&](const Vec12& x, const VecX& u) {
        return StateDerivative<double>(m, x, Vec6(m.thrust_map * u), vc);
      };
      const double h = 1e-6;
      MatX a(12, 12), b(12, 6);
      for (int j = 0; j < 12; ++j) {
        Vec12 xp = x0, xm = x0;
        xp(j) += h;
        xm(j) -= h;
        a.col(j) = (f(xp, u0) - f(xm, u0)) / (2 * h);
      }
      for (int j = 0; j < 6; ++j) {
        VecX up = u0, um = u0;
        up(j) += h;
        um(j) -= h;
        b.col(j) = (f(x0, up) - f(x0, um)) / (2 * h);
      }
      EXPECT_TRUE(test::Near(ss.A, a, 1e-6, 1e-6));
      EXPECT_TRUE(test::Near(ss.B, b, 1e-6, 1e-6));
    }
  }
}

TEST(Linearize, AtRestTheExactModelIsTheBooksModel) {
  // With nu_o = 0 the frozen Coriolis term and the quadratic damping vanish, so the Jacobian and
  // the book's 12-state model agree (up to the state order [eta; nu] vs [nu; eta]).
  Vec12 x0 = Vec12::Zero();
  x0(5) = 0.8;
  const StateSpace exact = LinearizeFull(Bench(), x0, VecX::Zero(6));
  const StateSpace book = BookPlaneModel(Bench(), BookPlane::Vertical, {0, 0, 0, 0, 0.8});
  Eigen::PermutationMatrix<12> p;
  for (int i = 0; i < 6; ++i) {
    p.indices()(i) = 6 + i;  // book state i (nu) is exact state 6 + i
    p.indices()(6 + i) = i;
  }
  const MatX pm = MatX(p);
  EXPECT_TRUE(test::Near(MatX(pm * book.A * pm.transpose()), exact.A, 1e-13));
  EXPECT_TRUE(test::Near(MatX(pm * book.B), exact.B, 1e-15));
}

TEST(Linearize, ExactDiffersFromFrozenAsModelNotesSay) {
  // docs/model.md, erratum 5 at u_o = 0.001, w_o = 0.05: d(C(nu) nu)/dnu has entry (4,2) = 3.6355
  // where the frozen C_L has 10.0572, and quadratic heave damping adds 2 * 273.8 * 0.05 to D.
  Vec12 x0 = Vec12::Zero();
  x0(6) = 0.001;
  x0(8) = 0.05;
  const StateSpace ss = LinearizeFull(Bench(), x0, VecX::Zero(6));
  const MatX forces_jac = -Bench().M * ss.A.bottomRightCorner(6, 6);  // dFc/dnu + dFd/dnu
  EXPECT_NEAR(forces_jac(3, 1), 3.6355, 0.5e-4);
  EXPECT_NEAR(BookFrozenCoriolis(Bench(), BookPlane::Vertical, {0.001, 0, 0.05, 0, 0})(3, 1), 10.0572,
              0.5e-4);
  EXPECT_NEAR(forces_jac(2, 2), 5.682 + 2 * 273.8 * 0.05, 1e-9);
}

TEST(Linearize, ReducedModelsMatchCentralDifferences) {
  for (Plane p : {Plane::StationKeeping, Plane::Horizontal, Plane::Vertical}) {
    const ReducedModel rm = MakeReducedModel(Bench(), p);
    const int k = rm.dof_count();
    for (int trial = 0; trial < 10; ++trial) {
      VecX x0(2 * k);
      for (int i = 0; i < 2 * k; ++i) x0(i) = test::Uniform(-1, 1);
      const VecX u0 = RandomInputs(6);
      const StateSpace ss = LinearizeReduced(rm, x0, u0);
      ASSERT_EQ(ss.states, rm.state_names);
      const double h = 1e-6;
      MatX a(2 * k, 2 * k), b(2 * k, 6);
      auto f = [&](const VecX& x, const VecX& u) {
        return ReducedDerivative(rm, x, VecX(rm.thrust_map * u));
      };
      for (int j = 0; j < 2 * k; ++j) {
        VecX xp = x0, xm = x0;
        xp(j) += h;
        xm(j) -= h;
        a.col(j) = (f(xp, u0) - f(xm, u0)) / (2 * h);
      }
      for (int j = 0; j < 6; ++j) {
        VecX up = u0, um = u0;
        up(j) += h;
        um(j) -= h;
        b.col(j) = (f(x0, up) - f(x0, um)) / (2 * h);
      }
      EXPECT_TRUE(test::Near(ss.A, a, 1e-6, 1e-6)) << rm.name;
      EXPECT_TRUE(test::Near(ss.B, b, 1e-6, 1e-6)) << rm.name;
    }
  }
}

TEST(Linearize, BadOperatingPointsAreInputErrors) {
  Vec12 x0 = Vec12::Zero();
  x0(4) = M_PI / 2;
  EXPECT_THROW(LinearizeFull(Bench(), x0, VecX::Zero(6)), InputError);
  EXPECT_THROW(LinearizeFull(Bench(), Vec12::Zero(), VecX::Zero(5)), InputError);
  x0(4) = std::nan("");
  EXPECT_THROW(LinearizeFull(Bench(), x0, VecX::Zero(6)), InputError);
  const ReducedModel rm = MakeReducedModel(Bench(), Plane::Vertical);
  EXPECT_THROW(LinearizeReduced(rm, VecX::Zero(4), VecX::Zero(6)), InputError);
}

}  // namespace
}  // namespace rovbench
