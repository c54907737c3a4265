#include "rovbench/model/vehicle.h"

#include <fmt/format.h>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>

#include "rovbench/common/errors.h"
#include "rovbench/model/dynamics.h"

namespace rovbench {

Mat6X FourThrusterConfiguration(const FourThrusterGeometry& g) {
  const double sb = std::sin(g.beta_rad), cb = std::cos(g.beta_rad);
  Mat6X t(6, 4);
  t << 1, 1, 0, 0,                                                  //
      0, 0, sb, -sb,                                                //
      0, 0, cb, cb,                                                 //
      0, 0, g.delta_m, -g.delta_m,                                  //
      -g.epsilon_m, -g.epsilon_m, g.alpha_m * cb, -g.alpha_m * cb,  //
      g.gamma_m, -g.gamma_m, g.alpha_m * sb, -g.alpha_m * sb;
  return t;
}

Mat6X BenchmarkThrusterConfiguration() {
  const double a = std::numbers::pi / 4.0;  // alpha: inclination of T5, T6
  const double b = std::numbers::pi / 4.0;  // beta: orientation of T1, T2
  const double ca = std::cos(a), sa = std::sin(a), cb = std::cos(b), sb = std::sin(b);
  Mat6X t(6, 6);
  // Eq. 3.8 as the book prints it (rows 5-6 use beta for T5, T6 too; alpha = beta here).
  t << 0, 0, 0, 0, ca, ca,                                                   //
      -cb, cb, 0, 0, sa, -sa,                                                //
      cb, cb, 1, 1, 0, 0,                                                    //
      0.155 * cb, -0.155 * cb, -0.275, 0.275, 0, 0,                          //
      0.3945 * cb, 0.3945 * cb, -0.0355, -0.0355, 0.4305 * cb, 0.4305 * cb,  //
      -0.3945 * sb, 0.3945 * sb, 0, 0, -0.6605 * sb, 0.6605 * sb;
  return t;
}

Vehicle BenchmarkVehicle() {
  Vehicle v;
  v.name = "chin2020_benchmark";
  v.mass_kg = 75.0;
  v.gravity_m_s2 = 9.81;
  v.weight_N = 735.75;
  v.buoyancy_N = 735.75;
  v.inertia_kg_m2 << 2.51, 0, 0, 0, 3.38, 0.01, 0, 0.01, 1.73;
  v.r_g_m = Vec3(0, 0, 0);
  v.r_b_m = Vec3(0, 0, -0.397);
  v.added_mass = Vec6(20.392, 53.435, 126.144, 2.802, 13.703, 5.263).asDiagonal();
  v.linear_damping = Vec6(3.221, 3.291, 5.682, 0, 0, 0).asDiagonal();
  v.quadratic_damping = Vec6(105.3, 139.6, 273.8, 0, 0, 6.079).asDiagonal();
  v.thruster_matrix = BenchmarkThrusterConfiguration();
  v.thruster_gain = 1.0;
  v.command_min_V = VecX::Constant(6, -100.0);
  v.command_max_V = VecX::Constant(6, 100.0);
  return v;
}

Mat6 RigidBodyMass(const Vehicle& v) {
  Mat6 m = Mat6::Zero();
  const Mat3 s = Skew<double>(v.r_g_m);
  m.topLeftCorner<3, 3>() = v.mass_kg * Mat3::Identity();
  m.topRightCorner<3, 3>() = -v.mass_kg * s;
  m.bottomLeftCorner<3, 3>() = v.mass_kg * s;
  m.bottomRightCorner<3, 3>() = v.inertia_kg_m2;
  return m;
}

namespace {

[[noreturn]] void Fail(const std::string& source, const std::string& key, const std::string& why) {
  throw InputError(fmt::format("{}: {}: {}", source, key, why));
}

template <typename Derived>
void RequireFinite(const Eigen::MatrixBase<Derived>& m, const std::string& source, const std::string& key) {
  if (!m.allFinite()) Fail(source, key, "contains a non-finite number");
}

void RequireSymmetric(const Eigen::MatrixXd& m, const std::string& source, const std::string& key) {
  const double scale = std::max(1.0, m.cwiseAbs().maxCoeff());
  if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) {
    Fail(source, key, "must be symmetric");
  }
}

}  // namespace

void ValidateVehicle(const Vehicle& v, const std::string& source) {
  auto finite_pos = [&](double x, const char* key) {
    if (!std::isfinite(x) || x <= 0.0)
      Fail(source, key, fmt::format("must be a positive finite number, got {}", x));
  };
  finite_pos(v.mass_kg, "mass_kg");
  finite_pos(v.gravity_m_s2, "gravity_m_s2");
  finite_pos(v.weight_N, "weight_N");
  finite_pos(v.buoyancy_N, "buoyancy_N");
  finite_pos(v.thruster_gain, "thrusters.gain_N_per_V");
  RequireFinite(v.inertia_kg_m2, source, "inertia_kg_m2");
  RequireFinite(v.r_g_m, source, "center_of_gravity_m");
  RequireFinite(v.r_b_m, source, "center_of_buoyancy_m");
  RequireFinite(v.added_mass, source, "added_mass_si");
  RequireFinite(v.linear_damping, source, "linear_damping_si");
  RequireFinite(v.quadratic_damping, source, "quadratic_damping_si");
  RequireSymmetric(v.inertia_kg_m2, source, "inertia_kg_m2");
  RequireSymmetric(v.added_mass, source, "added_mass_si");

  Eigen::LLT<Mat3> llt_i(v.inertia_kg_m2);
  if (llt_i.info() != Eigen::Success) Fail(source, "inertia_kg_m2", "must be positive definite");

  const Mat6 M = RigidBodyMass(v) + v.added_mass;
  const Eigen::SelfAdjointEigenSolver<Mat6> es(0.5 * (M + M.transpose()));
  if (es.eigenvalues().minCoeff() <= 1e-12 * es.eigenvalues().cwiseAbs().maxCoeff()) {
    Fail(source, "added_mass_si",
         fmt::format("the mass matrix M = M_RB + M_A is not positive definite (smallest eigenvalue {:.6g})",
                     es.eigenvalues().minCoeff()));
  }
  const Eigen::SelfAdjointEigenSolver<Mat6> ed(0.5 * (v.linear_damping + v.linear_damping.transpose()));
  if (ed.eigenvalues().minCoeff() < -1e-12 * std::max(1.0, ed.eigenvalues().cwiseAbs().maxCoeff())) {
    Fail(source, "linear_damping_si", "must be positive semi-definite (it would add energy)");
  }
  if ((v.quadratic_damping.diagonal().array() < 0.0).any()) {
    Fail(source, "quadratic_damping_si", "diagonal entries must be non-negative (they would add energy)");
  }

  const int n = v.thruster_count();
  if (v.thruster_matrix.rows() != 6 || n < 1) {
    Fail(source, "thrusters.configuration_matrix", "must have 6 rows and at least one column");
  }
  RequireFinite(v.thruster_matrix, source, "thrusters.configuration_matrix");
  if (v.command_min_V.size() != n) {
    Fail(source, "thrusters.command_min_V",
         fmt::format("needs {} entries (one per thruster), got {}", n, v.command_min_V.size()));
  }
  if (v.command_max_V.size() != n) {
    Fail(source, "thrusters.command_max_V",
         fmt::format("needs {} entries (one per thruster), got {}", n, v.command_max_V.size()));
  }
  RequireFinite(v.command_min_V, source, "thrusters.command_min_V");
  RequireFinite(v.command_max_V, source, "thrusters.command_max_V");
  for (int i = 0; i < n; ++i) {
    if (v.command_min_V(i) > v.command_max_V(i)) {
      Fail(source, "thrusters.command_min_V",
           fmt::format("thruster {}: lower limit {} exceeds upper limit {}", i + 1, v.command_min_V(i),
                       v.command_max_V(i)));
    }
  }
  if (!v.thruster_models.empty()) {
    if (static_cast<int>(v.thruster_models.size()) != n) {
      Fail(source, "thrusters.dynamics",
           fmt::format("needs {} entries (one per thruster), got {}", n, v.thruster_models.size()));
    }
    for (int i = 0; i < n; ++i)
      ValidateThrusterModel(v.thruster_models[static_cast<std::size_t>(i)], source,
                            fmt::format("thrusters.dynamics[{}]", i + 1));
  }
}

std::vector<std::string> VehicleWarnings(const Vehicle& v, const std::string& source) {
  std::vector<std::string> out;
  const double mg = v.mass_kg * v.gravity_m_s2;
  if (std::abs(v.weight_N - mg) > 1e-3 * mg) {
    out.push_back(
        fmt::format("{}: weight_N = {} N differs from mass_kg * gravity_m_s2 = {} N by {:.3g} %; the "
                    "dynamics use weight_N",
                    source, v.weight_N, mg, 100.0 * (v.weight_N - mg) / mg));
  }
  return out;
}

}  // namespace rovbench
