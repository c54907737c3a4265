// The batched plant's RK4 kernel (sim/batch_plant.h), written once over xsimd's batch type and
// compiled once per instruction set (batch_kernel_sse2.cc, _avx2.cc, _avx512.cc, each with its own
// -m flags), so that one portable binary picks AVX-512, AVX2 or SSE2 at run time. Private to src/sim.
//
// Why xsimd: Debian's libxsimd-dev gives portable vector types, vector sin/cos and run-time dispatch
// in headers; the right-hand side itself is the scalar one of model/dynamics.cc, entry by entry.
#pragma once

#include <xsimd/xsimd.hpp>

#include <cstddef>

namespace rovbench::batch_detail {

// The batch's storage as raw pointers: the kernels see neither Eigen nor the standard containers,
// so that the code compiled with AVX2 or AVX-512 flags holds no inline function that another unit
// also emits (the linker keeps one copy of each, and a vector copy would then run on any CPU).
// tests/sim/check_batch_kernels.sh checks the linked program for that.
// Layout: packs of 8 lanes, each pack's rows contiguous (row k of lane b of an array of K rows at
// ((b / 8) K + k) 8 + b % 8), so that a pack's parameters share cache lines however many lanes there
// are (plain rows of 1024 lanes put each of a pack's 180 matrix entries on its own line).
struct View {
  std::size_t padded;        // lanes, a multiple of 8
  double* x;                 // 12 rows: the state
  const double* tau;         // 6 x padded: held wrench [N, N m]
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
};

struct StepKernel {
  template <class Arch>
  void operator()(Arch, const View* d, double t0, double h, int steps) const;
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
inline void Rhs(const View& d, std::size_t o, const P (&x)[12], P (&xd)[12]) {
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
  f[0] = ld(d.tau, 6, 0) - wb * st;
  f[1] = ld(d.tau, 6, 1) + wb * ct * sf;
  f[2] = ld(d.tau, 6, 2) + wb * ct * cf;
  f[3] = ld(d.tau, 6, 3) - (-ym * ct * cf + zm * ct * sf);
  f[4] = ld(d.tau, 6, 4) - (zm * st + xm * ct * cf);
  f[5] = ld(d.tau, 6, 5) - (-xm * ct * sf - ym * st);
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

template <class Arch>
void StepKernel::operator()(Arch, const View* d, double t0, double h, int steps) const {
  using P = xsimd::batch<double, Arch>;
  constexpr std::size_t W = P::size;
  const std::size_t s = d->padded;
  const P h2(0.5 * h), h6(h / 6.0), h3(h / 3.0), hh(h), margin(d->margin_cos);
  for (std::size_t o = 0; o < s; o += W) {
    P x[12];
    double* xb = d->x + (o / 8) * 12 * 8 + o % 8;
    for (int i = 0; i < 12; ++i) x[i] = P::load_unaligned(xb + i * 8);
    auto running = P::load_unaligned(d->ok + o) != P(0.0);
    for (int k = 0; k < steps && xsimd::any(running); ++k) {
      P k1[12], k2[12], k3[12], k4[12], y[12];
      Rhs(*d, o, x, k1);
      for (int i = 0; i < 12; ++i) y[i] = x[i] + h2 * k1[i];
      Rhs(*d, o, y, k2);
      for (int i = 0; i < 12; ++i) y[i] = x[i] + h2 * k2[i];
      Rhs(*d, o, y, k3);
      for (int i = 0; i < 12; ++i) y[i] = x[i] + hh * k3[i];
      Rhs(*d, o, y, k4);
      for (int i = 0; i < 12; ++i) y[i] = x[i] + h6 * k1[i] + h3 * k2[i] + h3 * k3[i] + h6 * k4[i];
      // The scalar plant's checks, on the whole pack: finite, and away from the Euler singularity.
      auto finite = xsimd::isfinite(y[0]);
      for (int i = 1; i < 12; ++i) finite = finite && xsimd::isfinite(y[i]);
      const auto good = running && finite && (xsimd::abs(xsimd::cos(y[4])) >= margin);
      if (xsimd::any(running && !good)) {
        // Rare: record the lanes that stop here; they keep their last good state.
        alignas(64) double was[W], now[W], fin[W];
        xsimd::select(running, P(1.0), P(0.0)).store_aligned(was);
        xsimd::select(good, P(1.0), P(0.0)).store_aligned(now);
        xsimd::select(finite, P(1.0), P(0.0)).store_aligned(fin);
        for (std::size_t l = 0; l < W; ++l) {
          if (was[l] != 0.0 && now[l] == 0.0) {
            d->ok[o + l] = 0.0;
            d->fail_time[o + l] = t0 + static_cast<double>(k + 1) * h;
            d->fail_kind[o + l] = fin[l] != 0.0 ? 2 : 1;
          }
        }
        running = good;
      }
      for (int i = 0; i < 12; ++i) x[i] = xsimd::select(running, y[i], x[i]);
    }
    for (int i = 0; i < 12; ++i) x[i].store_unaligned(xb + i * 8);
  }
}

#endif  // ROVBENCH_BATCH_KERNEL_DEFINITIONS

}  // namespace rovbench::batch_detail
