#include "rovbench/sim/tether.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "rovbench/common/errors.h"

namespace rovbench {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kMaxNodes = 10000;

std::string WithUnit(double x, const char* unit) {
  return *unit ? fmt::format("{} {}", x, unit) : fmt::format("{}", x);
}

std::string Prefix(const std::string& source) { return source.empty() ? std::string() : source + ": "; }

[[noreturn]] void Fail(const std::string& source, const char* key, const std::string& rule,
                       const std::string& got) {
  throw InputError(fmt::format("{}tether.{}: must be {}, got {}", Prefix(source), key, rule, got));
}

void Positive(const std::string& source, const char* key, double x, const char* unit) {
  if (!(std::isfinite(x) && x > 0.0)) Fail(source, key, "a positive finite number", WithUnit(x, unit));
}

void NonNegative(const std::string& source, const char* key, double x, const char* unit, double max) {
  if (!(std::isfinite(x) && x >= 0.0 && x <= max)) {
    Fail(source, key,
         std::isfinite(max) ? fmt::format("a finite number in [0, {}]", max) : "a non-negative finite number",
         WithUnit(x, unit));
  }
}

void FiniteVector(const std::string& source, const char* key, const Vec3& v, const char* unit) {
  if (!v.allFinite()) {
    Fail(source, key, "three finite numbers", fmt::format("[{}, {}, {}] {}", v.x(), v.y(), v.z(), unit));
  }
}

// Segment geometry and tension from end a to end b. A segment shorter than 1e-12 l0 has no
// direction; it is slack anyway, so it gets e = 0 and no force.
struct Segment {
  Vec3 e;    // unit vector a -> b
  double T;  // tension [N]
};

inline Segment MakeSegment(const Vec3& pa, const Vec3& va, const Vec3& pb, const Vec3& vb, double l0,
                           double ea, double c_over_l0) {
  const Vec3 d = pb - pa;
  const double len = d.norm();
  if (!(len > 1e-12 * l0)) return {Vec3::Zero(), 0.0};
  const Vec3 e = d / len;
  const double strain = len / l0 - 1.0;
  if (strain <= 0.0) return {e, 0.0};
  // c strain_rate = c (e . (vb - va)) / l0. Clamped at 0: a fast-closing but still stretched segment
  // would otherwise push, which a cable cannot.
  return {e, std::max(0.0, ea * strain + c_over_l0 * e.dot(vb - va))};
}

// The node's tangent: the bisector of its two segments. Where they fold back on each other (or
// have no direction) it falls back to either one, and to none (isotropic added mass, all drag
// normal) when both have zero length.
inline Vec3 Tangent(const Vec3& e_prev, const Vec3& e_next) {
  const Vec3 s = e_prev + e_next;
  const double n = s.norm();
  if (n > 1e-6) return s / n;
  if (e_next.squaredNorm() > 0.5) return e_next;
  return e_prev;  // unit or zero
}

// |R(z)| of classical RK4, R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24.
double Rk4Gain(std::complex<double> z) {
  return std::abs(1.0 + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0))));
}

// The largest h with |R(h lambda')| <= 1 for all 0 <= h' <= h (Re lambda <= 0): a coarse march along
// the ray, then bisection on the first crossing.
double Rk4RayLimit(std::complex<double> lambda) {
  const double mag = std::abs(lambda);
  if (mag == 0.0) return std::numeric_limits<double>::infinity();
  const std::complex<double> dir = lambda / mag;
  constexpr double kTol = 1e-12;  // |R| - 1 rounding near the imaginary axis
  constexpr double kStep = 0.01;  // in |z|; RK4's region reaches |z| ~ 2.8
  double lo = 0.0;
  double hi = 0.0;
  for (double r = kStep; r < 10.0; r += kStep) {
    if (Rk4Gain(r * dir) > 1.0 + kTol) {
      hi = r;
      break;
    }
    lo = r;
  }
  if (hi == 0.0) return 10.0 / mag;
  for (int k = 0; k < 60; ++k) {
    const double mid = 0.5 * (lo + hi);
    (Rk4Gain(mid * dir) > 1.0 + kTol ? hi : lo) = mid;
  }
  return lo / mag;
}

}  // namespace

void ValidateTetherParameters(const TetherParameters& p, const std::string& source) {
  Positive(source, "length_m", p.length_m, "m");
  if (!(std::isfinite(p.diameter_m) && p.diameter_m > 0.0 && p.diameter_m <= 1.0)) {
    Fail(source, "diameter_m", "a finite number in (0, 1]", fmt::format("{} m", p.diameter_m));
  }
  Positive(source, "axial_stiffness_N", p.axial_stiffness_N, "N");
  NonNegative(source, "damping_N_s", p.damping_N_s, "N s", std::numeric_limits<double>::infinity());
  // Morison coefficients of a circular cylinder are O(1) (Cn ~ 1.2, Ca ~ 1, Ct ~ 0.01); 10 catches a
  // unit slip (a percentage) without ruling out a faired or stranded cable.
  NonNegative(source, "normal_drag_coefficient", p.normal_drag_coefficient, "", 10.0);
  NonNegative(source, "tangential_drag_coefficient", p.tangential_drag_coefficient, "", 10.0);
  NonNegative(source, "normal_added_mass_coefficient", p.normal_added_mass_coefficient, "", 10.0);
  if (p.nodes < 2 || p.nodes > kMaxNodes) {
    Fail(source, "nodes", fmt::format("an integer in [2, {}]", kMaxNodes), fmt::format("{}", p.nodes));
  }
  // Fresh water 998, sea water ~1025, dense brine ~1200: 2000 catches a unit slip (g/l, kg/l).
  if (!(std::isfinite(p.water_density_kg_m3) && p.water_density_kg_m3 > 0.0 &&
        p.water_density_kg_m3 <= 2000.0)) {
    Fail(source, "water_density_kg_m3", "a finite number in (0, 2000]",
         fmt::format("{} kg/m^3", p.water_density_kg_m3));
  }
  if (!(std::isfinite(p.gravity_m_s2) && p.gravity_m_s2 > 0.0 && p.gravity_m_s2 <= 100.0)) {
    Fail(source, "gravity_m_s2", "a finite number in (0, 100]", fmt::format("{} m/s^2", p.gravity_m_s2));
  }
  FiniteVector(source, "anchor_ned_m", p.anchor_ned_m, "m");
  FiniteVector(source, "anchor_velocity_ned_m_s", p.anchor_velocity_ned_m_s, "m/s");
  FiniteVector(source, "attachment_body_m", p.attachment_body_m, "m");

  const bool has_density = p.linear_density_kg_m.has_value();
  const bool has_wet = p.wet_weight_N_m.has_value();
  if (has_density == has_wet) {
    throw InputError(
        fmt::format("{}tether: give exactly one of linear_density_kg_m and wet_weight_N_m, got {}",
                    Prefix(source), has_density ? "both" : "neither"));
  }
  if (has_density) {
    Positive(source, "linear_density_kg_m", *p.linear_density_kg_m, "kg/m");
  } else {
    const double w = *p.wet_weight_N_m;
    // mu = w / g + rho A > 0: a cable cannot float more than its own displaced water would lift.
    const double min_w = -p.water_density_kg_m3 * 0.25 * kPi * p.diameter_m * p.diameter_m * p.gravity_m_s2;
    if (!(std::isfinite(w) && w > min_w)) {
      Fail(source, "wet_weight_N_m",
           fmt::format("a finite number above -rho g pi d^2 / 4 = {:.6g} N/m (else the mass per metre is not "
                       "positive)",
                       min_w),
           fmt::format("{} N/m", w));
    }
  }
}

Tether::Tether(const TetherParameters& p, const std::string& source) : p_(p), n_(p.nodes) {
  ValidateTetherParameters(p, source);
  const double area = 0.25 * kPi * p.diameter_m * p.diameter_m;
  const double rho = p.water_density_kg_m3;
  l0_ = p.length_m / (n_ + 1);
  mu_ = p.linear_density_kg_m ? *p.linear_density_kg_m : *p.wet_weight_N_m / p.gravity_m_s2 + rho * area;
  w_ = (mu_ - rho * area) * p.gravity_m_s2;
  m_ = mu_ * l0_;
  ma_ = rho * p.normal_added_mass_coefficient * area * l0_;
  node_weight_ = w_ * l0_;
  drag_normal_ = 0.5 * rho * p.normal_drag_coefficient * p.diameter_m * l0_;
  drag_tangential_ = 0.5 * rho * p.tangential_drag_coefficient * kPi * p.diameter_m * l0_;
  inv_mass_ = 1.0 / m_;
  inv_mass_normal_ = 1.0 / (m_ + ma_);
  ea_ = p.axial_stiffness_N;
  ea_over_l0_ = ea_ / l0_;
  c_over_l0_ = p.damping_N_s / l0_;
}

Vec3 Tether::NodePosition(const double* x, int i) const { return Vec3(x[6 * i], x[6 * i + 1], x[6 * i + 2]); }

Vec3 Tether::NodeVelocity(const double* x, int i) const {
  return Vec3(x[6 * i + 3], x[6 * i + 4], x[6 * i + 5]);
}

void Tether::InitialState(double t, const Vec3& attachment_ned, double* x) const {
  const Vec3 a = AnchorPosition(t);
  const Vec3 chord = attachment_ned - a;
  const double L = p_.length_m;
  auto put = [&](int i, const Vec3& r) {
    for (int k = 0; k < 3; ++k) {
      x[6 * i + k] = r[k];
      x[6 * i + 3 + k] = 0.0;
    }
  };
  if (chord.norm() >= L) {
    for (int i = 0; i < n_; ++i) put(i, a + chord * (static_cast<double>(i + 1) / (n_ + 1)));
    return;
  }
  const Vec3 horizontal(chord.x(), chord.y(), 0.0);
  const double h = horizontal.norm();
  const double dz = chord.z();  // down positive
  if (h <= 1e-6 * L) {
    // Two vertical legs meeting at a fold below the lower end, their lengths adding to L.
    const double z_fold = std::max(a.z(), attachment_ned.z()) + 0.5 * (L - std::abs(dz));
    const double leg0 = z_fold - a.z();
    for (int i = 0; i < n_; ++i) {
      const double s = (i + 1) * l0_;
      Vec3 r = a + horizontal * (s / L);
      r.z() = s <= leg0 ? a.z() + s : z_fold - (s - leg0);
      put(i, r);
    }
    return;
  }
  // Inextensible catenary z(x) = C - a_c cosh(x / a_c + w0) (z down) through both ends with arc
  // length L (Irvine 1981, Ch. 1, in this notation): with beta = h / (2 a_c) the end conditions reduce
  // to sinh(beta) / beta = sqrt(L^2 - dz^2) / h and tanh(mid) = -dz / L, mid = w0 + beta.
  const double ratio = std::sqrt(L * L - dz * dz) / h;  // > 1 because the chord is shorter than L
  auto f = [ratio](double beta) { return std::sinh(beta) / beta - ratio; };
  double lo = 1e-12;
  double hi = 1.0;
  while (f(hi) < 0.0) hi *= 2.0;
  for (int k = 0; k < 200 && hi - lo > 1e-15 * hi; ++k) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) < 0.0 ? lo : hi) = mid;
  }
  const double beta = 0.5 * (lo + hi);
  const double ac = h / (2.0 * beta);
  const double w0 = std::atanh(-dz / L) - beta;
  const Vec3 eh = horizontal / h;
  for (int i = 0; i < n_; ++i) {
    const double s = (i + 1) * l0_;
    const double xi = ac * (std::asinh(s / ac + std::sinh(w0)) - w0);
    const double zi = -ac * (std::cosh(xi / ac + w0) - std::cosh(w0));
    put(i, a + eh * xi + Vec3(0.0, 0.0, zi));
  }
}

double Tether::SegmentTension(double t, const double* x, int segment, const Vec3& attachment_ned,
                              const Vec3& attachment_velocity_ned) const {
  if (segment < 0 || segment > n_) throw std::logic_error("Tether::SegmentTension: segment out of range");
  const Vec3 pa = segment == 0 ? AnchorPosition(t) : NodePosition(x, segment - 1);
  const Vec3 va = segment == 0 ? AnchorVelocity() : NodeVelocity(x, segment - 1);
  const Vec3 pb = segment == n_ ? attachment_ned : NodePosition(x, segment);
  const Vec3 vb = segment == n_ ? attachment_velocity_ned : NodeVelocity(x, segment);
  return MakeSegment(pa, va, pb, vb, l0_, ea_, c_over_l0_).T;
}

void Tether::Derivative(double t, const double* x, double* dxdt, const Vec3& attachment_ned,
                        const Vec3& attachment_velocity_ned, const Vec3* current_ned,
                        Vec3* force_on_vehicle_ned) const {
  // One pass over the segments keeping only the previous one: no scratch storage, so a const
  // Tether can be shared between threads.
  Vec3 p_prev = AnchorPosition(t);
  Vec3 v_prev = AnchorVelocity();
  Vec3 p = NodePosition(x, 0);
  Vec3 v = NodeVelocity(x, 0);
  Segment prev = MakeSegment(p_prev, v_prev, p, v, l0_, ea_, c_over_l0_);
  for (int i = 0; i < n_; ++i) {
    const bool last = i + 1 == n_;
    const Vec3 p_next = last ? attachment_ned : NodePosition(x, i + 1);
    const Vec3 v_next = last ? attachment_velocity_ned : NodeVelocity(x, i + 1);
    const Segment next = MakeSegment(p, v, p_next, v_next, l0_, ea_, c_over_l0_);

    Vec3 force = next.T * next.e - prev.T * prev.e;
    force.z() += node_weight_;
    const Vec3 tangent = Tangent(prev.e, next.e);
    const Vec3 v_rel = current_ned ? Vec3(v - current_ned[i]) : v;
    const double vt = tangent.dot(v_rel);
    const Vec3 vn = v_rel - vt * tangent;
    force -= drag_normal_ * vn.norm() * vn + drag_tangential_ * std::abs(vt) * vt * tangent;
    // (m I + m_a (I - t t^T))^-1 = (I - t t^T) / (m + m_a) + t t^T / m for a unit t; with t = 0 the
    // added mass acts in every direction.
    const double ft = tangent.dot(force);
    const Vec3 accel = (force - ft * tangent) * inv_mass_normal_ + (ft * inv_mass_) * tangent;

    double* d = dxdt + 6 * i;
    d[0] = v.x();
    d[1] = v.y();
    d[2] = v.z();
    d[3] = accel.x();
    d[4] = accel.y();
    d[5] = accel.z();

    prev = next;
    p = p_next;
    v = v_next;
  }
  if (force_on_vehicle_ned) *force_on_vehicle_ned = -prev.T * prev.e;
}

double Tether::StableStep() const {
  // Axial motion of a taut straight chain: m u'' + (c / l0) K u' + (EA / l0) K u = 0 with K the
  // chain's second-difference matrix, whose eigenvalues mu_k lie in (0, 4) for any end conditions
  // (Gershgorin). Damping proportional to the stiffness keeps the modes apart, so each mode has
  // m lambda^2 + mu_k (c / l0) lambda + mu_k (EA / l0) = 0; the step must put h lambda inside RK4's
  // region for every mu_k in (0, 4]. The transverse waves (stiffness T / l0 << EA / l0) and the
  // drag (rate rho Cn d |v| / (mu + m_a / l0) ~ 10..100 1/s) are far slower.
  const double k = ea_over_l0_;
  const double b = c_over_l0_;
  double h = std::numeric_limits<double>::infinity();
  constexpr int kSamples = 64;
  for (int s = 1; s <= kSamples; ++s) {
    const double muk = 4.0 * s / kSamples;
    const std::complex<double> disc = std::sqrt(std::complex<double>(muk * muk * b * b - 4.0 * m_ * muk * k));
    for (const double sign : {-1.0, 1.0}) {
      const std::complex<double> lambda = (-muk * b + sign * disc) / (2.0 * m_);
      h = std::min(h, Rk4RayLimit(lambda));
    }
  }
  return h;
}

double Tether::Energy(double t, const double* x, const Vec3& attachment_ned) const {
  double kinetic = 0.0, elastic = 0.0, potential = 0.0;
  auto strain_energy = [&](const Vec3& pa, const Vec3& pb, Vec3* e) {
    const Vec3 d = pb - pa;
    const double len = d.norm();
    *e = len > 1e-12 * l0_ ? Vec3(d / len) : Vec3::Zero();
    const double strain = len / l0_ - 1.0;
    return strain > 0.0 ? 0.5 * ea_ * strain * strain * l0_ : 0.0;
  };
  Vec3 e_prev;
  elastic += strain_energy(AnchorPosition(t), NodePosition(x, 0), &e_prev);
  for (int i = 0; i < n_; ++i) {
    const Vec3 p = NodePosition(x, i);
    const Vec3 v = NodeVelocity(x, i);
    Vec3 e_next;
    elastic += strain_energy(p, i + 1 == n_ ? attachment_ned : NodePosition(x, i + 1), &e_next);
    const Vec3 tangent = Tangent(e_prev, e_next);
    const Vec3 vn = v - tangent.dot(v) * tangent;
    kinetic += 0.5 * m_ * v.squaredNorm() + 0.5 * ma_ * vn.squaredNorm();
    potential -= node_weight_ * p.z();
    e_prev = e_next;
  }
  return kinetic + elastic + potential;
}

}  // namespace rovbench
