// The lumped-mass tether (sim/tether.h) against Irvine's elastic catenary, energy conservation
// under RK4, convergence of the current's drag with the node count, the tension-only segments, the
// Morison and added-mass terms of one node, the validation messages and the stable step.
// docs/tether.md explains each tolerance; the figures quoted here were measured with this file.
#include "rovbench/sim/tether.h"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <boost/math/tools/roots.hpp>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "rovbench/common/errors.h"

namespace rovbench {
namespace {

constexpr double kPi = std::numbers::pi;

// Fixed-step classical RK4 of the node states with the vehicle end held at `attachment` (at rest),
// a uniform current and an optional artificial viscosity gamma [1/s] (dv/dt -= gamma v) that only
// speeds the settling of the static tests: it vanishes at rest, so it does not move the equilibrium.
class Rk4Loop {
 public:
  Rk4Loop(const Tether& tether, const Vec3& attachment, const Vec3& current, double gamma)
      : tether_(tether),
        attachment_(attachment),
        currents_(tether.nodes(), current),
        gamma_(gamma),
        k1_(tether.state_size()),
        k2_(k1_),
        k3_(k1_),
        k4_(k1_),
        tmp_(k1_) {}

  void F(double t, const double* x, double* dxdt, Vec3* force = nullptr) const {
    tether_.Derivative(t, x, dxdt, attachment_, Vec3::Zero(), currents_.data(), force);
    for (int i = 0; i < tether_.nodes(); ++i) {
      for (int k = 3; k < 6; ++k) dxdt[6 * i + k] -= gamma_ * x[6 * i + k];
    }
  }

  void Step(std::vector<double>& x, double t, double h) {
    const std::size_t n = x.size();
    F(t, x.data(), k1_.data());
    for (std::size_t i = 0; i < n; ++i) tmp_[i] = x[i] + 0.5 * h * k1_[i];
    F(t + 0.5 * h, tmp_.data(), k2_.data());
    for (std::size_t i = 0; i < n; ++i) tmp_[i] = x[i] + 0.5 * h * k2_[i];
    F(t + 0.5 * h, tmp_.data(), k3_.data());
    for (std::size_t i = 0; i < n; ++i) tmp_[i] = x[i] + h * k3_[i];
    F(t + h, tmp_.data(), k4_.data());
    for (std::size_t i = 0; i < n; ++i) x[i] += h / 6.0 * (k1_[i] + 2.0 * k2_[i] + 2.0 * k3_[i] + k4_[i]);
  }

  // Largest node acceleration [m/s^2] with every velocity set to zero: the static residual force
  // over the node mass, so it is independent of gamma.
  double StaticResidual(const std::vector<double>& x, Vec3* force) const {
    std::vector<double> x0 = x, d(x.size());
    for (int i = 0; i < tether_.nodes(); ++i) {
      for (int k = 3; k < 6; ++k) x0[6 * i + k] = 0.0;
    }
    F(0.0, x0.data(), d.data(), force);
    double r = 0.0;
    for (int i = 0; i < tether_.nodes(); ++i)
      r = std::max(r, Vec3(d[6 * i + 3], d[6 * i + 4], d[6 * i + 5]).norm());
    return r;
  }

 private:
  const Tether& tether_;
  Vec3 attachment_;
  std::vector<Vec3> currents_;
  double gamma_;
  std::vector<double> k1_, k2_, k3_, k4_, tmp_;
};

// Irvine (1981), Ch. 2 (the elastic catenary), in this notation: origin at the anchor, z up, H the horizontal
// tension and V0 the vertical component (up) of the tension at the anchor in the direction of
// increasing Lagrangian (unstretched) coordinate s, V(s) = V0 + w s:
//   x(s) = H s / EA + H / w [asinh(V(s) / H) - asinh(V0 / H)]
//   z(s) = (V0 s + w s^2 / 2) / EA + H / w [sqrt(1 + (V(s) / H)^2) - sqrt(1 + (V0 / H)^2)]
struct ElasticCatenary {
  double w, ea, H, V0;
  double X(double s) const {
    return H * s / ea + H / w * (std::asinh((V0 + w * s) / H) - std::asinh(V0 / H));
  }
  double Z(double s) const {
    const double v = V0 + w * s;
    return (V0 * s + 0.5 * w * s * s) / ea + H / w * (std::hypot(1.0, v / H) - std::hypot(1.0, V0 / H));
  }
  double Tension(double s) const { return std::hypot(H, V0 + w * s); }
};

// Solves x(L) = span, z(L) = rise by Newton's method from the inextensible catenary.
ElasticCatenary SolveElasticCatenary(double length, double span, double rise, double w, double ea) {
  // Inextensible start: sinh(beta) / beta = sqrt(L^2 - rise^2) / span, a = span / (2 beta).
  const double ratio = std::sqrt(length * length - rise * rise) / span;
  boost::uintmax_t iterations = 200;
  const auto [lo, hi] =
      boost::math::tools::bisect([ratio](double b) { return std::sinh(b) / b - ratio; }, 1e-9, 50.0,
                                 boost::math::tools::eps_tolerance<double>(50), iterations);
  const double beta = 0.5 * (lo + hi);
  const double a = span / (2.0 * beta);
  const double mid = std::atanh(rise / length);
  ElasticCatenary c{w, ea, w * a, w * a * std::sinh(mid - beta)};
  for (int it = 0; it < 50; ++it) {
    const auto residual = [&](const ElasticCatenary& q) {
      return Eigen::Vector2d(q.X(length) - span, q.Z(length) - rise);
    };
    const Eigen::Vector2d r = residual(c);
    if (r.norm() < 1e-13 * length) break;
    Eigen::Matrix2d jac;
    const double dh = 1e-7 * c.H, dv = 1e-7 * std::max(c.H, std::abs(c.V0));
    ElasticCatenary ch = c, cv = c;
    ch.H += dh;
    cv.V0 += dv;
    jac.col(0) = (residual(ch) - r) / dh;
    jac.col(1) = (residual(cv) - r) / dv;
    const Eigen::Vector2d step = jac.partialPivLu().solve(r);
    c.H -= step(0);
    c.V0 -= step(1);
  }
  return c;
}

TetherParameters HeavyCable(int nodes) {
  TetherParameters p;
  p.length_m = 30.0;
  p.diameter_m = 0.02;
  p.linear_density_kg_m = 1.0;  // wet weight (1 - 0.322) 9.81 = 6.65 N/m
  p.axial_stiffness_N = 5e4;    // strain 1e-3 .. 3e-3 at the 50 .. 150 N of this catenary
  p.damping_N_s = 20.0;
  p.nodes = nodes;
  return p;
}

struct CatenaryResult {
  double error_over_sag;     // max node position error / sag
  double tension_rel_error;  // |F_vehicle| vs the analytic tension at s = L - l0 / 2
  double residual;           // static residual acceleration [m/s^2]
  double sag;                // [m]
};

CatenaryResult RunCatenary(int nodes) {
  const Tether tether(HeavyCable(nodes), "test");
  const Vec3 attachment(20.0, 0.0, -5.0);  // 20 m north, 5 m above the anchor
  std::vector<double> x(tether.state_size());
  tether.InitialState(0.0, attachment, x.data());
  Rk4Loop loop(tether, attachment, Vec3::Zero(), 2.0);
  const double h = 0.9 * tether.StableStep();
  const int steps = static_cast<int>(std::ceil(25.0 / h));
  for (int k = 0; k < steps; ++k) loop.Step(x, k * h, h);

  const double L = 30.0;
  const ElasticCatenary c =
      SolveElasticCatenary(L, 20.0, 5.0, tether.WetWeightPerMetre(), tether.parameters().axial_stiffness_N);
  // Sag: the largest vertical distance of the exact curve below the chord.
  double sag = 0.0;
  for (int k = 0; k <= 2000; ++k) {
    const double s = L * k / 2000.0;
    sag = std::max(sag, c.X(s) * 5.0 / 20.0 - c.Z(s));
  }
  double err = 0.0;
  for (int i = 0; i < nodes; ++i) {
    const double s = (i + 1) * tether.SegmentRestLength();
    err = std::max(err, (tether.NodePosition(x.data(), i) - Vec3(c.X(s), 0.0, -c.Z(s))).norm());
  }
  Vec3 force;
  const double residual = loop.StaticResidual(x, &force);
  const double t_exact = c.Tension(L - 0.5 * tether.SegmentRestLength());
  return {err / sag, std::abs(force.norm() - t_exact) / t_exact, residual, sag};
}

// A heavy, slack, elastic cable between fixed points settles onto Irvine's elastic catenary with
// the nodes at their Lagrangian coordinates s = (i + 1) L / (N + 1). The lumped masses carry each
// segment's weight half to either end node (a consistent lumping), so the polygon's error is
// second order in l0: measured 5.20e-3, 1.46e-3, 3.81e-4 of the 9.97 m sag for N = 10, 20, 40
// (ratios 3.6 and 3.8, approaching 4). The bounds allow 25 % above those and ask for a ratio above
// 3.3 per halving, so a first-order slip (ratio 2) fails.
TEST(Tether, ElasticCatenaryOfIrvine) {
  const CatenaryResult r10 = RunCatenary(10), r20 = RunCatenary(20), r40 = RunCatenary(40);
  for (const CatenaryResult& r : {r10, r20, r40}) {
    // Settled: measured 3e-10 m/s^2; a position error of 1e-6 m would leave ~1e-5 m/s^2.
    EXPECT_LT(r.residual, 1e-6);
    EXPECT_NEAR(r.sag, 9.97, 0.01);  // the geometry, not the model: guards the comparison's scale
  }
  EXPECT_LT(r10.error_over_sag, 6.5e-3);
  EXPECT_LT(r20.error_over_sag, 1.8e-3);
  EXPECT_LT(r40.error_over_sag, 4.8e-4);
  EXPECT_GT(r10.error_over_sag / r20.error_over_sag, 3.3);
  EXPECT_GT(r20.error_over_sag / r40.error_over_sag, 3.3);
  // The last segment's tension against the exact tension at its midpoint s = L - l0 / 2 (where a
  // straight segment's tension is second-order accurate): measured 3.35e-4, 8.75e-5, 2.23e-5
  // relative; 25 % margin, and second order again.
  EXPECT_LT(r10.tension_rel_error, 4.2e-4);
  EXPECT_LT(r20.tension_rel_error, 1.1e-4);
  EXPECT_LT(r40.tension_rel_error, 2.8e-5);
  EXPECT_GT(r10.tension_rel_error / r20.tension_rel_error, 3.3);
  EXPECT_GT(r20.tension_rel_error / r40.tension_rel_error, 3.3);
}

// A taut cable released from a straight line, that falls and swings under its weight, with no drag,
// damping or added mass and both ends fixed: the model is then conservative (with added mass it is
// not, docs/tether.md: 0.26 J of this swing's 40 J, whatever h). RK4 on an oscillator loses energy
// as |R(i omega h)|^2 = 1 - (omega h)^6 / 72 + ..., so the drift over a fixed time is O(h^5); the
// axial waves the release excites, near the stable step, dominate it. Measured drift over 20 s as a
// fraction of the largest kinetic energy (39.8 J): 3.69e-5 at h = StableStep / 2 and 1.22e-6 at
// StableStep / 4 (ratio 30, against 2^5 = 32). The bounds are 35 % above, and the ratio above 16
// (fourth order) so that a lower-order slip fails. The segments stay taut (measured least strain
// 5.7e-4 against the 2e-3 pre-strain), so the tension's kink at zero strain does not enter.
double EnergyDrift(double fraction_of_stable_step, double* kinetic_max) {
  TetherParameters p;
  p.length_m = 15.0;
  p.diameter_m = 0.02;
  p.linear_density_kg_m = 1.0;
  p.axial_stiffness_N = 2e4;
  p.normal_drag_coefficient = 0.0;
  p.tangential_drag_coefficient = 0.0;
  p.normal_added_mass_coefficient = 0.0;
  p.nodes = 20;
  const Tether tether(p, "test");
  const Vec3 attachment(15.03, 0.0, 0.0);  // 2e-3 pre-strain, so no segment goes slack
  std::vector<double> x(tether.state_size());
  tether.InitialState(0.0, attachment, x.data());
  Rk4Loop loop(tether, attachment, Vec3::Zero(), 0.0);
  const double h = fraction_of_stable_step * tether.StableStep();
  const int steps = static_cast<int>(std::ceil(20.0 / h));
  const double e0 = tether.Energy(0.0, x.data(), attachment);
  double drift = 0.0;
  *kinetic_max = 0.0;
  for (int k = 0; k < steps; ++k) {
    loop.Step(x, k * h, h);
    double kinetic = 0.0;
    for (int i = 0; i < tether.nodes(); ++i) {
      kinetic += 0.5 * tether.NodeMass() * tether.NodeVelocity(x.data(), i).squaredNorm();
    }
    *kinetic_max = std::max(*kinetic_max, kinetic);
    drift = std::max(drift, std::abs(tether.Energy((k + 1) * h, x.data(), attachment) - e0));
  }
  return drift / *kinetic_max;
}

TEST(Tether, ConservesEnergyWithoutDragOrDamping) {
  double ke_half = 0.0, ke_quarter = 0.0;
  const double half = EnergyDrift(0.5, &ke_half);
  const double quarter = EnergyDrift(0.25, &ke_quarter);
  EXPECT_GT(ke_half, 30.0);  // it really swings: measured 39.8 J
  EXPECT_NEAR(ke_quarter, ke_half, 0.01 * ke_half);
  EXPECT_LT(half, 5e-5);
  EXPECT_LT(quarter, 1.7e-6);
  EXPECT_GT(half / quarter, 16.0);
}

// A slightly heavy umbilical between a surface anchor and a vehicle held 40 m below and 5 m east,
// in a uniform 1 m/s current towards north, settled: the vehicle's load for N nodes, as Derivative
// gives it (`tension`) and with the load of the half segment at the vehicle end added (`full`):
// its weight and its Morison drag along the last segment's direction.
struct CurrentLoadResult {
  Vec3 tension, full;
};

CurrentLoadResult CurrentLoad(int nodes) {
  TetherParameters p;
  p.length_m = 50.0;
  p.diameter_m = 0.02;
  p.wet_weight_N_m = 0.1;
  p.axial_stiffness_N = 3e4;
  p.damping_N_s = 20.0;
  p.nodes = nodes;
  const Tether tether(p, "test");
  const Vec3 attachment(0.0, 5.0, 40.0);
  const Vec3 current(1.0, 0.0, 0.0);
  std::vector<double> x(tether.state_size());
  tether.InitialState(0.0, attachment, x.data());
  // The slowest part of the settling is the bow turning about the chord from the vertical plane of
  // InitialState into the current, an overdamped mode (drag both restores and damps it) at a rate
  // ~ U / (2 bow) ~ 0.05 1/s; start with the bow already turned downstream. What is left decays at
  // ~0.1 1/s.
  const Vec3 chord = attachment.normalized();
  const Vec3 bow = (Vec3::UnitZ() - Vec3::UnitZ().dot(chord) * chord).normalized();
  const double angle = std::atan2(bow.cross(Vec3::UnitX()).dot(chord), bow.dot(Vec3::UnitX()));
  const Mat3 turn = Eigen::AngleAxisd(angle, chord).toRotationMatrix();
  for (int i = 0; i < tether.nodes(); ++i) {
    const Vec3 r = turn * tether.NodePosition(x.data(), i);
    for (int k = 0; k < 3; ++k) x[6 * i + k] = r[k];
  }
  Rk4Loop loop(tether, attachment, current, 0.0);
  const double h = 0.9 * tether.StableStep();
  const int steps = static_cast<int>(std::ceil(100.0 / h));
  for (int k = 0; k < steps; ++k) loop.Step(x, k * h, h);
  CurrentLoadResult r;
  // 1e-3 m/s^2 on a node of at most 2.8 kg is 3e-3 N, a thousandth of the differences compared.
  EXPECT_LT(loop.StaticResidual(x, &r.tension), 1e-3) << nodes << " nodes";

  const Vec3 e = (attachment - tether.NodePosition(x.data(), nodes - 1)).normalized();
  const double half = 0.5 * tether.SegmentRestLength();
  const Vec3 vt = e.dot(current) * e, vn = current - vt;  // water relative to the resting cable
  const Vec3 drag = 0.5 * 1025.0 * 0.02 * half * (1.2 * vn.norm() * vn + 0.01 * kPi * vt.norm() * vt);
  r.full = r.tension + drag + Vec3(0.0, 0.0, tether.VehicleEndHalfWeight());
  return r;
}

// The vehicle's load converges to first order in l0, because Derivative leaves the half segment at
// the vehicle end out (docs/tether.md): measured differences 8.87, 4.59, 2.36 N for N = 5 -> 10 ->
// 20 -> 40 (ratios 0.52, 0.51) on a 209 N load. With that half segment's load added the
// differences are 3.93, 1.16, 0.318 N (ratios 0.30, 0.27): second order, the lumping's own order.
// The ratio bounds, 0.6 and 0.35, sit between first (0.5) and second order (0.25) with margin.
// The bound: the whole cable square to the flow, 0.5 rho Cn d L U^2 = 615 N, of which the vehicle
// carries part (measured 172 N north).
TEST(Tether, CurrentLoadConvergesWithNodes) {
  const CurrentLoadResult r5 = CurrentLoad(5), r10 = CurrentLoad(10), r20 = CurrentLoad(20),
                          r40 = CurrentLoad(40);
  const double d1 = (r10.tension - r5.tension).norm(), d2 = (r20.tension - r10.tension).norm(),
               d3 = (r40.tension - r20.tension).norm();
  const double c1 = (r10.full - r5.full).norm(), c2 = (r20.full - r10.full).norm(),
               c3 = (r40.full - r20.full).norm();
  const double bound = 0.5 * 1025.0 * 1.2 * 0.02 * 50.0 * 1.0;
  EXPECT_GT(r40.tension.x(), 0.1 * bound);
  EXPECT_LT(r40.tension.x(), bound);
  EXPECT_LT(d2 / d1, 0.6);
  EXPECT_LT(d3 / d2, 0.6);
  EXPECT_LT(c2 / c1, 0.35);
  EXPECT_LT(c3 / c2, 0.35);
}

TetherParameters Umbilical() {
  TetherParameters p;
  p.length_m = 50.0;
  p.diameter_m = 0.02;
  p.wet_weight_N_m = 0.1;
  p.axial_stiffness_N = 3e5;
  p.damping_N_s = 75.0;
  return p;
}

// Segment tension: EA e + c de/dt when stretched; nothing when shorter than its rest length, however
// fast it opens; nothing when a stretched segment closes fast enough to push.
TEST(Tether, SegmentsCarryTensionOnly) {
  TetherParameters p = Umbilical();
  p.nodes = 2;
  const Tether tether(p, "test");
  const double l0 = tether.SegmentRestLength(), ea = 3e5, c = 75.0;
  std::vector<double> x(6 * 2, 0.0);
  const Vec3 attachment(3.0 * l0, 0.0, 0.0);
  auto set = [&](int i, const Vec3& r, const Vec3& v) {
    for (int k = 0; k < 3; ++k) {
      x[6 * i + k] = r[k];
      x[6 * i + 3 + k] = v[k];
    }
  };
  // Segment 0 stretched 1e-3 and opening at 0.01 m/s; segment 1 compressed to half, opening fast;
  // segment 2 stretched 1e-4 but closing at 10 m/s (EA e = 30 N < c |de/dt| = 75 10 / l0 = 45 N).
  set(0, Vec3(1.001 * l0, 0.0, 0.0), Vec3(0.01, 0.0, 0.0));
  set(1, Vec3(1.501 * l0, 0.0, 0.0), Vec3(5.0, 0.0, 0.0));
  const Vec3 end(1.501 * l0 + 1.0001 * l0, 0.0, 0.0);
  const Vec3 end_velocity(-5.0, 0.0, 0.0);
  // Rounding of 1e-3 l0 differences: 1e-12 relative.
  EXPECT_NEAR(tether.SegmentTension(0.0, x.data(), 0, attachment, Vec3::Zero()), ea * 1e-3 + c * 0.01 / l0,
              1e-9 * ea);
  EXPECT_EQ(tether.SegmentTension(0.0, x.data(), 1, attachment, Vec3::Zero()), 0.0);
  EXPECT_EQ(tether.SegmentTension(0.0, x.data(), 2, end, end_velocity), 0.0);

  // No tension anywhere: the vehicle feels nothing and each node only its weight less buoyancy.
  set(0, Vec3(0.5 * l0, 0.0, 0.0), Vec3::Zero());
  set(1, Vec3(1.0 * l0, 0.0, 0.0), Vec3::Zero());
  std::vector<double> d(x.size());
  Vec3 force(1.0, 1.0, 1.0);
  tether.Derivative(0.0, x.data(), d.data(), Vec3(1.5 * l0, 0.0, 0.0), Vec3::Zero(), nullptr, &force);
  EXPECT_EQ(force, Vec3::Zero());
  const double g_eff = tether.WetWeightPerMetre() / tether.MassPerMetre();  // along the tangent
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(d[6 * i + 3], 0.0, 1e-15);
    EXPECT_NEAR(d[6 * i + 5],
                g_eff * tether.MassPerMetre() * l0 / (tether.NodeMass() + tether.NodeAddedMass()), 1e-12);
  }

  // A stretched last segment pulls the vehicle towards the last node: -T e.
  tether.Derivative(0.0, x.data(), d.data(), Vec3(1.0 * l0, 1.01 * l0, 0.0), Vec3::Zero(), nullptr, &force);
  EXPECT_NEAR(force.y(), -ea * 0.01, 1e-9 * ea);
  EXPECT_NEAR(force.x(), 0.0, 1e-9 * ea);
}

// One node's acceleration against the Morison terms written out: normal drag on d l with added
// mass, tangential drag on pi d l without, in the velocity relative to the water.
TEST(Tether, MorisonDragAndNormalAddedMassOnOneNode) {
  TetherParameters p = Umbilical();
  p.nodes = 2;
  const Tether tether(p, "test");
  const double l0 = tether.SegmentRestLength(), rho = 1025.0, d = 0.02;
  // All segments exactly at rest length along north: no tension, tangent north.
  std::vector<double> x = {l0, 0, 0, 0.3, 0.2, -0.4, 2 * l0, 0, 0, 0, 0, 0};
  const Vec3 currents[2] = {Vec3(-0.5, 0.1, 0.2), Vec3::Zero()};
  std::vector<double> dx(x.size());
  tether.Derivative(0.0, x.data(), dx.data(), Vec3(3 * l0, 0, 0), Vec3::Zero(), currents, nullptr);
  const Vec3 vr = Vec3(0.3, 0.2, -0.4) - currents[0];
  const Vec3 vt(vr.x(), 0, 0), vn(0, vr.y(), vr.z());
  const double m = tether.NodeMass(), ma = rho * 1.0 * kPi * d * d / 4 * l0;
  const Vec3 fn = -0.5 * rho * 1.2 * d * l0 * vn.norm() * vn + Vec3(0, 0, tether.WetWeightPerMetre() * l0);
  const Vec3 ft = -0.5 * rho * 0.01 * kPi * d * l0 * vt.norm() * vt;
  const Vec3 expected = fn / (m + ma) + ft / m;
  EXPECT_NEAR(tether.NodeAddedMass(), ma, 1e-14);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(dx[k], x[3 + k], 0.0);
    EXPECT_NEAR(dx[3 + k], expected[k], 1e-12) << k;  // the same arithmetic in another order
  }
  // The wet weight convention: mu = w / g + rho pi d^2 / 4.
  EXPECT_NEAR(tether.MassPerMetre(), 0.1 / 9.81 + rho * kPi * d * d / 4, 1e-15);
}

// Starts: straight and evenly stretched when the ends are L or more apart; else a catenary whose
// chords are each just under l0 (no segment strained), hanging down; a vertical chord folds.
TEST(Tether, InitialStateIsUnstrained) {
  TetherParameters p = Umbilical();
  p.anchor_ned_m = Vec3(1.0, 2.0, 3.0);
  const Tether tether(p, "test");
  std::vector<double> x(tether.state_size());
  const double l0 = tether.SegmentRestLength();
  auto check_chords = [&](const Vec3& attachment, double lo, double hi) {
    for (int j = 0; j <= tether.nodes(); ++j) {
      const Vec3 a = j == 0 ? p.anchor_ned_m : tether.NodePosition(x.data(), j - 1);
      const Vec3 b = j == tether.nodes() ? attachment : tether.NodePosition(x.data(), j);
      EXPECT_GE((b - a).norm() / l0, lo) << j;
      EXPECT_LE((b - a).norm() / l0, hi) << j;
    }
    for (int i = 0; i < tether.nodes(); ++i) EXPECT_EQ(tether.NodeVelocity(x.data(), i), Vec3::Zero());
  };
  const Vec3 taut = p.anchor_ned_m + Vec3(30.0, 40.0, 0.0) * 1.002;  // 50.1 m away
  tether.InitialState(0.0, taut, x.data());
  check_chords(taut, 1.002 - 1e-12, 1.002 + 1e-12);

  // 30 m north and 20 m down: chords of an arc of length l0 with radius >= the catenary's a ~ 10 m
  // are shorter by (l0 / a)^2 / 24 < 3e-3; the last one closes the curve to 1e-9 (bisection).
  const Vec3 slack = p.anchor_ned_m + Vec3(30.0, 0.0, 20.0);
  tether.InitialState(0.0, slack, x.data());
  check_chords(slack, 1.0 - 3e-3, 1.0 + 1e-9);
  double deepest = 0.0;
  for (int i = 0; i < tether.nodes(); ++i) deepest = std::max(deepest, tether.NodePosition(x.data(), i).z());
  EXPECT_GT(deepest, slack.z());  // it sags below the lower end

  // Straight down by 30 m: the 20 m of slack fold 10 m below the attachment, legs on the vertical.
  const Vec3 below = p.anchor_ned_m + Vec3(0.0, 0.0, 30.0);
  tether.InitialState(0.0, below, x.data());
  check_chords(below, 0.0, 1.0 + 1e-12);
  for (int i = 0; i < tether.nodes(); ++i) deepest = std::max(deepest, tether.NodePosition(x.data(), i).z());
  EXPECT_NEAR(deepest, below.z() + 10.0, l0);
}

// A support vessel: the anchor moves at constant velocity, and a cable translating with it in
// still water keeps its strain (no damping force) while the anchor is where it should be.
TEST(Tether, MovingAnchor) {
  TetherParameters p = Umbilical();
  p.anchor_velocity_ned_m_s = Vec3(0.5, -0.2, 0.0);
  p.normal_drag_coefficient = 0.0;
  p.tangential_drag_coefficient = 0.0;
  const Tether tether(p, "test");
  const double t = 4.0;
  EXPECT_EQ(tether.AnchorPosition(t), Vec3(2.0, -0.8, 0.0));
  const Vec3 attachment = tether.AnchorPosition(t) + Vec3(0.0, 0.0, 50.05);
  std::vector<double> x(tether.state_size());
  tether.InitialState(t, attachment, x.data());
  for (int i = 0; i < tether.nodes(); ++i) {
    for (int k = 0; k < 3; ++k) x[6 * i + 3 + k] = p.anchor_velocity_ned_m_s[k];
  }
  for (int j = 0; j <= tether.nodes(); ++j) {
    EXPECT_NEAR(tether.SegmentTension(t, x.data(), j, attachment, p.anchor_velocity_ned_m_s), 3e5 * 1e-3,
                1e-6);
  }
}

TEST(Tether, ValidationNamesTheKey) {
  auto message = [](const TetherParameters& p) -> std::string {
    try {
      const Tether tether(p, "tether.yaml");
      return "";
    } catch (const InputError& e) {
      return e.what();
    }
  };
  EXPECT_EQ(message(Umbilical()), "");
  TetherParameters p = Umbilical();
  p.nodes = 1;
  EXPECT_EQ(message(p), "tether.yaml: tether.nodes: must be an integer in [2, 10000], got 1");
  p = Umbilical();
  p.axial_stiffness_N = -1.0;
  EXPECT_EQ(message(p), "tether.yaml: tether.axial_stiffness_N: must be a positive finite number, got -1 N");
  p = Umbilical();
  p.linear_density_kg_m = 0.4;
  EXPECT_EQ(message(p),
            "tether.yaml: tether: give exactly one of linear_density_kg_m and wet_weight_N_m, got both");
  p.linear_density_kg_m.reset();
  p.wet_weight_N_m.reset();
  EXPECT_EQ(message(p),
            "tether.yaml: tether: give exactly one of linear_density_kg_m and wet_weight_N_m, got neither");
  p = Umbilical();
  p.wet_weight_N_m = -4.0;  // floats harder than its displaced water (3.16 N/m) could lift
  EXPECT_NE(message(p).find("tether.wet_weight_N_m: must be a finite number above -rho g pi d^2 / 4 = -3.15"),
            std::string::npos)
      << message(p);
  p = Umbilical();
  p.anchor_ned_m.y() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(message(p), "tether.yaml: tether.anchor_ned_m: must be three finite numbers, got [0, inf, 0] m");
  p = Umbilical();
  p.length_m = TetherParameters::kNotGiven;
  EXPECT_EQ(message(p), "tether.yaml: tether.length_m: must be a positive finite number, got nan m");
  p = Umbilical();
  p.damping_N_s = -2.0;
  EXPECT_EQ(message(p), "tether.yaml: tether.damping_N_s: must be a non-negative finite number, got -2 N s");
  p = Umbilical();
  p.normal_drag_coefficient = 120.0;
  EXPECT_EQ(message(p),
            "tether.yaml: tether.normal_drag_coefficient: must be a finite number in [0, 10], got 120");
  // No source: no prefix.
  p = Umbilical();
  p.diameter_m = 0.0;
  try {
    ValidateTetherParameters(p, "");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "tether.diameter_m: must be a finite number in (0, 1], got 0 m");
  }
}

// Largest displacement from `x0` over a run of RK4 steps of h on a taut, weightless straight cable
// given an alternating axial perturbation (the shape of the highest axial mode).
double AxialGrowth(const Tether& tether, const Vec3& attachment, double h, int steps) {
  std::vector<double> x(tether.state_size());
  tether.InitialState(0.0, attachment, x.data());
  const std::vector<double> x0 = x;
  for (int i = 0; i < tether.nodes(); ++i) x[6 * i] += (i % 2 ? 1e-6 : -1e-6) * tether.SegmentRestLength();
  auto norm = [&](const std::vector<double>& y) {
    double s = 0.0;
    for (int i = 0; i < tether.nodes(); ++i)
      s += (tether.NodePosition(y.data(), i) - tether.NodePosition(x0.data(), i)).squaredNorm();
    return std::sqrt(s);
  };
  const double start = norm(x);
  Rk4Loop loop(tether, attachment, Vec3::Zero(), 0.0);
  double worst = 0.0;
  for (int k = 0; k < steps; ++k) {
    loop.Step(x, k * h, h);
    const double n = norm(x);
    if (!std::isfinite(n)) return std::numeric_limits<double>::infinity();
    worst = std::max(worst, n / start);
  }
  return worst;
}

// StableStep is the sharp RK4 limit of the axial waves: 2 sqrt(2) / omega_max without damping. A
// perturbed taut cable stays bounded at 0.8x and 0.97x and grows at 1.05x and 1.2x (RK4's gain on
// the highest mode, 0.997 omega_max for N = 20, is 1.38 and 3 per step there) until its segments go
// slack, which stops the growth near the 1e-3 pre-strain, 1e3 times the perturbation. With damping
// the limit moves (here by +4 % and -16 %), and the same holds around it.
TEST(Tether, StableStepIsTheRk4Limit) {
  TetherParameters p = Umbilical();
  p.wet_weight_N_m = 0.0;
  p.damping_N_s = 0.0;
  const Tether undamped(p, "test");
  const double omega = 2.0 * std::sqrt(3e5 / (undamped.SegmentRestLength() * undamped.NodeMass()));
  EXPECT_NEAR(undamped.StableStep() * omega, 2.0 * std::sqrt(2.0), 1e-9);  // bisection to 1e-15

  const Vec3 attachment(0.0, 0.0, 50.05);  // strain 1e-3 >> the 1e-6 perturbation: stays taut
  for (const double c : {0.0, 75.0, 750.0}) {
    p.damping_N_s = c;
    const Tether tether(p, "test");
    const double h = tether.StableStep();
    for (const double f : {0.8, 0.97, 1.05, 1.2}) {
      const double growth = AxialGrowth(tether, attachment, f * h, 1000);
      // Bounded: RK4's gain is below 1 in every mode; the 1.5 allows the modes to add up in the
      // 2-norm (the step map is not normal). Measured 0.998..0.999 below; above, 4e3..7e4 except
      // near the limit with critical damping (c = 750 N s: zeta = 1 on the highest mode), 107.
      if (f < 1.0) {
        EXPECT_LT(growth, 1.5) << c << " " << f;
      } else {
        EXPECT_GT(growth, 50.0) << c << " " << f;
      }
    }
  }
}

}  // namespace
}  // namespace rovbench
