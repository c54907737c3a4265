#include "rovbench/sim/batch_plant.h"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <utility>

#include "batch_failure.h"
#include "batch_kernel.h"
#include "rovbench/common/errors.h"
#include "rovbench/model/thruster.h"

namespace rovbench {

namespace batch_detail {
// Compiled in batch_kernel_{sse2,avx2,avx512}.cc with their instruction sets.
extern template void StepKernel::operator()<xsimd::sse2>(xsimd::sse2, const View*, double, double, int) const;
extern template void StepKernel::operator()<xsimd::avx2>(xsimd::avx2, const View*, double, double, int) const;
extern template void StepKernel::operator()<xsimd::avx512f>(xsimd::avx512f, const View*, double, double,
                                                            int) const;

}  // namespace batch_detail

namespace {

constexpr int kPad = 8;  // the widest vector (AVX-512: 8 doubles)

// Row k of lane b in an array of `rows` rows (the packed layout of batch_kernel.h's View).
std::size_t At(std::size_t rows, std::size_t k, std::size_t b) { return ((b / 8) * rows + k) * 8 + b % 8; }

// The instruction set to run: the best the CPU has of AVX-512, AVX2 and SSE2, or a lower one named by
// ROVBENCH_SIMD (for measuring and testing each path on one machine). Read when a plant is made, so
// that a test may change it between plants and a step never asks the environment.
enum class Isa { Sse2, Avx2, Avx512 };

Isa Chosen() {
  const unsigned best = xsimd::available_architectures().best;
  const Isa top = best >= xsimd::avx512f::version() ? Isa::Avx512
                  : best >= xsimd::avx2::version()  ? Isa::Avx2
                                                    : Isa::Sse2;
  const char* env = std::getenv("ROVBENCH_SIMD");
  if (env == nullptr || *env == '\0') return top;
  const std::string want = env;
  const Isa w = want == "avx512f" ? Isa::Avx512
                : want == "avx2"  ? Isa::Avx2
                : want == "sse2"  ? Isa::Sse2
                                  : top;
  if (want != "avx512f" && want != "avx2" && want != "sse2")
    throw InputError(fmt::format("ROVBENCH_SIMD: '{}': expected avx512f, avx2 or sse2", want));
  if (static_cast<int>(w) > static_cast<int>(top))
    throw InputError(fmt::format("ROVBENCH_SIMD: this CPU does not have {}", want));
  return w;
}

}  // namespace

std::string UnbatchableOption(const Model& model, const Environment& e) {
  if (!model.ideal_thrusters && model.vehicle.thruster_count() > batch_detail::kMaxBatchThrusters)
    return fmt::format("thruster dynamics on more than {} thrusters", batch_detail::kMaxBatchThrusters);
  if (e.tether) return "a tether";
  if (e.current_variation.gauss_markov || !e.current_variation.profile_depth_m.empty())
    return "a time- or depth-varying current";
  if (!e.disturbance.FixedInBody()) return "a disturbance that is not constant in the body frame";
  return "";
}

BatchPlant::BatchPlant(std::vector<Model> models, const std::vector<Environment>& environments)
    : lanes_(static_cast<int>(models.size())), models_(std::move(models)), environments_(environments) {
  if (lanes_ == 0) throw InputError("batched plant: no lanes");
  if (environments_.size() != models_.size()) {
    throw InputError(
        fmt::format("batched plant: {} vehicles but {} environments", models_.size(), environments_.size()));
  }
  thrusters_ = models_[0].vehicle.thruster_count();
  for (int b = 0; b < lanes_; ++b) {
    const Model& m = models_[static_cast<std::size_t>(b)];
    if (m.vehicle.thruster_count() != thrusters_) {
      throw InputError(fmt::format("batched plant: lane {}: {} thrusters, lane 0 has {}", b,
                                   m.vehicle.thruster_count(), thrusters_));
    }
    const std::string why = UnbatchableOption(m, environments_[static_cast<std::size_t>(b)]);
    if (!why.empty()) {
      throw InputError(
          fmt::format("batched plant: lane {}: {} does not batch; run it on the scalar plant", b, why));
    }
  }
  const int P = (lanes_ + kPad - 1) / kPad * kPad;
  d_.padded = P;
  const auto S = static_cast<std::size_t>(P);
  d_.x.assign(12 * S, 0.0);
  d_.tau.assign(6 * S, 0.0);
  for (auto* v : {&d_.m_inv, &d_.m_rb, &d_.m_a, &d_.d_l, &d_.d_q}) v->assign(36 * S, 0.0);
  d_.restoring.assign(4 * S, 0.0);
  d_.current.assign(3 * S, 0.0);
  d_.ok.assign(S, 1.0);
  d_.fail_time.assign(S, 0.0);
  d_.fail_kind.assign(S, 0);
  d_.margin_cos = models_[0].euler_margin_cos;
  if (std::any_of(models_.begin(), models_.end(), [](const Model& m) { return !m.ideal_thrusters; }))
    EnableThrusters();
  isa_ = static_cast<int>(Chosen());
  failure_.assign(static_cast<std::size_t>(lanes_), "");
  for (int b = 0; b < lanes_; ++b) Pack(b);
  for (int b = 0; b < lanes_; ++b) HoldCommands(b, VecX::Zero(thrusters_));
}

// Lane b's parameters into the packed arrays; lanes past the last are copies of it, so that the
// padding computes nothing that could trap.
void BatchPlant::Pack(int lane) {
  const Model& m = models_[static_cast<std::size_t>(lane)];
  const Vehicle& v = m.vehicle;
  const Environment& e = environments_[static_cast<std::size_t>(lane)];
  for (int b = lane; b < (lane == lanes_ - 1 ? d_.padded : lane + 1); ++b) {
    const auto at = static_cast<std::size_t>(b);
    for (int i = 0; i < 6; ++i) {
      for (int j = 0; j < 6; ++j) {
        const std::size_t k = At(36, static_cast<std::size_t>(6 * i + j), at);
        d_.m_inv[k] = m.M_inv(i, j);
        d_.m_rb[k] = m.M_rb(i, j);
        d_.m_a[k] = m.M_a(i, j);
        d_.d_l[k] = v.linear_damping(i, j);
        d_.d_q[k] = v.quadratic_damping(i, j);
      }
    }
    const double W = v.weight_N, B = v.buoyancy_N;
    d_.restoring[At(4, 0, at)] = W - B;
    d_.restoring[At(4, 1, at)] = v.r_g_m.x() * W - v.r_b_m.x() * B;
    d_.restoring[At(4, 2, at)] = v.r_g_m.y() * W - v.r_b_m.y() * B;
    d_.restoring[At(4, 3, at)] = v.r_g_m.z() * W - v.r_b_m.z() * B;
    for (int i = 0; i < 3; ++i) d_.current[At(3, static_cast<std::size_t>(i), at)] = e.current_ned_m_s(i);
    d_.ok[at] = 1.0;
    d_.fail_time[at] = 0.0;
    d_.fail_kind[at] = 0;
    if (d_.dynamic) {
      // Rows that a lane's model does not use hold harmless values (no division by zero).
      const auto n = static_cast<std::size_t>(thrusters_);
      const bool dyn = !m.ideal_thrusters;
      d_.th_dyn[at] = dyn ? 1.0 : 0.0;
      for (std::size_t j = 0; j < n; ++j) {
        const ThrusterModel* tm = dyn && !v.thruster_models.empty() ? &v.thruster_models[j] : nullptr;
        const int kind = tm == nullptr ? 0 : static_cast<int>(tm->kind);
        d_.th_kind[At(n, j, at)] = kind == static_cast<int>(ThrusterModel::Kind::FirstOrder)  ? 1.0
                                   : kind == static_cast<int>(ThrusterModel::Kind::Propeller) ? 2.0
                                                                                              : 0.0;
        const bool first = d_.th_kind[At(n, j, at)] == 1.0, prop = d_.th_kind[At(n, j, at)] == 2.0;
        d_.th_tc[At(n, j, at)] = first ? tm->time_constant_s : 1.0;
        d_.th_rate[At(n, j, at)] =
            first && tm->rate_limit_N_s > 0.0 ? tm->rate_limit_N_s : std::numeric_limits<double>::infinity();
        d_.th_c[At(n, j, at)] = prop ? tm->thrust_coefficient_N_s2 : 1.0;
        d_.th_b[At(n, j, at)] = prop ? PropellerDrag(*tm) : 0.0;
        for (std::size_t i = 0; i < 6; ++i) {
          d_.th_matrix[At(6 * n, n * i + j, at)] =
              v.thruster_matrix(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
        }
      }
      const Disturbance& dist = e.disturbance;
      for (std::size_t i = 0; i < 6; ++i) {
        d_.th_dist[At(6, i, at)] =
            dist.kind == Disturbance::Kind::Constant ? dist.constant(static_cast<Eigen::Index>(i)) : 0.0;
      }
    }
  }
  failure_[static_cast<std::size_t>(lane)].clear();
  HoldCommands(lane, VecX::Zero(thrusters_));
  ResetThrusters(lane);
}

// The thruster-dynamics arrays, once some lane needs them (the lanes are packed after this).
void BatchPlant::EnableThrusters() {
  d_.dynamic = true;
  const auto n = static_cast<std::size_t>(thrusters_), S = static_cast<std::size_t>(d_.padded);
  for (auto* v : {&d_.th_state, &d_.th_kind, &d_.th_steady, &d_.th_tc, &d_.th_rate, &d_.th_c, &d_.th_b})
    v->assign(n * S, 0.0);
  d_.th_dyn.assign(S, 0.0);
  d_.th_matrix.assign(6 * n * S, 0.0);
  d_.th_dist.assign(6 * S, 0.0);
}

// Plant::InitialState's thruster states: each at the steady thrust of 0 V.
void BatchPlant::ResetThrusters(int lane) {
  if (!d_.dynamic) return;
  const Model& m = models_[static_cast<std::size_t>(lane)];
  const auto n = static_cast<std::size_t>(thrusters_);
  for (int b = lane; b < (lane == lanes_ - 1 ? d_.padded : lane + 1); ++b) {
    for (std::size_t j = 0; j < n; ++j) {
      double s0 = 0.0;
      if (!m.ideal_thrusters && !m.vehicle.thruster_models.empty()) {
        const ThrusterModel& tm = m.vehicle.thruster_models[j];
        if (tm.HasState()) s0 = ThrusterStateForThrust(tm, SteadyThrust(tm, m.vehicle.thruster_gain, 0.0));
      }
      d_.th_state[At(n, j, static_cast<std::size_t>(b))] = s0;
    }
  }
}

VecX BatchPlant::ThrusterStates(int lane) const {
  VecX s = VecX::Zero(thrusters_);
  if (!d_.dynamic) return s;
  const auto n = static_cast<std::size_t>(thrusters_);
  for (std::size_t j = 0; j < n; ++j)
    s(static_cast<Eigen::Index>(j)) = d_.th_state[At(n, j, static_cast<std::size_t>(lane))];
  return s;
}

void BatchPlant::Replace(int lane, Model model, const Environment& environment) {
  if (lane < 0 || lane >= lanes_) throw InputError(fmt::format("batched plant: no lane {}", lane));
  if (model.vehicle.thruster_count() != thrusters_) {
    throw InputError(fmt::format("batched plant: lane {}: {} thrusters, the batch has {}", lane,
                                 model.vehicle.thruster_count(), thrusters_));
  }
  const std::string why = UnbatchableOption(model, environment);
  if (!why.empty()) {
    throw InputError(
        fmt::format("batched plant: lane {}: {} does not batch; run it on the scalar plant", lane, why));
  }
  if (!model.ideal_thrusters && !d_.dynamic) {
    throw InputError(fmt::format(
        "batched plant: lane {}: thruster dynamics in a batch built without them; build the batch with "
        "such a lane",
        lane));
  }
  models_[static_cast<std::size_t>(lane)] = std::move(model);
  environments_[static_cast<std::size_t>(lane)] = environment;
  Pack(lane);
}

void BatchPlant::Restart(int lane, const Vec12& x) {
  for (int b = lane; b < (lane == lanes_ - 1 ? d_.padded : lane + 1); ++b) {
    const auto at = static_cast<std::size_t>(b);
    d_.ok[at] = 1.0;
    d_.fail_time[at] = 0.0;
    d_.fail_kind[at] = 0;
  }
  failure_[static_cast<std::size_t>(lane)].clear();
  SetState(lane, x);
}

void BatchPlant::HoldWrench(int lane, const Vec6& thrust_wrench) {
  Vec6 tau = thrust_wrench;
  const Disturbance& dist = environments_[static_cast<std::size_t>(lane)].disturbance;
  if (dist.kind == Disturbance::Kind::Constant) tau += dist.constant;
  for (int b = lane; b < (lane == lanes_ - 1 ? d_.padded : lane + 1); ++b) {
    for (int i = 0; i < 6; ++i)
      d_.tau[At(6, static_cast<std::size_t>(i), static_cast<std::size_t>(b))] = tau(i);
  }
}

void BatchPlant::SetState(int lane, const Vec12& x) {
  for (int b = lane; b < (lane == lanes_ - 1 ? d_.padded : lane + 1); ++b) {
    for (int i = 0; i < 12; ++i)
      d_.x[At(12, static_cast<std::size_t>(i), static_cast<std::size_t>(b))] = x(i);
  }
  ResetThrusters(lane);
}

Vec12 BatchPlant::State(int lane) const {
  Vec12 x;
  for (int i = 0; i < 12; ++i)
    x(i) = d_.x[At(12, static_cast<std::size_t>(i), static_cast<std::size_t>(lane))];
  return x;
}

void BatchPlant::HoldCommands(int lane, const VecX& command_V) {
  const Model& m = models_[static_cast<std::size_t>(lane)];
  if (command_V.size() != thrusters_) {
    throw InputError(fmt::format("batched plant: lane {}: {} commands for {} thrusters", lane,
                                 command_V.size(), thrusters_));
  }
  // The same wrench as Plant::HoldCommands: T F_T sat(u), plus the lane's constant body disturbance.
  // The saturated commands go into a scratch vector sized once: no heap traffic per call.
  Vec6 tau = ThrusterWrench(m, command_V, &saturated_);
  const Disturbance& dist = environments_[static_cast<std::size_t>(lane)].disturbance;
  if (dist.kind == Disturbance::Kind::Constant) tau += dist.constant;
  const bool dyn = d_.dynamic && !m.ideal_thrusters;
  const auto n = static_cast<std::size_t>(thrusters_);
  for (int b = lane; b < (lane == lanes_ - 1 ? d_.padded : lane + 1); ++b) {
    for (int i = 0; i < 6; ++i)
      d_.tau[At(6, static_cast<std::size_t>(i), static_cast<std::size_t>(b))] = tau(i);
    // Thruster dynamics: their target, the steady thrust of the saturated command (Plant's
    // SteadyFromSaturated).
    for (std::size_t j = 0; dyn && j < n; ++j) {
      const auto jj = static_cast<Eigen::Index>(j);
      d_.th_steady[At(n, j, static_cast<std::size_t>(b))] =
          m.vehicle.thruster_models.empty()
              ? m.vehicle.thruster_gain * saturated_(jj)
              : SteadyThrust(m.vehicle.thruster_models[j], m.vehicle.thruster_gain, saturated_(jj));
    }
  }
}

void BatchPlant::Step(double t0, double h, int steps) {
  if (!std::isfinite(h) || h <= 0.0 || steps < 0)
    throw InputError(fmt::format("batched plant: step {} s x {}: must be positive", h, steps));
  batch_detail::View v{static_cast<std::size_t>(d_.padded),
                       d_.x.data(),
                       d_.tau.data(),
                       d_.m_inv.data(),
                       d_.m_rb.data(),
                       d_.m_a.data(),
                       d_.d_l.data(),
                       d_.d_q.data(),
                       d_.restoring.data(),
                       d_.current.data(),
                       d_.ok.data(),
                       d_.fail_time.data(),
                       d_.fail_kind.data(),
                       d_.margin_cos,
                       nullptr};
  batch_detail::ThrusterView tv{};
  if (d_.dynamic) {
    tv = {thrusters_,          d_.th_state.data(),  d_.th_dyn.data(),  d_.th_kind.data(),
          d_.th_steady.data(), d_.th_tc.data(),     d_.th_rate.data(), d_.th_c.data(),
          d_.th_b.data(),      d_.th_matrix.data(), d_.th_dist.data()};
    v.thrusters = &tv;
  }
  switch (static_cast<Isa>(isa_)) {
    case Isa::Avx512:
      batch_detail::StepKernel{}(xsimd::avx512f{}, &v, t0, h, steps);
      break;
    case Isa::Avx2:
      batch_detail::StepKernel{}(xsimd::avx2{}, &v, t0, h, steps);
      break;
    case Isa::Sse2:
      batch_detail::StepKernel{}(xsimd::sse2{}, &v, t0, h, steps);
      break;
  }
  for (int b = 0; b < lanes_; ++b) {
    const auto at = static_cast<std::size_t>(b);
    if (d_.ok[at] == 0.0 && failure_[at].empty()) {
      failure_[at] = sim_detail::LaneFailureText(d_.fail_kind[at], d_.fail_time[at]);
    }
  }
}

std::string BatchPlant::InstructionSet() {
  const Isa i = Chosen();
  return i == Isa::Avx512 ? "avx512f" : i == Isa::Avx2 ? "avx2" : "sse2";
}

int BatchPlant::LaneWidth() {
  const Isa i = Chosen();
  return i == Isa::Avx512 ? 8 : i == Isa::Avx2 ? 4 : 2;
}

}  // namespace rovbench

namespace rovbench::sim_detail {

std::string LaneFailureText(unsigned char kind, double t) {
  if (kind == 2) {
    return fmt::format("Euler kinematics singular at t = {:.6g} s: theta came within {:g} rad of +-90 deg", t,
                       kEulerMarginRad);
  }
  return fmt::format("the state became non-finite at t = {:.6g} s", t);
}

}  // namespace rovbench::sim_detail
