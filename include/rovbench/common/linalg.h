// Linear algebra that Eigen leaves to the caller: the one pseudoinverse of the project.
#pragma once

#include <Eigen/Core>

namespace rovbench {

/// Moore-Penrose pseudoinverse A^+ (cols x rows) by SVD. Singular values below MATLAB's pinv
/// tolerance max(rows, cols) * eps * sigma_max count as zero: they come from exactly dependent
/// columns (duplicated or coplanar thrusters) whose rounding would otherwise blow up into huge
/// commands.
Eigen::MatrixXd PseudoInverse(const Eigen::MatrixXd& a);

}  // namespace rovbench
