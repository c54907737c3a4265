// How a full 12-state maps onto a reduced model's states, and which full states a reduced model
// can be given.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "rovbench/model/reduced_models.h"
#include "test_util.h"

namespace rovbench {
namespace {

using test::ErrorOf;

const Model& Bench() {
  static const Model m = MakeModel(BenchmarkVehicle());
  return m;
}

TEST(FullStateIndex, NamesTheFullRowOfEveryReducedState) {
  const std::vector<int> vertical = FullStateIndex(MakeReducedModel(Bench(), Plane::Vertical));
  EXPECT_EQ(vertical, (std::vector<int>{0, 2, 4, 6, 8, 10}));  // x z theta u w q
  const std::vector<int> horizontal = FullStateIndex(MakeReducedModel(Bench(), Plane::Horizontal));
  EXPECT_EQ(horizontal, (std::vector<int>{0, 1, 5, 6, 7, 11}));  // x y psi u v r
  for (const Plane plane : {Plane::StationKeeping, Plane::Horizontal, Plane::Vertical}) {
    const ReducedModel rm = MakeReducedModel(Bench(), plane);
    const std::vector<int> index = FullStateIndex(rm);
    ASSERT_EQ(index.size(), rm.state_names.size());
    const Vec12 x = test::RandomState();
    const VecX xr = RestrictState(rm, x);
    for (std::size_t i = 0; i < index.size(); ++i) {
      EXPECT_EQ(rm.state_names[i], kStateNames[index[i]]) << rm.name;
      EXPECT_EQ(xr(static_cast<Eigen::Index>(i)), x(index[i])) << rm.name;
    }
  }
}

TEST(RequireReducedStates, AcceptsTheKeptStatesAndNamesTheFirstOther) {
  const ReducedModel rm = MakeReducedModel(Bench(), Plane::Vertical);
  RequireReducedStates(rm, {}, "--operating-point");
  RequireReducedStates(rm, {"u", "w", "theta", "q", "x", "z"}, "--operating-point");
  EXPECT_EQ(ErrorOf([&] {
              RequireReducedStates(rm, {"v", "u", "r"}, "--operating-point");
            }),
            "--operating-point: 'r' is not a state of the vertical model (x, z, theta, u, w, q)");
  const ReducedModel sk = MakeReducedModel(Bench(), Plane::StationKeeping);
  EXPECT_EQ(ErrorOf([&] { RequireReducedStates(sk, {"phi"}, "op"); }),
            "op: 'phi' is not a state of the station-keeping model (x, y, z, psi, u, v, w, r)");
}

}  // namespace
}  // namespace rovbench
