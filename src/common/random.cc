#include "rovbench/common/random.h"

#include <fmt/format.h>
#include <boost/math/distributions/normal.hpp>
#include <stdexcept>

namespace rovbench {

double OpenUnitInterval(std::uint64_t x) { return (static_cast<double>(x >> 12) + 0.5) * 0x1.0p-52; }

double NormalQuantile(double p) {
  if (!(p > 0.0 && p < 1.0)) {
    throw std::domain_error(fmt::format("NormalQuantile: p = {} is outside (0, 1)", p));
  }
  return boost::math::quantile(boost::math::normal_distribution<double>(), p);
}

double NormalCdf(double x) { return boost::math::cdf(boost::math::normal_distribution<double>(), x); }

}  // namespace rovbench
