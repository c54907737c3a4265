// Thrust allocation: exact delivery without limits, least squares and minimum norm, the weighted
// inverse against a direct KKT solve, the limits on random large demands, the constrained QP's
// optimality, and input errors. Random demands are seeded (test::Rng).
#include "rovbench/control/allocation.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "rovbench/common/errors.h"
#include "test_util.h"

namespace rovbench {
namespace {

constexpr AllocationMethod kMethods[] = {AllocationMethod::PseudoInverse, AllocationMethod::Weighted,
                                         AllocationMethod::Constrained};

// A random direction (normal components, normalised) scaled to a norm in [0, max_norm].
Vec6 RandomWrench(double max_norm) {
  Vec6 d;
  for (int i = 0; i < 6; ++i) d(i) = test::Normal();
  return d.normalized() * test::Uniform(0.0, max_norm);
}

Vehicle WithThrusters(const std::string& name, const Mat6X& t, double limit_V) {
  Vehicle v = BenchmarkVehicle();
  v.name = name;
  v.thruster_matrix = t;
  v.command_min_V = VecX::Constant(t.cols(), -limit_V);
  v.command_max_V = VecX::Constant(t.cols(), limit_V);
  return v;
}

// Chapter 1's four-thruster vehicle (6 x 4, rank 4) with a gain so that F_T is not the identity.
Vehicle FourThrusterVehicle() {
  FourThrusterGeometry g;
  g.alpha_m = 0.3;
  g.beta_rad = 0.4;
  g.gamma_m = 0.25;
  g.delta_m = 0.2;
  g.epsilon_m = 0.1;
  Vehicle v = WithThrusters("four_thruster", FourThrusterConfiguration(g), 100.0);
  v.thruster_gain = 2.5;
  return v;
}

// The benchmark's six thrusters plus copies of T1 and T5 (columns 7 and 8): 6 x 8, rank 6, with
// the null space spanned by e1 - e7 and e5 - e8.
Vehicle RedundantVehicle() {
  const Mat6X t6 = BenchmarkThrusterConfiguration();
  Mat6X t(6, 8);
  t << t6, t6.col(0), t6.col(4);
  return WithThrusters("redundant8", t, 100.0);
}

// The benchmark with T2 mounted like T1: 6 x 6 of rank 5, so A W^-1 A' is singular.
Vehicle RankDeficientVehicle() {
  Mat6X t = BenchmarkThrusterConfiguration();
  t.col(1) = t.col(0);
  return WithThrusters("rank5", t, 100.0);
}

double Residual(const Model& m, const VecX& u, const Vec6& tau) { return (m.thrust_map * u - tau).norm(); }

bool WithinLimits(const Model& m, const VecX& u) {
  return u.allFinite() && (u.array() >= m.vehicle.command_min_V.array()).all() &&
         (u.array() <= m.vehicle.command_max_V.array()).all();
}

// Largest violation of the KKT conditions of min 0.5 ||A u - tau||^2 over the box, relative to
// |A| |tau|: g = A'(A u - tau) must vanish on free commands, be <= 0 at an upper limit and >= 0 at
// a lower one.
double KktViolation(const Model& m, const VecX& u, const Vec6& tau) {
  const VecX g = m.thrust_map.transpose() * (m.thrust_map * u - tau);
  const VecX& lo = m.vehicle.command_min_V;
  const VecX& hi = m.vehicle.command_max_V;
  double worst = 0.0;
  for (Eigen::Index i = 0; i < u.size(); ++i) {
    double v = std::abs(g(i));
    if (u(i) >= hi(i) - 1e-12) v = std::max(0.0, g(i));
    if (u(i) <= lo(i) + 1e-12) v = std::max(0.0, -g(i));
    worst = std::max(worst, v);
  }
  return worst / (m.thrust_map.norm() * tau.norm());
}

TEST(AllocationNames, RoundTrip) {
  for (AllocationMethod m : kMethods) EXPECT_EQ(ParseAllocation(AllocationName(m)), m);
  EXPECT_STREQ(AllocationName(AllocationMethod::PseudoInverse), "pseudoinverse");
  EXPECT_STREQ(AllocationName(AllocationMethod::Weighted), "weighted");
  EXPECT_STREQ(AllocationName(AllocationMethod::Constrained), "constrained");
}

TEST(AllocationNames, UnknownNameListsTheChoices) {
  try {
    ParseAllocation("qp");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    for (const char* s : {"\"qp\"", "pseudoinverse", "weighted", "constrained"}) {
      EXPECT_NE(msg.find(s), std::string::npos) << msg;
    }
  }
  EXPECT_THROW(ParseAllocation("PseudoInverse"), InputError);  // names are exact, as in the files
}

TEST(Allocation, BenchmarkDeliversSmallWrenchesExactly) {
  // |tau| <= 10 needs |u| <= 10 / sigma_min(T) ~ 31 V: no limit is touched, so every method must
  // reproduce tau up to rounding (cond(T) ~ 5.5).
  const Model m = MakeModel(BenchmarkVehicle());
  const Eigen::PartialPivLU<Mat6> lu(Mat6(m.thrust_map));
  const VecX weights = (VecX(6) << 1.0, 3.0, 0.5, 2.0, 1.0, 7.0).finished();
  for (int k = 0; k < 100; ++k) {
    const Vec6 tau = RandomWrench(10.0);
    const Vec6 u_exact = lu.solve(tau);
    for (AllocationMethod method : kMethods) {
      SCOPED_TRACE(AllocationName(method));
      // A square invertible T has a single exact solution, whatever the weights.
      const Allocator alloc(m, method, weights);
      const AllocationResult r = alloc.Allocate(tau);
      EXPECT_LE((r.delivered - tau).norm(), 1e-12 * tau.norm());
      EXPECT_LE(r.unmet.norm(), 1e-12 * tau.norm());
      EXPECT_LE((r.command_V - u_exact).norm(), 1e-12 * u_exact.norm());
      EXPECT_FALSE(r.saturated);
    }
  }
  const Allocator pinv(m, AllocationMethod::PseudoInverse);
  EXPECT_TRUE(test::Near(pinv.inverse(), lu.inverse(), 1e-12, 1e-12));
}

TEST(Allocation, FourThrustersGiveTheLeastSquaresCommand) {
  // Four thrusters span only 4 of the 6 wrench directions: the best any method can do without limits
  // is the least-squares command, whose residual is orthogonal to range(A).
  const Model m = MakeModel(FourThrusterVehicle());
  const MatX a = m.thrust_map;
  // References by normal equations (cond(A)^2 ~ 17 here), independent of the allocator's SVD.
  ASSERT_EQ(Eigen::FullPivLU<MatX>(a).rank(), 4);
  const Eigen::LLT<MatX> normal(a.transpose() * a);
  for (int k = 0; k < 100; ++k) {
    const Vec6 tau = RandomWrench(10.0);
    const VecX u_ls = normal.solve(a.transpose() * tau);
    for (AllocationMethod method : kMethods) {
      SCOPED_TRACE(AllocationName(method));
      const AllocationResult r = Allocator(m, method).Allocate(tau);
      EXPECT_LE((r.command_V - u_ls).norm(), 1e-12 * u_ls.norm());
      EXPECT_LE((a.transpose() * r.unmet).norm(), 1e-12 * a.norm() * tau.norm());
      EXPECT_GT(r.unmet.norm(), 1e-6 * tau.norm());  // tau really is outside range(A)
      EXPECT_LE((r.unmet - (tau - a * r.command_V)).norm(), 1e-12 * tau.norm());
      EXPECT_FALSE(r.saturated);
    }
  }
}

TEST(Allocation, RedundantThrustersGiveTheMinimumNormCommand) {
  const Model m = MakeModel(RedundantVehicle());
  const MatX a = m.thrust_map;
  ASSERT_EQ(Eigen::FullPivLU<MatX>(a).rank(), 6);
  const Eigen::LLT<Mat6> gram(Mat6(a * a.transpose()));
  for (int k = 0; k < 100; ++k) {
    const Vec6 tau = RandomWrench(10.0);
    const VecX u_min = a.transpose() * gram.solve(tau);  // the minimum-norm solution of A u = tau
    for (AllocationMethod method : kMethods) {
      SCOPED_TRACE(AllocationName(method));
      const AllocationResult r = Allocator(m, method).Allocate(tau);
      EXPECT_LE((r.delivered - tau).norm(), 1e-12 * tau.norm());
      EXPECT_FALSE(r.saturated);
      if (method == AllocationMethod::PseudoInverse) {
        EXPECT_LE((r.command_V - u_min).norm(), 1e-12 * u_min.norm());
        // Duplicated thrusters share their load equally.
        EXPECT_NEAR(r.command_V(0), r.command_V(6), 1e-12 * u_min.norm());
        EXPECT_NEAR(r.command_V(4), r.command_V(7), 1e-12 * u_min.norm());
      } else {
        EXPECT_LE(r.command_V.norm(), (1.0 + 1e-6) * u_min.norm());
      }
    }
  }
}

TEST(Allocation, ConstrainedShiftsLoadToARedundantPartner) {
  // T1 limited to +-20 V, its copy T7 to +-100 V. The minimum-norm command wants 40 V on both; the
  // exact commands are u_min + a (e1 - e7) + b (e5 - e8), and the shortest feasible one moves the
  // excess 20 V of T1 to T7. Clipping instead loses 20 V worth of T1's wrench.
  Vehicle v = RedundantVehicle();
  v.command_min_V(0) = -20.0;
  v.command_max_V(0) = 20.0;
  const Model m = MakeModel(v);
  const VecX u_min = (VecX(8) << 40, 5, -3, 8, 10, -6, 40, 10).finished();  // orthogonal to the null space
  const Vec6 tau = m.thrust_map * u_min;
  const VecX u_best = (VecX(8) << 20, 5, -3, 8, 10, -6, 60, 10).finished();

  const AllocationResult clipped = Allocator(m, AllocationMethod::PseudoInverse).Allocate(tau);
  EXPECT_DOUBLE_EQ(clipped.command_V(0), 20.0);
  EXPECT_NEAR(clipped.unmet.norm(), 20.0 * m.thrust_map.col(0).norm(), 1e-9);

  const AllocationResult r = Allocator(m, AllocationMethod::Constrained).Allocate(tau);
  EXPECT_LE(r.unmet.norm(), 1e-10 * tau.norm());
  EXPECT_TRUE(test::Near(r.command_V, u_best, 1e-9 * u_best.norm()));
  EXPECT_TRUE(r.saturated);  // T1 sits on its limit
}

TEST(Allocation, ConstrainedSplitsSaturatedRedundantLoadEvenly) {
  // With equal limits, two copies of a thruster act like one thruster with twice the range: the
  // 8-thruster problem must deliver what the 6-thruster one with doubled T1, T5 limits delivers, and
  // the regularisation must split the load evenly (the minimum-norm split).
  const Model m8 = MakeModel(RedundantVehicle());
  Vehicle v6 = BenchmarkVehicle();
  for (int i : {0, 4}) {
    v6.command_min_V(i) *= 2.0;
    v6.command_max_V(i) *= 2.0;
  }
  const Model m6 = MakeModel(v6);
  const Allocator a8(m8, AllocationMethod::Constrained);
  const Allocator a6(m6, AllocationMethod::Constrained);
  int limited = 0;
  for (int k = 0; k < 200; ++k) {
    const Vec6 tau = RandomWrench(1000.0);
    const AllocationResult r8 = a8.Allocate(tau), r6 = a6.Allocate(tau);
    limited += r8.saturated;
    EXPECT_LE((r8.delivered - r6.delivered).norm(), 1e-9 * tau.norm()) << "tau " << tau.transpose();
    EXPECT_NEAR(r8.command_V(0), r8.command_V(6), 1e-9 * 100.0);
    EXPECT_NEAR(r8.command_V(4), r8.command_V(7), 1e-9 * 100.0);
  }
  EXPECT_GT(limited, 100);  // the comparison is about the limited case
}

TEST(Allocation, WeightedMinimisesTheWeightedNormAmongExactCommands) {
  // min u'Wu subject to A u = tau: KKT [2W A'; A 0] [u; lambda] = [0; tau].
  const Model m = MakeModel(RedundantVehicle());
  const MatX a = m.thrust_map;
  const VecX w = (VecX(8) << 1.0, 2.0, 0.5, 3.0, 1.5, 1.0, 4.0, 0.7).finished();
  const Allocator alloc(m, AllocationMethod::Weighted, w);
  MatX kkt = MatX::Zero(14, 14);
  kkt.topLeftCorner(8, 8) = 2.0 * MatX(w.asDiagonal());
  kkt.topRightCorner(8, 6) = a.transpose();
  kkt.bottomLeftCorner(6, 8) = a;
  const Eigen::FullPivLU<MatX> lu(kkt);
  ASSERT_TRUE(lu.isInvertible());
  for (int k = 0; k < 100; ++k) {
    const Vec6 tau = RandomWrench(10.0);
    VecX rhs = VecX::Zero(14);
    rhs.tail(6) = tau;
    const VecX u_kkt = lu.solve(rhs).head(8);
    const AllocationResult r = alloc.Allocate(tau);
    EXPECT_LE((r.command_V - u_kkt).norm(), 1e-10 * u_kkt.norm());
    EXPECT_LE(r.unmet.norm(), 1e-12 * tau.norm());
  }
  // Eq. 1.40 formed literally, now that A W^-1 A' is invertible.
  const MatX w_inv = w.cwiseInverse().asDiagonal();
  const MatX eq140 = w_inv * a.transpose() * (a * w_inv * a.transpose()).inverse();
  EXPECT_TRUE(test::Near(alloc.inverse(), eq140, 1e-12, 1e-10));
  // Unit weights (and no weights) are the pseudoinverse.
  const Allocator pinv(m, AllocationMethod::PseudoInverse);
  EXPECT_TRUE(test::Near(Allocator(m, AllocationMethod::Weighted).inverse(), pinv.inverse(), 1e-12, 1e-12));
  EXPECT_TRUE(test::Near(Allocator(m, AllocationMethod::Weighted, VecX::Ones(8)).inverse(), pinv.inverse(),
                         1e-12, 1e-12));
}

TEST(Allocation, HeavyWeightShiftsLoadOffAThruster) {
  // T7 duplicates T1: the optimality condition w1 u1 = a1' lambda = w7 u7 gives u7 = u1 w1 / w7.
  const Model m = MakeModel(RedundantVehicle());
  VecX w = VecX::Ones(8);
  w(6) = 100.0;
  const Allocator heavy(m, AllocationMethod::Weighted, w);
  const Allocator plain(m, AllocationMethod::PseudoInverse);
  for (int k = 0; k < 50; ++k) {
    const Vec6 tau = RandomWrench(10.0);
    const AllocationResult rh = heavy.Allocate(tau), rp = plain.Allocate(tau);
    EXPECT_LE(rh.unmet.norm(), 1e-12 * tau.norm());
    EXPECT_NEAR(rh.command_V(6), rh.command_V(0) / 100.0, 1e-12 * rh.command_V.norm());
    // The pair's total is what the wrench fixes; the heavy thruster's share of it drops from 1/2 to 1/101.
    EXPECT_NEAR(rh.command_V(0) + rh.command_V(6), rp.command_V(0) + rp.command_V(6),
                1e-12 * rp.command_V.norm());
    EXPECT_LE(std::abs(rh.command_V(6)), std::abs(rp.command_V(6)) * 2.0 / 101.0 + 1e-12);
  }
}

TEST(Allocation, WeightedHandlesASingularGramMatrix) {
  // Rank 5: A W^-1 A' is singular, so the inverse is pseudo. The result must still be a
  // least-squares command (A' unmet = 0) and, among those, the one of least u'Wu: W u orthogonal
  // to null(A).
  const Model m = MakeModel(RankDeficientVehicle());
  const MatX a = m.thrust_map;
  const VecX w = (VecX(6) << 2.0, 0.5, 1.0, 3.0, 1.0, 1.5).finished();
  ASSERT_EQ(Eigen::FullPivLU<MatX>(a).rank(), 5);
  const VecX null = (VecX(6) << 1.0, -1.0, 0.0, 0.0, 0.0, 0.0).finished() / std::sqrt(2.0);  // T1 - T2
  ASSERT_EQ((a * null).norm(), 0.0);
  const Allocator alloc(m, AllocationMethod::Weighted, w);
  EXPECT_TRUE(alloc.inverse().allFinite());
  for (int k = 0; k < 50; ++k) {
    const Vec6 tau = RandomWrench(10.0);
    for (AllocationMethod method : kMethods) {
      SCOPED_TRACE(AllocationName(method));
      const AllocationResult r = Allocator(m, method, w).Allocate(tau);
      EXPECT_FALSE(r.saturated);
      EXPECT_LE((a.transpose() * r.unmet).norm(), 1e-12 * a.norm() * tau.norm());
      const VecX metric = method == AllocationMethod::Weighted ? VecX(w) : VecX::Ones(6);
      EXPECT_NEAR(null.dot(metric.cwiseProduct(r.command_V)), 0.0, 1e-12 * r.command_V.norm());
    }
  }
}

TEST(Allocation, LimitsHoldAndConstrainedNeverDeliversLess) {
  // |tau| up to 1000 N (N m) is up to ~30 times what the benchmark's thrusters can give in some
  // directions, so most demands saturate.
  for (const Vehicle& v :
       {BenchmarkVehicle(), RedundantVehicle(), FourThrusterVehicle(), RankDeficientVehicle()}) {
    SCOPED_TRACE(v.name);
    const Model m = MakeModel(v);
    const Allocator pinv(m, AllocationMethod::PseudoInverse);
    const Allocator weighted(m, AllocationMethod::Weighted, VecX::LinSpaced(v.thruster_count(), 1.0, 3.0));
    const Allocator constrained(m, AllocationMethod::Constrained);
    int better = 0, limited = 0;
    constexpr int kDraws = 500;
    for (int k = 0; k < kDraws; ++k) {
      const Vec6 tau = RandomWrench(1000.0);
      AllocationResult rp;
      for (const Allocator* alloc : {&pinv, &weighted, &constrained}) {
        SCOPED_TRACE(AllocationName(alloc->method()));
        const AllocationResult r = alloc->Allocate(tau);
        ASSERT_TRUE(WithinLimits(m, r.command_V)) << r.command_V.transpose();
        EXPECT_LE((r.delivered - m.thrust_map * r.command_V).norm(), 1e-12 * tau.norm());
        EXPECT_LE((r.unmet - (tau - r.delivered)).norm(), 1e-12 * tau.norm());
        const bool on_limit = ((r.command_V - v.command_min_V).array() <= 1e-12).any() ||
                              ((v.command_max_V - r.command_V).array() <= 1e-12).any();
        EXPECT_EQ(r.saturated, on_limit);
        if (alloc == &pinv) rp = r;
      }
      const VecX unclipped = pinv.inverse() * tau;
      const bool clipped = unclipped != rp.command_V;
      limited += clipped;
      EXPECT_EQ(rp.saturated, clipped);
      const double rc = constrained.Allocate(tau).unmet.norm();
      EXPECT_LE(rc, rp.unmet.norm() + 1e-9) << "tau " << tau.transpose();
      better += rc < rp.unmet.norm() - 1e-6;
    }
    EXPECT_GT(limited, kDraws / 2);
    EXPECT_GE(better, kDraws * 3 / 10) << limited << " limited";
  }
}

TEST(Allocation, ConstrainedCommandSatisfiesKkt) {
  // No single-thruster move can reduce the residual: free commands have zero gradient, saturated
  // ones a gradient that pushes them against their limit. The clipped pseudoinverse fails the same
  // check, which shows that it discriminates.
  for (const Vehicle& v :
       {BenchmarkVehicle(), RedundantVehicle(), FourThrusterVehicle(), RankDeficientVehicle()}) {
    SCOPED_TRACE(v.name);
    const Model m = MakeModel(v);
    const Allocator constrained(m, AllocationMethod::Constrained);
    const Allocator pinv(m, AllocationMethod::PseudoInverse);
    int pinv_fails = 0;
    for (int k = 0; k < 50; ++k) {
      const Vec6 tau = RandomWrench(1000.0);
      const AllocationResult r = constrained.Allocate(tau);
      EXPECT_LE(KktViolation(m, r.command_V, tau), 1e-8) << "tau " << tau.transpose();
      pinv_fails += KktViolation(m, pinv.Allocate(tau).command_V, tau) > 1e-3;

      const double base = r.unmet.norm();
      for (Eigen::Index i = 0; i < r.command_V.size(); ++i) {
        const double lo = v.command_min_V(i), hi = v.command_max_V(i), step = 1e-3 * (hi - lo);
        for (double d : {-step, step}) {
          VecX u = r.command_V;
          u(i) = std::clamp(u(i) + d, lo, hi);  // a saturated command can only move inward
          EXPECT_GE(Residual(m, u, tau), base - 1e-8) << "thruster " << i << " moved by " << d;
        }
      }
    }
    EXPECT_GT(pinv_fails, 25);
  }
}

TEST(Allocation, NonFiniteDemandIsARunError) {
  const Model m = MakeModel(BenchmarkVehicle());
  for (AllocationMethod method : kMethods) {
    const Allocator alloc(m, method);
    for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                       -std::numeric_limits<double>::infinity()}) {
      Vec6 tau = Vec6::Constant(1.0);
      tau(3) = bad;
      try {
        alloc.Allocate(tau);
        ADD_FAILURE() << AllocationName(method) << ": no RunError for " << bad;
      } catch (const RunError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("tau[3]"), std::string::npos) << msg;
        EXPECT_NE(msg.find("(K)"), std::string::npos) << msg;
      }
    }
  }
}

TEST(Allocation, HugeFiniteDemandStillGivesLimitedCommands) {
  // Finite but near the double range: A^+ tau overflows, and the commands must still be finite.
  for (const Vehicle& v : {BenchmarkVehicle(), RedundantVehicle()}) {
    const Model m = MakeModel(v);
    for (double big : {1e300, std::numeric_limits<double>::max()}) {
      const Vec6 tau = (Vec6() << big, -big, big, -big, big, big).finished();
      for (AllocationMethod method : kMethods) {
        SCOPED_TRACE(AllocationName(method));
        const AllocationResult r = Allocator(m, method).Allocate(tau);
        EXPECT_TRUE(WithinLimits(m, r.command_V)) << r.command_V.transpose();
        EXPECT_TRUE(r.saturated);
      }
    }
  }
}

TEST(Allocation, BadWeightsAreInputErrors) {
  const Model m = MakeModel(BenchmarkVehicle());
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  std::vector<VecX> bad = {VecX::Ones(3), VecX::Ones(7)};
  for (double x : {0.0, -1.0, nan, inf}) {
    VecX w = VecX::Ones(6);
    w(2) = x;
    bad.push_back(w);
  }
  for (const VecX& w : bad) {
    try {
      Allocator(m, AllocationMethod::Weighted, w);
      ADD_FAILURE() << "no InputError for weights " << w.transpose();
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("weights"), std::string::npos) << e.what();
    }
    // The other methods ignore weights, as documented.
    EXPECT_NO_THROW(Allocator(m, AllocationMethod::PseudoInverse, w));
  }
}

}  // namespace
}  // namespace rovbench
