// The reduced models of Sects. 1.5-1.6 against the book's scalar equations and the full model.
#include "rovbench/model/reduced_models.h"

#include <gtest/gtest.h>

#include <boost/numeric/odeint.hpp>
#include <cmath>

#include "rovbench/sim/simulator.h"
#include "test_util.h"

namespace rovbench {
namespace {

const Model& Bench() {
  static const Model m = MakeModel(BenchmarkVehicle());
  return m;
}

// Table 3.11 in the book's symbols (M_A = -diag(X_udot, ...), D_L = -diag(X_u, ...)).
constexpr double m = 75, Xud = -20.392, Yvd = -53.435, Zwd = -126.144, Mqd = -13.703, Nrd = -5.263;
constexpr double Iy = 3.38, Iz = 1.73;
constexpr double Xu = -3.221, Yv = -3.291, Zw = -5.682, Nr = 0.0, Mq = 0.0;
constexpr double Xuu = -105.3, Yvv = -139.6, Zww = -273.8, Nrr = -6.079;
constexpr double zGzB_W = 0.397 * 735.75;  // (z_G - z_B) W with erratum 3's sign

TEST(ReducedModels, StationKeepingMatchesEqs147To154) {
  const ReducedModel rm = MakeReducedModel(Bench(), Plane::StationKeeping);
  for (int k = 0; k < 100; ++k) {
    const Vec12 full = test::RandomState();
    VecX x(8);  // x y z psi u v w r
    x << full(0), full(1), full(2), full(5), full(6), full(7), full(8), full(11);
    VecX tau(4);
    tau << test::Uniform(-50, 50), test::Uniform(-50, 50), test::Uniform(-50, 50), test::Uniform(-10, 10);
    const double u = x(4), v = x(5), w = x(6), r = x(7), psi = x(3);
    VecX want(8);
    want(0) = u * std::cos(psi) - v * std::sin(psi);  // Eqs. 1.51-1.54
    want(1) = u * std::sin(psi) + v * std::cos(psi);
    want(2) = w;
    want(3) = r;
    // Eqs. 1.47-1.50 (+ quadratic damping, as D(nu) of the full model)
    want(4) = (tau(0) + Xu * u + Xuu * std::abs(u) * u - (Yvd - m) * v * r) / (m - Xud);
    want(5) = (tau(1) + Yv * v + Yvv * std::abs(v) * v - (m - Xud) * u * r) / (m - Yvd);
    want(6) = (tau(2) + Zw * w + Zww * std::abs(w) * w) / (m - Zwd);
    want(7) = (tau(3) + Nr * r + Nrr * std::abs(r) * r - (Xud * u - Yvd * u) * v) / (Iz - Nrd);
    EXPECT_TRUE(test::Near(ReducedDerivative(rm, x, tau), want, 1e-12, 1e-12));
  }
}

TEST(ReducedModels, HorizontalPlaneMatchesEqs162To167) {
  const ReducedModel rm = MakeReducedModel(Bench(), Plane::Horizontal);
  for (int k = 0; k < 100; ++k) {
    VecX x(6);  // x y psi u v r
    for (int i = 0; i < 6; ++i) x(i) = test::Uniform(-2, 2);
    VecX tau(3);
    tau << test::Uniform(-50, 50), test::Uniform(-50, 50), test::Uniform(-10, 10);
    const double psi = x(2), u = x(3), v = x(4), r = x(5);
    VecX want(6);
    want << u * std::cos(psi) - v * std::sin(psi), u * std::sin(psi) + v * std::cos(psi), r,
        (tau(0) + Xu * u + Xuu * std::abs(u) * u - (Yvd - m) * v * r) / (m - Xud),
        (tau(1) + Yv * v + Yvv * std::abs(v) * v - (m - Xud) * u * r) / (m - Yvd),
        (tau(2) + Nr * r + Nrr * std::abs(r) * r - (Xud * u - Yvd * u) * v) / (Iz - Nrd);
    EXPECT_TRUE(test::Near(ReducedDerivative(rm, x, tau), want, 1e-12, 1e-12));
  }
}

TEST(ReducedModels, VerticalPlaneMatchesEqs171To176) {
  const ReducedModel rm = MakeReducedModel(Bench(), Plane::Vertical);
  for (int k = 0; k < 100; ++k) {
    VecX x(6);  // x z theta u w q
    for (int i = 0; i < 6; ++i) x(i) = test::Uniform(-1.2, 1.2);
    VecX tau(3);
    tau << test::Uniform(-50, 50), test::Uniform(-50, 50), test::Uniform(-10, 10);
    const double th = x(2), u = x(3), w = x(4), q = x(5);
    VecX want(6);
    want << u * std::cos(th) + w * std::sin(th), -u * std::sin(th) + w * std::cos(th), q,
        (tau(0) + Xu * u + Xuu * std::abs(u) * u - (m - Zwd) * w * q) / (m - Xud),
        (tau(1) + Zw * w + Zww * std::abs(w) * w - (Xud - m) * u * q) / (m - Zwd),
        (tau(2) + Mq * q - (Zwd - Xud) * u * w - zGzB_W * std::sin(th)) / (Iy - Mqd);
    EXPECT_TRUE(test::Near(ReducedDerivative(rm, x, tau), want, 1e-12, 1e-12));
  }
}

TEST(ReducedModels, DerivativeIsTheFullModelWithOutOfPlaneMotionConstrained) {
  for (Plane p : {Plane::StationKeeping, Plane::Horizontal, Plane::Vertical}) {
    const ReducedModel rm = MakeReducedModel(Bench(), p);
    const int k = rm.dof_count();
    for (int trial = 0; trial < 50; ++trial) {
      VecX x(2 * k), tau(k);
      for (int i = 0; i < 2 * k; ++i) x(i) = test::Uniform(-1, 1);
      for (int i = 0; i < k; ++i) tau(i) = test::Uniform(-20, 20);
      // M_r nu_r_dot equals the in-plane rows of the full model's generalised forces.
      Vec6 tau6 = Vec6::Zero();
      for (int a = 0; a < k; ++a) tau6(rm.dofs[a]) = tau(a);
      const Vec6 f = GeneralizedForces<double>(Bench(), EmbedState(rm, x), tau6, Vec3::Zero());
      const VecX xd = ReducedDerivative(rm, x, tau);
      for (int a = 0; a < k; ++a) EXPECT_NEAR((rm.M * xd.tail(k))(a), f(rm.dofs[a]), 1e-10);
      EXPECT_TRUE(test::Near(RestrictState(rm, EmbedState(rm, x)), x, 0.0));
    }
  }
}

// A vehicle whose planes are invariant: no product of inertia and one pure-wrench "thruster"
// per degree of freedom, so the full model driven in-plane stays in the plane.
Vehicle PlaneSymmetricVehicle() {
  Vehicle v = BenchmarkVehicle();
  v.inertia_kg_m2(1, 2) = v.inertia_kg_m2(2, 1) = 0.0;
  v.thruster_matrix = Mat6X::Identity(6, 6);
  return v;
}

TEST(ReducedModels, TrajectoriesAgreeWithTheFullModelInInvariantPlanes) {
  namespace odeint = boost::numeric::odeint;
  const Model full = MakeModel(PlaneSymmetricVehicle());
  for (Plane p : {Plane::Horizontal, Plane::Vertical}) {
    const ReducedModel rm = MakeReducedModel(full, p);
    const int k = rm.dof_count();
    VecX x0(2 * k), tau(k);
    x0.setZero();
    x0(k) = 0.2;          // surge
    x0(2 * k - 1) = 0.1;  // yaw rate or pitch rate
    tau << 20, -15, 3;
    Scenario sc;
    sc.duration_s = 30;
    sc.sample_time_s = 30;
    sc.initial_state = EmbedState(rm, x0);
    VecX u = VecX::Zero(6);
    for (int a = 0; a < k; ++a) u(rm.dofs[a]) = tau(a);
    sc.inputs = InputSchedule::Constant(u);
    sc.solver.kind = SolverKind::Rk4;
    sc.solver.rk4_step_s = 0.005;
    const Vec12 xf_full = Simulate(full, sc).states.rightCols<1>();

    std::vector<double> xr(x0.data(), x0.data() + 2 * k);
    odeint::integrate_const(
        odeint::runge_kutta4<std::vector<double>>(),
        [&](const std::vector<double>& s, std::vector<double>& ds, double) {
          const VecX d = ReducedDerivative(rm, Eigen::Map<const VecX>(s.data(), 2 * k), tau);
          for (int i = 0; i < 2 * k; ++i) ds[static_cast<std::size_t>(i)] = d(i);
        },
        xr, 0.0, 30.0, 0.005);
    // Same RK4 step on the same equations: agreement to rounding over 6000 steps.
    EXPECT_TRUE(test::Near(RestrictState(rm, xf_full), Eigen::Map<const VecX>(xr.data(), 2 * k), 1e-9))
        << rm.name;
    // Out-of-plane states stayed at zero.
    const Vec12 back = EmbedState(rm, RestrictState(rm, xf_full));
    EXPECT_TRUE(test::Near(xf_full, back, 1e-12)) << rm.name;
  }
}

TEST(ReducedModels, ParsesPlaneNames) {
  EXPECT_EQ(ParsePlane("vertical"), Plane::Vertical);
  EXPECT_EQ(MakeReducedModel(Bench(), Plane::StationKeeping).state_names[3], "psi");
  EXPECT_THROW(ParsePlane("diagonal"), std::runtime_error);
}

}  // namespace
}  // namespace rovbench
