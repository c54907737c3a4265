#include "rovbench/analysis/time_response.h"

#include <fmt/format.h>
#include <unsupported/Eigen/MatrixFunctions>

#include "rovbench/common/errors.h"

namespace rovbench {

MatX LinearStateResponse(const StateSpace& ss, const VecX& x0, const VecX& u, const VecX& c, const VecX& t) {
  const auto n = ss.A.rows();
  if (x0.size() != n || u.size() != ss.B.cols() || c.size() != n) {
    throw InputError(
        fmt::format("linear response: sizes x0 {}, u {}, c {} for a model with {} states and {} inputs",
                    x0.size(), u.size(), c.size(), n, ss.B.cols()));
  }
  MatX out(n, t.size());
  if (t.size() == 0) return out;
  MatX aug = MatX::Zero(n + 1, n + 1);
  aug.topLeftCorner(n, n) = ss.A;
  aug.topRightCorner(n, 1) = ss.B * u + c;
  VecX z(n + 1);
  z << x0, 1.0;
  // Uniform grids (the usual case) need one exponential; others one per distinct step.
  double last_h = -1.0;
  MatX phi;
  double now = 0.0;
  for (Eigen::Index k = 0; k < t.size(); ++k) {
    const double h = t(k) - now;
    if (h < 0.0)
      throw InputError(fmt::format("linear response: times must increase (t = {} after {})", t(k), now));
    if (h > 0.0) {
      if (std::abs(h - last_h) > 1e-12 * std::max(1.0, h)) {
        phi = (aug * h).exp();
        last_h = h;
      }
      z = phi * z;
      now = t(k);
    }
    out.col(k) = z.head(n);
  }
  return out;
}

}  // namespace rovbench
