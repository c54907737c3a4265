// The batched plant's RK4 kernel (sim/batch_plant.h), written once over xsimd's batch type and
// compiled once per instruction set (batch_kernel_sse2.cc, _avx2.cc, _avx512.cc, each with its own
// -m flags), so that one portable binary picks AVX-512, AVX2 or SSE2 at run time. Private to src/sim.
//
// Why xsimd: Debian's libxsimd-dev gives portable vector types, vector sin/cos and run-time dispatch
// in headers; the right-hand side itself is the scalar one of model/dynamics.cc, entry by entry.
#pragma once

#include <xsimd/xsimd.hpp>

#include <cmath>
#include <cstddef>

namespace rovbench::batch_detail {

// The batch's storage as raw pointers: the kernels see neither Eigen nor the standard containers,
// so that the code compiled with AVX2 or AVX-512 flags holds no inline function that another unit
// also emits (the linker keeps one copy of each, and a vector copy would then run on any CPU).
// tests/sim/check_batch_kernels.sh checks the linked program for that.
// Layout: packs of 8 lanes, each pack's rows contiguous (row k of lane b of an array of K rows at
// ((b / 8) K + k) 8 + b % 8), so that a pack's parameters share cache lines however many lanes there
// are (plain rows of 1024 lanes put each of a pack's 180 matrix entries on its own line).
// Thruster dynamics (model/thruster.h) on the lanes that have them: one state per thruster (the
// thrust F [N] of a first-order thruster, the shaft speed n [rad/s] of a propeller; unused for a
// static one), integrated with the rigid body. Lanes without thruster models keep the held wrench.
inline constexpr int kMaxBatchThrusters = 16;
struct ThrusterView {
  int n;                 // thrusters, <= kMaxBatchThrusters
  double* state;         // n rows
  const double* dyn;     // 1 row: 1 where the lane has thruster models (else its held wrench acts)
  const double* kind;    // n rows: 0 static, 1 first-order, 2 propeller
  const double* steady;  // n rows: F_ss(u) of the held command [N]
  const double* tc;      // n rows: first-order time constant [s]
  const double* rate;    // n rows: first-order rate limit [N/s], +inf for none
  const double* c;       // n rows: propeller thrust coefficient [N s^2/rad^2]
  const double* b;       // n rows: propeller drag b [1/rad]
  const double* matrix;  // 6 n rows: T (thruster configuration), entry (i, j) in row n i + j
  const double* dist;    // 6 rows: constant body disturbance [N, N m]
};

struct View {
  std::size_t padded;        // lanes, a multiple of 8
  double* x;                 // 12 rows: the state
  double* tau;               // 6 x padded: held wrench [N, N m]
  const double* m_inv;       // 36 x padded, row-major per lane
  const double* m_rb;        // 36 x padded
  const double* m_a;         // 36 x padded
  const double* d_l;         // 36 x padded
  const double* d_q;         // 36 x padded
  const double* restoring;   // 4 x padded: W - B, xm, ym, zm
  const double* current;     // 3 x padded: v_c in NED [m/s]
  double* ok;                // padded: 1 while the lane runs
  double* fail_time;         // padded
  unsigned char* fail_kind;  // padded: 1 non-finite, 2 Euler singular
  double margin_cos;
  const ThrusterView* thrusters = nullptr;  // null when no lane has thruster dynamics
};

struct StepKernel {
  template <class Arch>
  void operator()(Arch, const View* d, double t0, double h, int steps) const;
};

// The batched closed loop (sim/batch_closed_loop.h): per controller sample, for every pack of lanes,
// the controller law, the inverse allocation with clipping, the metrics of sim/metrics.h's
// MetricStream, and the RK4 steps to the next sample. Every array has the packed layout of View.
enum LoopLaw : int { kLawPidP = 0, kLawPdGravity = 1, kLawBackstepping = 2 };

// Rows of LoopView::acc, per lane: MetricStream's running sums (batch_closed_loop.cc reads them back).
enum AccRow : int {
  kAccIae = 0,
  kAccIse = 6,
  kAccItae = 12,
  kAccSsSum = 18,
  kAccPast = 24,
  kAccLastOutside = 30,  // sample index, -1 while never outside
  kAccSettle = 36,       // time of the sample after the last one outside
  kAccStep = 42,
  kAccEPrev = 48,
  kAccNormPrev = 54,
  kAccNorm2Prev = 55,
  kAccPosIae = 56,
  kAccPosIse = 57,
  kAccEffortAbs = 58,
  kAccEffortSq = 59,
  kAccPendAbs = 60,
  kAccPendSq = 61,
  kAccSaturated = 62,
  kAccMaxRoll = 63,
  kAccMaxPitch = 64,
  kAccRows = 65
};

struct LoopView {
  View plant;               // the lanes' plant (tau is written here each sample)
  int law;                  // LoopLaw
  int n;                    // thrusters
  const double* gains;      // pid-p: kp, ki, kd, kv, integral bound (5 x 6 rows); pd: kp, kd; bs: k1, k2
  const double* design_m;   // 36 rows: the controller's M (backstepping)
  const double* design_dl;  // 36 rows: its D_L (backstepping)
  const double* design_dq;  // 36 rows: its D_Q (backstepping)
  const double* design_g;   // 4 rows: its W - B, xm, ym, zm (pd-gravity, backstepping)
  const double* pinv;       // 6 n rows: the allocator's inverse, entry (j, i) in row 6 j + i
  const double* amap;       // 6 n rows: the allocator's T F_T, entry (i, j) in row n i + j
  const double* alo;        // n rows: the allocator's limits [V]
  const double* ahi;        // n rows
  const double* pmap;       // 6 n rows: the plant's T F_T
  const double* plo;        // n rows: the plant's limits [V]
  const double* phi;        // n rows
  const double* dist;       // 6 rows: constant body disturbance [N, N m]
  double* integral;         // 6 rows: PID-P's integral of the error
  double* hold;             // 1 row: PID-P's integrator held (1) after an unmet wrench
  double* acc;              // kAccRows rows
  double* u_log;            // n rows: this sample's commands [V], or null (no log)
  double* tau_log;          // 6 rows: the controller's wrench, or null
  double* unmet_log;        // 6 rows: what the allocation did not deliver, or null
};

struct SampleIn {
  long k;            // sample index
  double t;          // t_k [s]
  double t_prev;     // t_k-1 [s] (k > 0)
  double ctrl_dt;    // what the controller is told: 0 at k = 0, else the period [s]
  bool last;         // k = N - 1: no step follows
  bool ss_window;    // t_k >= 0.9 t_end
  double ref[18];    // eta_d, eta_d_dot, eta_d_ddot at t_k
  double target[6];  // eta_d at the last sample
  double h;          // RK4 step [s]
  int substeps;      // RK4 steps to the next sample
};

struct LoopKernel {
  template <class Arch>
  void operator()(Arch, const LoopView* d, const SampleIn* s) const;
};

#ifdef ROVBENCH_BATCH_KERNEL_DEFINITIONS

// M x for a 6x6 matrix (36 rows, entry (i, j) in row 6 i + j) of the pack whose block starts at m.
template <class P>
inline void MatVec6(const double* m, std::size_t o, const P (&x)[6], P (&y)[6]) {
  const double* b = m + (o / 8) * 36 * 8 + o % 8;
  for (int i = 0; i < 6; ++i) {
    P s = P::load_unaligned(b + (6 * i) * 8) * x[0];
    for (int j = 1; j < 6; ++j) s = s + P::load_unaligned(b + (6 * i + j) * 8) * x[j];
    y[i] = s;
  }
}

// C(M, nu) nu of Fossen 2011 Thm. 3.2, as CoriolisForce in dynamics.cc: a = (M nu)_1..3,
// b = (M nu)_4..6; f = [nu2 x a; nu1 x a + nu2 x b].
template <class P>
inline void Coriolis(const double* m, std::size_t o, const P (&nu)[6], P (&f)[6]) {
  P mnu[6];
  MatVec6(m, o, nu, mnu);
  const P *a = mnu, *b = mnu + 3, *n1 = nu, *n2 = nu + 3;
  f[0] = n2[1] * a[2] - n2[2] * a[1];
  f[1] = n2[2] * a[0] - n2[0] * a[2];
  f[2] = n2[0] * a[1] - n2[1] * a[0];
  f[3] = (n1[1] * a[2] - n1[2] * a[1]) + (n2[1] * b[2] - n2[2] * b[1]);
  f[4] = (n1[2] * a[0] - n1[0] * a[2]) + (n2[2] * b[0] - n2[0] * b[2]);
  f[5] = (n1[0] * a[1] - n1[1] * a[0]) + (n2[0] * b[1] - n2[1] * b[0]);
}

// x_dot = f(x) for the pack of lanes at offset o (StateDerivative of dynamics.cc).
template <class P>
inline void Rhs(const View& d, std::size_t o, const P (&x)[12], const P (&tau)[6], P (&xd)[12]) {
  // Row k of an array of `rows` rows, for this pack.
  auto ld = [&](const double* v, std::size_t rows, std::size_t k) -> P {
    return P::load_unaligned(v + ((o / 8) * rows + k) * 8 + o % 8);
  };
  const auto [sf, cf] = xsimd::sincos(x[3]);
  const auto [st, ct] = xsimd::sincos(x[4]);
  const auto [sp, cp] = xsimd::sincos(x[5]);
  // R (Eq. 1.15, erratum 2) and T_theta (Eq. 1.24).
  const P r00 = cp * ct, r01 = -sp * cf + cp * st * sf, r02 = sp * sf + cp * cf * st;
  const P r10 = sp * ct, r11 = cp * cf + sf * st * sp, r12 = -cp * sf + st * sp * cf;
  const P r20 = -st, r21 = ct * sf, r22 = ct * cf;
  const P tt = st / ct;
  const P *v = x + 6, *w = x + 9;
  xd[0] = r00 * v[0] + r01 * v[1] + r02 * v[2];
  xd[1] = r10 * v[0] + r11 * v[1] + r12 * v[2];
  xd[2] = r20 * v[0] + r21 * v[1] + r22 * v[2];
  xd[3] = w[0] + sf * tt * w[1] + cf * tt * w[2];
  xd[4] = cf * w[1] - sf * w[2];
  xd[5] = sf / ct * w[1] + cf / ct * w[2];
  // Restoring g(eta) (Eq. 1.33).
  const P wb = ld(d.restoring, 4, 0), xm = ld(d.restoring, 4, 1), ym = ld(d.restoring, 4, 2),
          zm = ld(d.restoring, 4, 3);
  P f[6];
  f[0] = tau[0] - wb * st;
  f[1] = tau[1] + wb * ct * sf;
  f[2] = tau[2] + wb * ct * cf;
  f[3] = tau[3] - (-ym * ct * cf + zm * ct * sf);
  f[4] = tau[4] - (zm * st + xm * ct * cf);
  f[5] = tau[5] - (-xm * ct * sf - ym * st);
  // The current in the body frame, nu_r = nu - [R' v_c; 0] and nu_c_dot = [-w x R' v_c; 0].
  const P vn = ld(d.current, 3, 0), ve = ld(d.current, 3, 1), vd = ld(d.current, 3, 2);
  const P c0 = r00 * vn + r10 * ve + r20 * vd;
  const P c1 = r01 * vn + r11 * ve + r21 * vd;
  const P c2 = r02 * vn + r12 * ve + r22 * vd;
  const P nu[6] = {v[0], v[1], v[2], w[0], w[1], w[2]};
  const P nur[6] = {v[0] - c0, v[1] - c1, v[2] - c2, w[0], w[1], w[2]};
  const P ncd[6] = {
      -(w[1] * c2 - w[2] * c1), -(w[2] * c0 - w[0] * c2), -(w[0] * c1 - w[1] * c0), P(0.0), P(0.0), P(0.0)};
  P crb[6], ca[6], dl[6], dq[6], man[6];
  Coriolis(d.m_rb, o, nu, crb);
  Coriolis(d.m_a, o, nur, ca);
  MatVec6(d.d_l, o, nur, dl);
  P q[6];
  for (int i = 0; i < 6; ++i) q[i] = xsimd::abs(nur[i]) * nur[i];
  MatVec6(d.d_q, o, q, dq);
  MatVec6(d.m_a, o, ncd, man);
  for (int i = 0; i < 6; ++i) f[i] = f[i] - (crb[i] + ca[i] + (dl[i] + dq[i])) + man[i];
  P nd[6];
  MatVec6(d.m_inv, o, f, nd);
  for (int i = 0; i < 6; ++i) xd[6 + i] = nd[i];
}

// Rare: the lanes of the pack at offset o that stop at time t (running, not good) are recorded, and
// keep their last good state: kind 1 for a non-finite state, 2 for the Euler singularity.
template <class P, class M>
inline void StopLanes(const View& d, std::size_t o, const M& good, const M& finite, double t, M* running) {
  constexpr std::size_t W = P::size;
  if (!xsimd::any(*running && !good)) return;
  alignas(64) double was[W], now[W], fin[W];
  xsimd::select(*running, P(1.0), P(0.0)).store_aligned(was);
  xsimd::select(good, P(1.0), P(0.0)).store_aligned(now);
  xsimd::select(finite, P(1.0), P(0.0)).store_aligned(fin);
  for (std::size_t l = 0; l < W; ++l) {
    if (was[l] != 0.0 && now[l] == 0.0) {
      d.ok[o + l] = 0.0;
      d.fail_time[o + l] = t;
      d.fail_kind[o + l] = fin[l] != 0.0 ? 2 : 1;
    }
  }
  *running = good;
}

// The wrench of the thrusters' states on the lanes with thruster dynamics (the held wrench on the
// others) and the states' rates: Plant::operator()'s general path, thruster by thruster.
template <class P>
inline void ThrusterRhs(const View& d, std::size_t o, const P* s, P (&tau)[6], P* sd) {
  const ThrusterView& t = *d.thrusters;
  const auto n = static_cast<std::size_t>(t.n);
  auto ld = [&](const double* v, std::size_t rows, std::size_t k) -> P {
    return P::load_unaligned(v + ((o / 8) * rows + k) * 8 + o % 8);
  };
  P F[kMaxBatchThrusters];
  for (std::size_t j = 0; j < n; ++j) {
    const P kind = ld(t.kind, n, j), steady = ld(t.steady, n, j), c = ld(t.c, n, j);
    const auto first = kind == P(1.0), prop = kind == P(2.0);
    // ThrustFromState and ThrusterStateRate (model/thruster.cc).
    F[j] = xsimd::select(prop, c * s[j] * xsimd::abs(s[j]), xsimd::select(first, s[j], steady));
    const P rate_limit = ld(t.rate, n, j);
    P lag = (steady - s[j]) / ld(t.tc, n, j);
    lag = xsimd::select(lag < -rate_limit, -rate_limit, xsimd::select(rate_limit < lag, rate_limit, lag));
    const P spin = ld(t.b, n, j) * (steady / c - s[j] * xsimd::abs(s[j]));
    sd[j] = xsimd::select(prop, spin, xsimd::select(first, lag, P(0.0)));
  }
  const auto dyn = ld(t.dyn, 1, 0) != P(0.0);
  for (std::size_t i = 0; i < 6; ++i) {
    P w = ld(t.matrix, 6 * n, n * i) * F[0];
    for (std::size_t j = 1; j < n; ++j) w = w + ld(t.matrix, 6 * n, n * i + j) * F[j];
    tau[i] = xsimd::select(dyn, w + ld(t.dist, 6, i), ld(d.tau, 6, i));
  }
}

// RK4 of the rigid body and the thruster states together, for a batch where some lane has
// thruster dynamics.
template <class P, class M>
inline void Rk4PackThrusters(const View& dv, std::size_t o, P (&x)[12], M& running, double t0, double h,
                             int steps) {
  const View* d = &dv;
  const ThrusterView& t = *d->thrusters;
  const int n = t.n;
  const P h2(0.5 * h), h6(h / 6.0), h3(h / 3.0), hh(h), margin(d->margin_cos);
  double* sb = t.state + (o / 8) * static_cast<std::size_t>(n) * 8 + o % 8;
  P s[kMaxBatchThrusters];
  for (int j = 0; j < n; ++j) s[j] = P::load_unaligned(sb + j * 8);
  for (int k = 0; k < steps && xsimd::any(running); ++k) {
    P k1[12], k2[12], k3[12], k4[12], y[12], tau[6];
    P q1[kMaxBatchThrusters], q2[kMaxBatchThrusters], q3[kMaxBatchThrusters], q4[kMaxBatchThrusters],
        z[kMaxBatchThrusters];
    ThrusterRhs(*d, o, s, tau, q1);
    Rhs(*d, o, x, tau, k1);
    for (int i = 0; i < 12; ++i) y[i] = x[i] + h2 * k1[i];
    for (int j = 0; j < n; ++j) z[j] = s[j] + h2 * q1[j];
    ThrusterRhs(*d, o, z, tau, q2);
    Rhs(*d, o, y, tau, k2);
    for (int i = 0; i < 12; ++i) y[i] = x[i] + h2 * k2[i];
    for (int j = 0; j < n; ++j) z[j] = s[j] + h2 * q2[j];
    ThrusterRhs(*d, o, z, tau, q3);
    Rhs(*d, o, y, tau, k3);
    for (int i = 0; i < 12; ++i) y[i] = x[i] + hh * k3[i];
    for (int j = 0; j < n; ++j) z[j] = s[j] + hh * q3[j];
    ThrusterRhs(*d, o, z, tau, q4);
    Rhs(*d, o, y, tau, k4);
    for (int i = 0; i < 12; ++i) y[i] = x[i] + h6 * k1[i] + h3 * k2[i] + h3 * k3[i] + h6 * k4[i];
    for (int j = 0; j < n; ++j) z[j] = s[j] + h6 * q1[j] + h3 * q2[j] + h3 * q3[j] + h6 * q4[j];
    auto finite = xsimd::isfinite(y[0]);
    for (int i = 1; i < 12; ++i) finite = finite && xsimd::isfinite(y[i]);
    for (int j = 0; j < n; ++j) finite = finite && xsimd::isfinite(z[j]);
    const auto good = running && finite && (xsimd::abs(xsimd::cos(y[4])) >= margin);
    StopLanes<P>(*d, o, good, finite, t0 + static_cast<double>(k + 1) * h, &running);
    for (int i = 0; i < 12; ++i) x[i] = xsimd::select(running, y[i], x[i]);
    for (int j = 0; j < n; ++j) s[j] = xsimd::select(running, z[j], s[j]);
  }
  for (int j = 0; j < n; ++j) s[j].store_unaligned(sb + j * 8);
}

// `steps` RK4 steps of the pack at offset o from t0, for the lanes in `running` (updated as lanes stop).
template <class P, class M>
inline void Rk4Pack(const View& dv, std::size_t o, P (&x)[12], M& running, double t0, double h, int steps) {
  const View* d = &dv;
  const P h2(0.5 * h), h6(h / 6.0), h3(h / 3.0), hh(h), margin(d->margin_cos);
  if (d->thrusters != nullptr) {
    Rk4PackThrusters(*d, o, x, running, t0, h, steps);
    return;
  }
  P tau[6];
  for (int i = 0; i < 6; ++i)
    tau[i] = P::load_unaligned(d->tau + ((o / 8) * 6 + static_cast<std::size_t>(i)) * 8 + o % 8);
  for (int k = 0; k < steps && xsimd::any(running); ++k) {
    P k1[12], k2[12], k3[12], k4[12], y[12];
    Rhs(*d, o, x, tau, k1);
    for (int i = 0; i < 12; ++i) y[i] = x[i] + h2 * k1[i];
    Rhs(*d, o, y, tau, k2);
    for (int i = 0; i < 12; ++i) y[i] = x[i] + h2 * k2[i];
    Rhs(*d, o, y, tau, k3);
    for (int i = 0; i < 12; ++i) y[i] = x[i] + hh * k3[i];
    Rhs(*d, o, y, tau, k4);
    for (int i = 0; i < 12; ++i) y[i] = x[i] + h6 * k1[i] + h3 * k2[i] + h3 * k3[i] + h6 * k4[i];
    // The scalar plant's checks, on the whole pack: finite, and away from the Euler singularity.
    auto finite = xsimd::isfinite(y[0]);
    for (int i = 1; i < 12; ++i) finite = finite && xsimd::isfinite(y[i]);
    const auto good = running && finite && (xsimd::abs(xsimd::cos(y[4])) >= margin);
    StopLanes<P>(*d, o, good, finite, t0 + static_cast<double>(k + 1) * h, &running);
    for (int i = 0; i < 12; ++i) x[i] = xsimd::select(running, y[i], x[i]);
  }
}

template <class Arch>
void StepKernel::operator()(Arch, const View* d, double t0, double h, int steps) const {
  using P = xsimd::batch<double, Arch>;
  constexpr std::size_t W = P::size;
  for (std::size_t o = 0; o < d->padded; o += W) {
    P x[12];
    double* xb = d->x + (o / 8) * 12 * 8 + o % 8;
    for (int i = 0; i < 12; ++i) x[i] = P::load_unaligned(xb + i * 8);
    auto running = P::load_unaligned(d->ok + o) != P(0.0);
    Rk4Pack(*d, o, x, running, t0, h, steps);
    for (int i = 0; i < 12; ++i) x[i].store_unaligned(xb + i * 8);
  }
}

// WrapAngle of common/angles.h, on a pack: the remainder is taken per lane (std::remainder, as the
// scalar code does) only where an angle is outside (-pi, pi], which a controller rarely sees.
// static: internal linkage, so that no other unit shares this code (see View).
template <class P>
static inline P WrapPack(P a) {
  constexpr double kPi = 3.141592653589793238462643383279502884;
  const auto inside = (a > P(-kPi)) && (a <= P(kPi));
  if (xsimd::all(inside)) return a;
  alignas(64) double v[P::size];
  a.store_aligned(v);
  for (std::size_t l = 0; l < P::size; ++l) {
    if (v[l] > -kPi && v[l] <= kPi) continue;
    const double w = std::remainder(v[l], 2.0 * kPi);
    v[l] = w <= -kPi ? w + 2.0 * kPi : w;
  }
  return P::load_aligned(v);
}

template <class Arch>
void LoopKernel::operator()(Arch, const LoopView* lv, const SampleIn* s) const {
  using P = xsimd::batch<double, Arch>;
  constexpr std::size_t W = P::size;
  const View& d = lv->plant;
  const int n = lv->n;
  const auto un = static_cast<std::size_t>(n);
  for (std::size_t o = 0; o < d.padded; o += W) {
    auto running = P::load_unaligned(d.ok + o) != P(0.0);
    if (!xsimd::any(running)) continue;
    const std::size_t pack = o / 8, lane = o % 8;
    auto ld = [&](const double* v, std::size_t rows, std::size_t k) -> P {
      return P::load_unaligned(v + (pack * rows + k) * 8 + lane);
    };
    auto st = [&](double* v, std::size_t rows, std::size_t k, P value) {
      value.store_unaligned(v + (pack * rows + k) * 8 + lane);
    };
    P x[12];
    double* xb = d.x + pack * 12 * 8 + lane;
    for (int i = 0; i < 12; ++i) x[i] = P::load_unaligned(xb + i * 8);
    const P* eta = x;
    const P* nu = x + 6;
    // The pose error e = eta_d - eta, angles wrapped (control/controller.h PoseError).
    P e[6];
    for (int i = 0; i < 6; ++i) e[i] = P(s->ref[i]) - eta[i];
    for (int i = 3; i < 6; ++i) e[i] = WrapPack(e[i]);
    // Named values rather than structured bindings: the lambdas below use them, and clang before 16
    // cannot capture a structured binding (make asan builds with Debian's clang 14).
    const auto phi = xsimd::sincos(eta[3]), theta = xsimd::sincos(eta[4]), psi = xsimd::sincos(eta[5]);
    const P sf = phi.first, cf = phi.second, sth = theta.first, cth = theta.second, sp = psi.first,
            cp = psi.second;
    // R (Eq. 1.15, erratum 2), row-major.
    const P r00 = cp * cth, r01 = -sp * cf + cp * sth * sf, r02 = sp * sf + cp * cf * sth;
    const P r10 = sp * cth, r11 = cp * cf + sf * sth * sp, r12 = -cp * sf + sth * sp * cf;
    const P r20 = -sth, r21 = cth * sf, r22 = cth * cf;
    auto Rv = [&](const P* v, P* out) {
      out[0] = r00 * v[0] + r01 * v[1] + r02 * v[2];
      out[1] = r10 * v[0] + r11 * v[1] + r12 * v[2];
      out[2] = r20 * v[0] + r21 * v[1] + r22 * v[2];
    };
    auto RTv = [&](const P* v, P* out) {
      out[0] = r00 * v[0] + r10 * v[1] + r20 * v[2];
      out[1] = r01 * v[0] + r11 * v[1] + r21 * v[2];
      out[2] = r02 * v[0] + r12 * v[1] + r22 * v[2];
    };
    // eta_dot = J(eta) nu (Eq. 1.25), as control_detail::EarthRates.
    P ed[6];
    Rv(nu, ed);
    {
      const P inv_ct = P(1.0) / cth;
      ed[3] = nu[3] + (sf * nu[4] + cf * nu[5]) * sth * inv_ct;
      ed[4] = cf * nu[4] - sf * nu[5];
      ed[5] = (sf * nu[4] + cf * nu[5]) * inv_ct;
    }
    // g(eta) of the controller's model (Eq. 1.33), where the law needs it.
    auto restoring = [&](P* g) {
      const P wb = ld(lv->design_g, 4, 0), xm = ld(lv->design_g, 4, 1), ym = ld(lv->design_g, 4, 2),
              zm = ld(lv->design_g, 4, 3);
      g[0] = wb * sth;
      g[1] = -(wb * cth * sf);
      g[2] = -(wb * cth * cf);
      g[3] = -ym * cth * cf + zm * cth * sf;
      g[4] = zm * sth + xm * cth * cf;
      g[5] = -xm * cth * sf - ym * sth;
    };
    // J(eta)^T v = [R^T v1; T_theta^T v2] (T_theta of Eq. 1.24).
    auto JTv = [&](const P* v, P* out) {
      RTv(v, out);
      const P tt = sth / cth;
      out[3] = v[3];
      out[4] = sf * tt * v[3] + cf * v[4] + sf / cth * v[5];
      out[5] = cf * tt * v[3] - sf * v[4] + cf / cth * v[5];
    };
    P tau[6];
    if (lv->law == kLawPidP) {
      // control/controllers.h PidPController::Update with the allocation's feedback in `hold`.
      const auto integrate = ld(lv->hold, 1, 0) == P(0.0);
      const P dt(s->ctrl_dt);
      P integ[6];
      for (int i = 0; i < 6; ++i) {
        const P bound = ld(lv->gains, 30, static_cast<std::size_t>(24 + i));
        P v = ld(lv->integral, 6, static_cast<std::size_t>(i));
        P w = v + dt * e[i];
        w = xsimd::select(w < -bound, -bound, xsimd::select(bound < w, bound, w));
        integ[i] = xsimd::select(integrate, w, v);
        st(lv->integral, 6, static_cast<std::size_t>(i), integ[i]);
      }
      P edc[6];
      for (int i = 0; i < 6; ++i) {
        const auto u = static_cast<std::size_t>(i);
        const P rd(s->ref[6 + i]);
        edc[i] = rd + ld(lv->gains, 30, u) * e[i] + ld(lv->gains, 30, 6 + u) * integ[i] -
                 ld(lv->gains, 30, 12 + u) * (ed[i] - rd);
      }
      // nu_c = J^-1 eta_dot_c (T_theta^-1 of Eq. 4.13), as control_detail::BodyRates.
      P nuc[6];
      RTv(edc, nuc);
      nuc[3] = edc[3] - sth * edc[5];
      nuc[4] = cf * edc[4] + cth * sf * edc[5];
      nuc[5] = -sf * edc[4] + cth * cf * edc[5];
      for (int i = 0; i < 6; ++i)
        tau[i] = ld(lv->gains, 30, 18 + static_cast<std::size_t>(i)) * (nuc[i] - nu[i]);
    } else if (lv->law == kLawPdGravity) {
      // PdGravityController::Update: J^T Kp e - J^T Kd J nu + g(eta) (Eq. 4.4, erratum 4).
      P a[6], b[6], ja[6], jb[6], g[6];
      for (int i = 0; i < 6; ++i) {
        a[i] = ld(lv->gains, 12, static_cast<std::size_t>(i)) * e[i];
        b[i] = ld(lv->gains, 12, 6 + static_cast<std::size_t>(i)) * ed[i];
      }
      JTv(a, ja);
      JTv(b, jb);
      restoring(g);
      for (int i = 0; i < 6; ++i) tau[i] = ja[i] - jb[i] + g[i];
    } else {
      // BacksteppingController::Update with alpha_dot in closed form: alpha = J^-1 w,
      // w = eta_d_dot - K1 z1, so alpha_dot = (d/dt J^-1) w + J^-1 w_dot with d/dt R^T = -S(nu2) R^T
      // and the entries of T_theta^-1 differentiated along phi_dot, theta_dot.
      P z1[6], w[6], wd[6], al[6], ad[6];
      for (int i = 0; i < 6; ++i) {
        const auto u = static_cast<std::size_t>(i);
        const P k1 = ld(lv->gains, 12, u);
        const P rd(s->ref[6 + i]);
        z1[i] = -e[i];
        w[i] = rd - k1 * z1[i];
        wd[i] = P(s->ref[12 + i]) - k1 * (ed[i] - rd);
      }
      RTv(w, al);
      al[3] = w[3] - sth * w[5];
      al[4] = cf * w[4] + cth * sf * w[5];
      al[5] = -sf * w[4] + cth * cf * w[5];
      P rtwd[3];
      RTv(wd, rtwd);
      const P p = nu[3], q = nu[4], r = nu[5];
      ad[0] = rtwd[0] - (q * al[2] - r * al[1]);
      ad[1] = rtwd[1] - (r * al[0] - p * al[2]);
      ad[2] = rtwd[2] - (p * al[1] - q * al[0]);
      const P fd = ed[3], td = ed[4];
      ad[3] = wd[3] - sth * wd[5] - cth * td * w[5];
      ad[4] = cf * wd[4] + cth * sf * wd[5] - sf * fd * w[4] + (cth * cf * fd - sth * td * sf) * w[5];
      ad[5] = -sf * wd[4] + cth * cf * wd[5] - cf * fd * w[4] - (sth * td * cf + cth * sf * fd) * w[5];
      P z2[6];
      for (int i = 0; i < 6; ++i) z2[i] = nu[i] - al[i];
      // M alpha_dot + C(nu) alpha + D(nu) alpha + g - J^T z1 - K2 z2; C(nu) of the whole M
      // (Fossen 2011 Thm. 3.2): C alpha = [alpha2 x a; alpha1 x a + alpha2 x b], [a; b] = M nu.
      P mad[6], mnu[6], dla[6], dqa[6], g[6], jz[6], qa[6];
      MatVec6(lv->design_m, o, ad, mad);
      const P nu6[6] = {nu[0], nu[1], nu[2], nu[3], nu[4], nu[5]};
      MatVec6(lv->design_m, o, nu6, mnu);
      MatVec6(lv->design_dl, o, al, dla);
      for (int i = 0; i < 6; ++i) qa[i] = xsimd::abs(nu[i]) * al[i];
      MatVec6(lv->design_dq, o, qa, dqa);
      restoring(g);
      JTv(z1, jz);
      const P *ma = mnu, *mb = mnu + 3, *a1 = al, *a2 = al + 3;
      P c[6];
      c[0] = a2[1] * ma[2] - a2[2] * ma[1];
      c[1] = a2[2] * ma[0] - a2[0] * ma[2];
      c[2] = a2[0] * ma[1] - a2[1] * ma[0];
      c[3] = (a1[1] * ma[2] - a1[2] * ma[1]) + (a2[1] * mb[2] - a2[2] * mb[1]);
      c[4] = (a1[2] * ma[0] - a1[0] * ma[2]) + (a2[2] * mb[0] - a2[0] * mb[2]);
      c[5] = (a1[0] * ma[1] - a1[1] * ma[0]) + (a2[0] * mb[1] - a2[1] * mb[0]);
      for (int i = 0; i < 6; ++i) {
        tau[i] = mad[i] + c[i] + (dla[i] + dqa[i]) + g[i] - jz[i] -
                 ld(lv->gains, 12, 6 + static_cast<std::size_t>(i)) * z2[i];
      }
    }
    // A non-finite wrench never reaches the thrusters: the lane stops here, as the scalar harness's
    // RunError does.
    auto finite = xsimd::isfinite(tau[0]);
    for (int i = 1; i < 6; ++i) finite = finite && xsimd::isfinite(tau[i]);
    if (xsimd::any(running && !finite)) {
      alignas(64) double was[W], fin[W];
      xsimd::select(running, P(1.0), P(0.0)).store_aligned(was);
      xsimd::select(finite, P(1.0), P(0.0)).store_aligned(fin);
      for (std::size_t l = 0; l < W; ++l) {
        if (was[l] != 0.0 && fin[l] == 0.0) {
          d.ok[o + l] = 0.0;
          d.fail_time[o + l] = s->t;
          d.fail_kind[o + l] = 3;
        }
      }
      running = running && finite;
      for (int i = 0; i < 6; ++i) tau[i] = xsimd::select(finite, tau[i], P(0.0));
    }
    // Allocation (control/allocation.h, inverse methods): u = A^+ tau clipped to the limits; the
    // wrench it delivers, what is unmet, and whether a command sits on a limit.
    P usum_abs(0.0), usum_sq(0.0), pw[6];
    auto saturated = P(0.0) != P(0.0);
    P delivered[6];
    for (int i = 0; i < 6; ++i) {
      delivered[i] = P(0.0);
      pw[i] = P(0.0);
    }
    for (std::size_t j = 0; j < un; ++j) {
      P u = ld(lv->pinv, 6 * un, 6 * j) * tau[0];
      for (std::size_t i = 1; i < 6; ++i) u = u + ld(lv->pinv, 6 * un, 6 * j + i) * tau[i];
      const P lo = ld(lv->alo, un, j), hi = ld(lv->ahi, un, j);
      u = xsimd::select(u < lo, lo, xsimd::select(hi < u, hi, u));
      saturated = saturated || (u - lo <= P(1e-12)) || (hi - u <= P(1e-12));
      if (lv->u_log != nullptr) st(lv->u_log, un, j, u);
      usum_abs = usum_abs + xsimd::abs(u);
      usum_sq = usum_sq + u * u;
      const P plo = ld(lv->plo, un, j), phi = ld(lv->phi, un, j);
      const P up = xsimd::select(u < plo, plo, xsimd::select(phi < u, phi, u));
      for (std::size_t i = 0; i < 6; ++i) {
        delivered[i] = delivered[i] + ld(lv->amap, 6 * un, un * i + j) * u;
        pw[i] = pw[i] + ld(lv->pmap, 6 * un, un * i + j) * up;
      }
    }
    if (lv->tau_log != nullptr) {
      for (int i = 0; i < 6; ++i) {
        st(lv->tau_log, 6, static_cast<std::size_t>(i), tau[i]);
        st(lv->unmet_log, 6, static_cast<std::size_t>(i), tau[i] - delivered[i]);
      }
    }
    if (lv->law == kLawPidP) {
      // OnAllocation: the integrator stops while the limits leave a wrench unmet.
      P un2(0.0);
      for (int i = 0; i < 6; ++i) {
        const P m = tau[i] - delivered[i];
        un2 = un2 + m * m;
      }
      st(lv->hold, 1, 0, xsimd::select(un2 > P(1e-18), P(1.0), P(0.0)));
    }
    // The metrics of sample k (MetricStream::Add).
    {
      double* acc = lv->acc;
      P ef[6];
      for (int i = 0; i < 6; ++i) ef[i] = P(s->target[i]) - eta[i];
      for (int i = 3; i < 6; ++i) ef[i] = WrapPack(ef[i]);
      if (s->k == 0) {
        for (int i = 0; i < 6; ++i) st(acc, kAccRows, kAccStep + static_cast<std::size_t>(i), ef[i]);
      }
      const P norm2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
      const P norm = xsimd::sqrt(norm2);
      const P tk(s->t);
      if (s->k > 0) {
        const P t0(s->t_prev), dt(s->t - s->t_prev), half(0.5);
        for (int i = 0; i < 6; ++i) {
          const auto u = static_cast<std::size_t>(i);
          const P ep = ld(acc, kAccRows, kAccEPrev + u);
          st(acc, kAccRows, kAccIae + u,
             ld(acc, kAccRows, kAccIae + u) + half * (xsimd::abs(ep) + xsimd::abs(e[i])) * dt);
          st(acc, kAccRows, kAccIse + u,
             ld(acc, kAccRows, kAccIse + u) + half * (ep * ep + e[i] * e[i]) * dt);
          st(acc, kAccRows, kAccItae + u,
             ld(acc, kAccRows, kAccItae + u) + half * (t0 * xsimd::abs(ep) + tk * xsimd::abs(e[i])) * dt);
        }
        st(acc, kAccRows, kAccPosIae,
           ld(acc, kAccRows, kAccPosIae) + half * (ld(acc, kAccRows, kAccNormPrev) + norm) * dt);
        st(acc, kAccRows, kAccPosIse,
           ld(acc, kAccRows, kAccPosIse) + half * (ld(acc, kAccRows, kAccNorm2Prev) + norm2) * dt);
        st(acc, kAccRows, kAccEffortAbs,
           ld(acc, kAccRows, kAccEffortAbs) + ld(acc, kAccRows, kAccPendAbs) * dt);
        st(acc, kAccRows, kAccEffortSq, ld(acc, kAccRows, kAccEffortSq) + ld(acc, kAccRows, kAccPendSq) * dt);
      }
      const P kprev(static_cast<double>(s->k - 1)), kk(static_cast<double>(s->k));
      for (int i = 0; i < 6; ++i) {
        const auto u = static_cast<std::size_t>(i);
        if (s->ss_window) st(acc, kAccRows, kAccSsSum + u, ld(acc, kAccRows, kAccSsSum + u) + e[i]);
        const P step = ld(acc, kAccRows, kAccStep + u);
        const P past = ld(acc, kAccRows, kAccPast + u);
        const P cand = -ef[i] * xsimd::select(step > P(0.0), P(1.0), P(-1.0));
        st(acc, kAccRows, kAccPast + u, xsimd::select(past < cand, cand, past));
        const P last = ld(acc, kAccRows, kAccLastOutside + u);
        st(acc, kAccRows, kAccSettle + u,
           xsimd::select(last == kprev, tk, ld(acc, kAccRows, kAccSettle + u)));
        const auto outside = xsimd::abs(ef[i]) > P(0.02) * xsimd::abs(step);
        st(acc, kAccRows, kAccLastOutside + u, xsimd::select(outside, kk, last));
        st(acc, kAccRows, kAccEPrev + u, e[i]);
      }
      st(acc, kAccRows, kAccPendAbs, usum_abs);
      st(acc, kAccRows, kAccPendSq, usum_sq);
      st(acc, kAccRows, kAccSaturated,
         ld(acc, kAccRows, kAccSaturated) + xsimd::select(saturated, P(1.0), P(0.0)));
      const P roll = xsimd::abs(eta[3]), pitch = xsimd::abs(eta[4]);
      const P mr = ld(acc, kAccRows, kAccMaxRoll), mp = ld(acc, kAccRows, kAccMaxPitch);
      st(acc, kAccRows, kAccMaxRoll, xsimd::select(mr < roll, roll, mr));
      st(acc, kAccRows, kAccMaxPitch, xsimd::select(mp < pitch, pitch, mp));
      st(acc, kAccRows, kAccNormPrev, norm);
      st(acc, kAccRows, kAccNorm2Prev, norm2);
    }
    // Zero-order hold: the plant's own saturation and map, plus the disturbance, over [t_k, t_k+1).
    double* tau_out = d.tau;
    for (int i = 0; i < 6; ++i) {
      const auto u = static_cast<std::size_t>(i);
      st(tau_out, 6, u, pw[i] + ld(lv->dist, 6, u));
    }
    if (!s->last) {
      Rk4Pack(d, o, x, running, s->t, s->h, s->substeps);
      for (int i = 0; i < 12; ++i) x[i].store_unaligned(xb + i * 8);
    }
  }
}

#endif  // ROVBENCH_BATCH_KERNEL_DEFINITIONS

}  // namespace rovbench::batch_detail
