// A linear model as a prediction of the full state: the book's frozen models (absolute states),
// the exact linearisations (deviations), and the check of which states an operating point may set.
#include "rovbench/analysis/linear_prediction.h"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "rovbench/sim/simulator.h"
#include "test_util.h"

namespace rovbench {
namespace {

using test::ErrorOf;
using test::Near;

const Model& Bench() {
  static const Model m = MakeModel(BenchmarkVehicle());
  return m;
}

Vec12 OperatingPoint() {
  Vec12 x0 = Vec12::Zero();
  x0(5) = 1.57;   // psi
  x0(6) = 0.3;    // u
  x0(7) = -0.05;  // v
  x0(8) = 0.1;    // w
  x0(11) = 0.02;  // r
  return x0;
}

TEST(BookOperatingPoint, TakesUVWRAndPsiOfTheFullState) {
  const BookOperatingPoint op = BookOperatingPointOf(OperatingPoint());
  EXPECT_EQ(op.u_o, 0.3);
  EXPECT_EQ(op.v_o, -0.05);
  EXPECT_EQ(op.w_o, 0.1);
  EXPECT_EQ(op.r_o, 0.02);
  EXPECT_EQ(op.psi_o, 1.57);
  RequireBookOperatingPointStates({"u", "v", "w", "r", "psi"}, "--operating-point");
  EXPECT_EQ(ErrorOf([] {
              RequireBookOperatingPointStates({"u", "q", "z"}, "--operating-point");
            }),
            "--operating-point: the book's frozen model takes u, v, w, r and psi, not 'q'");
}

TEST(BookOperatingPoint, EachPlaneSeesOnlyItsOwnVelocities) {
  EXPECT_EQ(StatesOutsideBookPlane(BookPlane::Vertical, {"psi", "r", "u", "v", "w"}),
            (std::vector<std::string>{"r", "v"}));
  EXPECT_EQ(StatesOutsideBookPlane(BookPlane::Horizontal, {"psi", "r", "u", "v", "w"}),
            (std::vector<std::string>{"w"}));
  EXPECT_TRUE(StatesOutsideBookPlane(BookPlane::Vertical, {"u", "w", "psi"}).empty());
  EXPECT_TRUE(StatesOutsideBookPlane(BookPlane::Horizontal, {}).empty());
}

TEST(BookLinearPrediction, SixStatesAreTheVelocitiesAndTwelveAddThePose) {
  const Vec12 x0 = OperatingPoint();
  const LinearPrediction six = BookLinearPrediction(Bench(), BookPlane::Vertical, 6, x0);
  EXPECT_FALSE(six.deviation);
  EXPECT_EQ(six.full_index, (std::vector<int>{6, 7, 8, 9, 10, 11}));
  EXPECT_TRUE(Near(six.x_lin0, VecX(x0.tail<6>()), 0.0));
  EXPECT_TRUE(
      Near(six.ss.A, BookVelocityModel(Bench(), BookPlane::Vertical, BookOperatingPointOf(x0)).A, 0.0));
  EXPECT_TRUE(six.affine.isZero(0.0));
  EXPECT_EQ(six.u0.size(), Bench().thrust_map.cols());

  const LinearPrediction twelve = BookLinearPrediction(Bench(), BookPlane::Horizontal, 12, x0);
  EXPECT_EQ(twelve.full_index, (std::vector<int>{6, 7, 8, 9, 10, 11, 0, 1, 2, 3, 4, 5}));
  ASSERT_EQ(twelve.ss.state_count(), 12);
  for (int i = 0; i < 12; ++i) {
    EXPECT_EQ(twelve.ss.states[static_cast<std::size_t>(i)], kStateNames[twelve.full_index[i]]) << i;
    EXPECT_EQ(twelve.x_lin0(i), x0(twelve.full_index[i])) << i;
  }
  EXPECT_EQ(ErrorOf([&] { BookLinearPrediction(Bench(), BookPlane::Vertical, 8, x0); }),
            "the book's frozen models have 6 or 12 states, not 8");
}

TEST(PredictFullState, StartsAtTheOperatingPointAndLeavesTheMissingStatesNaN) {
  const Vec12 x0 = OperatingPoint();
  const int n = static_cast<int>(Bench().thrust_map.cols());
  const VecX t = VecX::LinSpaced(5, 0.0, 2.0);
  const LinearPrediction six = BookLinearPrediction(Bench(), BookPlane::Vertical, 6, x0);
  const MatX full = PredictFullState(six, VecX::Zero(n), t);
  ASSERT_EQ(full.rows(), 12);
  ASSERT_EQ(full.cols(), 5);
  EXPECT_TRUE(full.topRows(6).array().isNaN().all());  // a velocity model has no pose
  EXPECT_TRUE(Near(VecX(full.col(0).tail<6>()), VecX(x0.tail<6>()), 1e-15));

  const ReducedModel rm = MakeReducedModel(Bench(), Plane::Vertical);
  Vec12 in_plane = Vec12::Zero();
  in_plane(6) = 0.3;
  in_plane(8) = 0.1;
  const LinearPrediction reduced = ExactLinearPrediction(rm, in_plane, VecX::Zero(n));
  EXPECT_TRUE(reduced.deviation);
  EXPECT_EQ(reduced.full_index, FullStateIndex(rm));
  const MatX r = PredictFullState(reduced, VecX::Zero(n), t);
  for (int i = 0; i < 12; ++i) {
    const bool kept =
        std::find(reduced.full_index.begin(), reduced.full_index.end(), i) != reduced.full_index.end();
    EXPECT_EQ(r.row(i).array().isNaN().all(), !kept) << i;
  }
  EXPECT_TRUE(Near(VecX(r.col(0)(reduced.full_index)), VecX(in_plane(reduced.full_index)), 1e-15));
  EXPECT_EQ(ErrorOf([&] { PredictFullState(reduced, VecX::Zero(n + 1), t); }),
            fmt::format("linear prediction: {} commands for a model of {} inputs", n + 1, n));
}

TEST(PredictFullState, TheExactLinearisationIsRightToSecondOrder) {
  // At rest, heading east: a small command step moves the vehicle away, and the prediction's error
  // is that of the terms the linearisation drops (|nu| nu among them), second order, so half the
  // step leaves a quarter of the error. (A large step is no test: the benchmark has no linear yaw
  // or pitch damping, so there the linear model accelerates without bound.)
  Vec12 x0 = Vec12::Zero();
  x0(5) = 1.57;
  const int n = static_cast<int>(Bench().thrust_map.cols());
  const LinearPrediction p = ExactLinearPrediction(Bench(), x0, VecX::Zero(n));
  EXPECT_EQ(p.full_index.size(), 12u);
  EXPECT_TRUE(Near(p.affine, StateDerivative<double>(Bench(), x0, Vec6::Zero(), Vec3::Zero()), 0.0));
  const auto error = [&](const VecX& u, double* moved) {
    Scenario sc;
    sc.duration_s = 2.0;
    sc.sample_time_s = 0.5;
    sc.initial_state = x0;
    sc.inputs = InputSchedule::Constant(u);
    const SimulationResult nl = Simulate(Bench(), sc);
    const MatX lin = PredictFullState(p, u, nl.t);
    EXPECT_TRUE(Near(lin.col(0), nl.states.col(0), 1e-12));
    *moved = (nl.states.rightCols(1) - x0).cwiseAbs().maxCoeff();
    return (lin - nl.states).cwiseAbs().maxCoeff();
  };
  VecX u(n);
  u << 0.2, 0.2, 0.1, 0.1, -0.2, 0.2;
  double moved = 0.0, moved_half = 0.0;
  const double e = error(u, &moved), e_half = error(0.5 * u, &moved_half);
  EXPECT_GT(moved, 0.02);
  EXPECT_LT(e, 0.05 * moved);
  EXPECT_NEAR(e / e_half, 4.0, 0.3);
}

}  // namespace
}  // namespace rovbench
