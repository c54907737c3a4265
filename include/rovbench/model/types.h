// Fixed-size types shared by the model, the simulator and the analysis code.
//
// Conventions (SNAME, book Table 1.1; Fossen 2011 Ch. 2):
//   eta = [x y z phi theta psi]  earth-fixed (NED) position [m] and Euler angles zyx [rad]
//   nu  = [u v w p q r]          body-fixed linear [m/s] and angular [rad/s] velocity
//   x   = [eta; nu]              the 12-element state of the full model
#pragma once

#include <Eigen/Core>

namespace rovbench {

template <typename S>
using Vec3T = Eigen::Matrix<S, 3, 1>;
template <typename S>
using Vec6T = Eigen::Matrix<S, 6, 1>;
template <typename S>
using Vec12T = Eigen::Matrix<S, 12, 1>;
template <typename S>
using Mat3T = Eigen::Matrix<S, 3, 3>;
template <typename S>
using Mat6T = Eigen::Matrix<S, 6, 6>;

using Vec3 = Vec3T<double>;
using Vec6 = Vec6T<double>;
using Vec12 = Vec12T<double>;
using Mat3 = Mat3T<double>;
using Mat6 = Mat6T<double>;
using Mat6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;

/// Names of the 12 states in order, as used in CSV headers and operating points.
inline constexpr const char* kStateNames[12] = {"x", "y", "z", "phi", "theta", "psi",
                                                "u", "v", "w", "p",   "q",     "r"};
/// The pose eta (the first six states) and the velocity nu (the last six), by name.
inline constexpr const char* const* kPoseNames = kStateNames;
inline constexpr const char* const* kVelocityNames = kStateNames + 6;
/// The six degrees of freedom in the order of eta and nu (SNAME, book Table 1.1).
inline constexpr const char* kDofNames[6] = {"surge", "sway", "heave", "roll", "pitch", "yaw"};

}  // namespace rovbench
