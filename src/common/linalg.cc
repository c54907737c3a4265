#include "rovbench/common/linalg.h"

#include <Eigen/SVD>
#include <algorithm>
#include <limits>

namespace rovbench {

// A is zero-padded to a square [A 0; 0 0], whose pseudoinverse is [A^+ 0; 0 0], so that JacobiSVD
// needs no QR preconditioner (GCC 12 reports a false -Wmaybe-uninitialized inside Eigen 3.4's).
Eigen::MatrixXd PseudoInverse(const Eigen::MatrixXd& a) {
  const Eigen::Index rows = a.rows(), cols = a.cols(), k = std::max(rows, cols);
  Eigen::MatrixXd square = Eigen::MatrixXd::Zero(k, k);
  square.topLeftCorner(rows, cols) = a;
  const Eigen::JacobiSVD<Eigen::MatrixXd, Eigen::NoQRPreconditioner> svd(
      square, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::VectorXd& s = svd.singularValues();
  const double tol = k == 0 ? 0.0 : static_cast<double>(k) * std::numeric_limits<double>::epsilon() * s(0);
  Eigen::VectorXd s_inv = Eigen::VectorXd::Zero(k);
  for (Eigen::Index i = 0; i < k; ++i) {
    if (s(i) > tol) s_inv(i) = 1.0 / s(i);
  }
  return svd.matrixV().topRows(cols) * s_inv.asDiagonal() * svd.matrixU().topRows(rows).transpose();
}

}  // namespace rovbench
