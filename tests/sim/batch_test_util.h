// What the batched plant's and closed loop's tests share: a random vehicle, and a fixture that runs
// a test once per instruction set the CPU has.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <string>

#include "rovbench/common/errors.h"
#include "rovbench/model/vehicle.h"
#include "rovbench/sim/batch_plant.h"

namespace rovbench::test {

// The benchmark ROV with what the book's vehicle lacks: a centre of gravity off the origin, a full
// symmetric added-mass matrix, weight and buoyancy that differ, and perturbed damping.
inline Vehicle RandomVehicle(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vehicle v = BenchmarkVehicle();
  v.r_g_m = Vec3(0.02 * u(rng), 0.02 * u(rng), 0.02 + 0.02 * u(rng));
  v.r_b_m = Vec3(0.02 * u(rng), 0.02 * u(rng), -0.3 + 0.05 * u(rng));
  v.weight_N *= 1.0 + 0.02 * u(rng);
  Mat6 a = v.added_mass;
  for (int i = 0; i < 6; ++i) {
    a(i, i) *= 1.0 + 0.3 * u(rng);
    for (int j = i + 1; j < 6; ++j)
      a(i, j) = a(j, i) = 0.05 * std::sqrt(a(i, i) * std::abs(v.added_mass(j, j))) * u(rng);
  }
  v.added_mass = a;
  for (int i = 0; i < 6; ++i) {
    v.linear_damping(i, i) *= 1.0 + 0.3 * u(rng);
    v.quadratic_damping(i, i) *= 1.0 + 0.3 * u(rng);
  }
  return v;
}

// Every instruction set this CPU has, each run by naming it in ROVBENCH_SIMD; the plant's own
// detection decides what the CPU has (it also asks whether the OS saves the wider registers).
class BatchIsaTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    setenv("ROVBENCH_SIMD", GetParam().c_str(), 1);
    try {
      BatchPlant::InstructionSet();
    } catch (const InputError&) {
      unsetenv("ROVBENCH_SIMD");
      GTEST_SKIP() << "this CPU has no " << GetParam();
    }
  }
  void TearDown() override { unsetenv("ROVBENCH_SIMD"); }
};

}  // namespace rovbench::test
