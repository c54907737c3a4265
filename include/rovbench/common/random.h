// Random numbers whose algorithm the project controls, so that a seed gives the same draws with
// any standard library: <random>'s engines are specified bit for bit by the standard, its
// distributions are not (std::normal_distribution differs between libstdc++ and libc++), so the
// draws are made here from the engine's raw 64-bit outputs by inverse CDF.
#pragma once

#include <cstdint>
#include <random>

namespace rovbench {

/// u in (0, 1) from one generator output: (floor(x / 2^12) + 0.5) / 2^52, exact in double, never 0
/// or 1 (with 53 bits, k + 0.5 would round up to 2^53 for the largest k, giving u = 1).
double OpenUnitInterval(std::uint64_t x);

/// The standard normal quantile Phi^-1(p), 0 < p < 1 (Boost.Math: about 1e-16 relative).
/// std::domain_error outside (0, 1).
double NormalQuantile(double p);
/// The standard normal distribution function Phi(x) (Boost.Math, accurate in both tails).
double NormalCdf(double x);

/// Standard normal draws N(0, 1) from std::mt19937_64 seeded with `seed`: one engine output per
/// draw, mapped by NormalQuantile(OpenUnitInterval(.)). Identical everywhere up to the last-ulp
/// rounding of the platform's log and exp inside the quantile.
class NormalGenerator {
 public:
  explicit NormalGenerator(std::uint64_t seed) : engine_(seed) {}
  double operator()() { return NormalQuantile(OpenUnitInterval(engine_())); }

 private:
  std::mt19937_64 engine_;
};

}  // namespace rovbench
