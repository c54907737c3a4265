#include "rovbench/study/uncertainty.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "rovbench/common/errors.h"
#include "rovbench/common/random.h"

namespace rovbench {

namespace {

using Target = ResolvedParameter::Target;

constexpr const char* kGroups[3] = {"added_mass", "linear_damping", "quadratic_damping"};
constexpr double kInf = std::numeric_limits<double>::infinity();

// Canonical slots: the order in which parameters are drawn and reported.
//   0..5 added mass, 6..11 linear damping, 12..17 quadratic damping, 18 current speed,
//   19 current direction, 20..31 initial state, 32 thruster time constant, 33 tether length,
//   34 the Gauss-Markov current speed's time constant. New slots go at the end, so that a
//   description without them draws what it always drew.
constexpr int kCurrentSpeedSlot = 18;
constexpr int kCurrentDirectionSlot = 19;
constexpr int kInitialStateSlot = 20;
constexpr int kThrusterTimeConstantSlot = 32;
constexpr int kTetherLengthSlot = 33;
constexpr int kCurrentTimeConstantSlot = 34;
constexpr int kSlotCount = 35;

std::string SlotName(int slot) {
  if (slot < kCurrentSpeedSlot) return fmt::format("{}.{}", kGroups[slot / 6], kVelocityNames[slot % 6]);
  if (slot == kCurrentSpeedSlot) return "current.speed_m_s";
  if (slot == kCurrentDirectionSlot) return "current.direction_rad";
  if (slot == kThrusterTimeConstantSlot) return "thrusters.time_constant_s";
  if (slot == kTetherLengthSlot) return "tether.length_m";
  if (slot == kCurrentTimeConstantSlot) return "current.time_constant_s";
  return fmt::format("initial_state.{}", kStateNames[slot - kInitialStateSlot]);
}

std::string SlotUnit(int slot) {
  if (slot < kCurrentSpeedSlot) {
    const bool linear = slot % 6 < 3;
    switch (slot / 6) {
      case 0:
        return linear ? "kg" : "kg m^2";
      case 1:
        return linear ? "N s/m" : "N m s/rad";
      default:
        return linear ? "N s^2/m^2" : "N m s^2/rad^2";
    }
  }
  if (slot == kCurrentSpeedSlot) return "m/s";
  if (slot == kCurrentDirectionSlot) return "rad";
  if (slot == kThrusterTimeConstantSlot || slot == kCurrentTimeConstantSlot) return "s";
  if (slot == kTetherLengthSlot) return "m";
  static constexpr const char* kStateUnits[12] = {"m",   "m",   "m",   "rad",   "rad",   "rad",
                                                  "m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s"};
  return kStateUnits[slot - kInitialStateSlot];
}

bool SlotIsAngle(int slot) {
  const int state = slot - kInitialStateSlot;
  return slot == kCurrentDirectionSlot || (state >= 3 && state <= 5);
}

// -1 for a name that is neither a slot nor a group; groups are -2 - group.
int ParseName(const std::string& name) {
  for (int g = 0; g < 3; ++g) {
    if (name == kGroups[g]) return -2 - g;
  }
  for (int slot = 0; slot < kSlotCount; ++slot) {
    if (name == SlotName(slot)) return slot;
  }
  return -1;
}

[[noreturn]] void Fail(const UncertainParameter& p, const std::string& why) {
  throw InputError(p.where.empty() ? fmt::format("{}: {}", p.name, why)
                                   : fmt::format("{}: {}: {}", p.where, p.name, why));
}

void CheckDistribution(const UncertainParameter& p) {
  const Distribution& d = p.distribution;
  if (!std::isfinite(d.spread) || d.spread < 0.0) {
    Fail(p, fmt::format("the spread must be a finite number >= 0, got {}", d.spread));
  }
  if (d.kind == DistributionKind::TruncatedNormal &&
      !(std::isfinite(d.truncate_sigmas) && d.truncate_sigmas > 0.0 && d.truncate_sigmas <= 10.0)) {
    Fail(p, fmt::format("truncate_sigmas must be in (0, 10], got {}", d.truncate_sigmas));
  }
  if (d.centre && !std::isfinite(*d.centre)) Fail(p, "the centre must be a finite number");
}

double Nominal(int slot, const Vehicle& v, const ClosedLoopScenario& sc) {
  if (slot < 6) return v.added_mass(slot, slot);
  if (slot < 12) return v.linear_damping(slot - 6, slot - 6);
  if (slot < 18) return v.quadratic_damping(slot - 12, slot - 12);
  const Vec3& c = sc.environment.current_ned_m_s;
  const CurrentVariation& cv = sc.environment.current_variation;
  // A Gauss-Markov current's speed and direction are its processes' means.
  if (slot == kCurrentSpeedSlot) return cv.gauss_markov ? cv.speed.mean : std::hypot(c(0), c(1));
  if (slot == kCurrentDirectionSlot) return cv.gauss_markov ? cv.direction.mean : std::atan2(c(1), c(0));
  if (slot == kThrusterTimeConstantSlot) {
    // The first thruster with a lag; the draw scales every thruster's lag by the same factor.
    for (const ThrusterModel& m : v.thruster_models) {
      if (m.HasState()) return m.time_constant_s;
    }
    return 0.0;
  }
  if (slot == kTetherLengthSlot) return sc.environment.tether ? sc.environment.tether->length_m : 0.0;
  if (slot == kCurrentTimeConstantSlot) return cv.gauss_markov ? cv.speed.time_constant_s : 0.0;
  return sc.initial_state(slot - kInitialStateSlot);
}

Target SlotTarget(int slot) {
  if (slot < 6) return Target::AddedMass;
  if (slot < 12) return Target::LinearDamping;
  if (slot < 18) return Target::QuadraticDamping;
  if (slot == kCurrentSpeedSlot) return Target::CurrentSpeed;
  if (slot == kCurrentDirectionSlot) return Target::CurrentDirection;
  if (slot == kThrusterTimeConstantSlot) return Target::ThrusterTimeConstant;
  if (slot == kTetherLengthSlot) return Target::TetherLength;
  if (slot == kCurrentTimeConstantSlot) return Target::CurrentTimeConstant;
  return Target::InitialState;
}

// The value at unit draw d.
double ValueAt(const ResolvedParameter& p, double d) {
  const Distribution& dist = p.distribution;
  return dist.spread_kind == SpreadKind::Absolute ? p.centre + dist.spread * d
                                                  : p.centre * (1.0 + dist.spread * d);
}

}  // namespace

UncertaintySpec DefaultUncertainty() {
  UncertaintySpec s;
  for (const char* g : kGroups) {
    Distribution d;
    d.kind = DistributionKind::Uniform;
    d.spread_kind = SpreadKind::Relative;
    d.spread = 0.3;
    s.parameters.push_back({g, d, ""});
  }
  return s;
}

std::vector<std::string> UncertaintyParameterNames() {
  std::vector<std::string> out(std::begin(kGroups), std::end(kGroups));
  for (int slot = 0; slot < kSlotCount; ++slot) out.push_back(SlotName(slot));
  return out;
}

std::vector<ResolvedParameter> ResolveUncertainty(const UncertaintySpec& spec, const Vehicle& vehicle,
                                                  const ClosedLoopScenario& scenario) {
  std::array<const UncertainParameter*, kSlotCount> individual{};
  std::array<const UncertainParameter*, 3> group{};
  for (const UncertainParameter& p : spec.parameters) {
    const int id = ParseName(p.name);
    if (id == -1) {
      Fail(p,
           "unknown parameter (expected added_mass, linear_damping or quadratic_damping, alone or with "
           ".u .v .w .p .q .r; current.speed_m_s; current.direction_rad; initial_state.x ... "
           "initial_state.r)");
    }
    CheckDistribution(p);
    const UncertainParameter** slot =
        id <= -2 ? &group[static_cast<std::size_t>(-2 - id)] : &individual[static_cast<std::size_t>(id)];
    if (*slot != nullptr) Fail(p, "given twice");
    if (id <= -2 && p.distribution.centre) {
      Fail(p, "a group takes no centre (each entry is centred on its own nominal value)");
    }
    *slot = &p;
  }

  std::vector<ResolvedParameter> out;
  for (int slot = 0; slot < kSlotCount; ++slot) {
    const double nominal = Nominal(slot, vehicle, scenario);
    const UncertainParameter* entry = individual[static_cast<std::size_t>(slot)];
    const bool from_group = entry == nullptr;
    if (from_group) {
      // A group covers the entries the vehicle has: a zero coefficient (no roll damping on the
      // benchmark) stays zero rather than being an error.
      if (slot >= kCurrentSpeedSlot || nominal == 0.0) continue;
      entry = group[static_cast<std::size_t>(slot / 6)];
      if (entry == nullptr) continue;
    } else if (nominal == 0.0 && (slot == kThrusterTimeConstantSlot || slot == kTetherLengthSlot ||
                                  slot == kCurrentTimeConstantSlot)) {
      Fail(*entry, slot == kThrusterTimeConstantSlot ? "the vehicle has no thruster with a time constant "
                                                       "(thrusters.dynamics: first-order or propeller)"
                   : slot == kTetherLengthSlot       ? "the scenario has no tether"
                                                     : "the scenario's current is not Gauss-Markov");
    }
    ResolvedParameter r;
    r.name = SlotName(slot);
    r.unit = SlotUnit(slot);
    r.target = SlotTarget(slot);
    r.index = slot < kCurrentSpeedSlot                                          ? slot % 6
              : (slot >= kInitialStateSlot && slot < kThrusterTimeConstantSlot) ? slot - kInitialStateSlot
                                                                                : 0;
    r.nominal = nominal;
    r.distribution = entry->distribution;
    r.centre = entry->distribution.centre.value_or(nominal);
    // Time constants and the tether's length must stay positive; 0 bounds them as for the others.
    r.lower_bound = slot <= kCurrentSpeedSlot || slot >= kThrusterTimeConstantSlot ? 0.0 : -kInf;

    // Messages for an expanded group name the entry too.
    UncertainParameter named = *entry;
    if (from_group) named.name = fmt::format("{} ({})", entry->name, r.name);
    const Distribution& d = r.distribution;
    if (d.spread_kind == SpreadKind::Relative) {
      if (SlotIsAngle(slot))
        Fail(named, "an angle takes an absolute spread (absolute_*), not a relative one");
      if (r.centre == 0.0 && d.spread > 0.0) {
        Fail(named, "the centre is 0, so a relative spread changes nothing (give an absolute spread)");
      }
    }
    if (d.kind != DistributionKind::Normal && std::isfinite(r.lower_bound)) {
      const double k = d.kind == DistributionKind::Uniform ? 1.0 : d.truncate_sigmas;
      const double lo = std::min(ValueAt(r, -k), ValueAt(r, k));
      if (lo < r.lower_bound) {
        Fail(named, fmt::format("the distribution reaches {:.6g} {}, below the physical bound {:g} (narrow "
                                "the spread)",
                                lo, r.unit, r.lower_bound));
      }
    }
    if (!std::isfinite(r.centre)) Fail(named, "the nominal value is not finite");
    out.push_back(r);
  }
  return out;
}

double UnitDraw(const Distribution& dist, double u) {
  switch (dist.kind) {
    case DistributionKind::Uniform:
      return 2.0 * u - 1.0;
    case DistributionKind::Normal:
      return NormalQuantile(u);
    case DistributionKind::TruncatedNormal: {
      // Inverse CDF of N(0, 1) on [-k, k]: p = Phi(-k) + u (Phi(k) - Phi(-k)). Each half is mapped
      // from its own tail so that 1 - p is never formed by cancellation.
      const double k = dist.truncate_sigmas;
      const double tail = NormalCdf(-k);
      const double width = 1.0 - 2.0 * tail;
      const double z = u < 0.5 ? NormalQuantile(tail + u * width) : -NormalQuantile(tail + (1.0 - u) * width);
      return std::clamp(z, -k, k);  // rounding must not step outside the stated bounds
    }
  }
  return 0.0;
}

std::uint64_t SampleSeed(std::uint64_t study_seed, std::uint64_t index) {
  std::uint64_t z = study_seed + (index + 1) * 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

DrawnSample Draw(const std::vector<ResolvedParameter>& parameters, const Vehicle& vehicle,
                 const ClosedLoopScenario& scenario, std::mt19937_64& rng) {
  DrawnSample s{vehicle, scenario, {}, {}};
  s.values.reserve(parameters.size());
  const Vec3& c0 = scenario.environment.current_ned_m_s;
  double speed = std::hypot(c0(0), c0(1)), direction = std::atan2(c0(1), c0(0));
  bool current_drawn = false;
  for (const ResolvedParameter& p : parameters) {
    const double value = ValueAt(p, UnitDraw(p.distribution, OpenUnitInterval(rng())));
    s.values.push_back(value);
    if (value < p.lower_bound && s.rejection.empty()) {
      s.rejection = fmt::format("draw rejected: {} = {:.6g} {} is below its physical bound {:g}", p.name,
                                value, p.unit, p.lower_bound);
    }
    const auto i = static_cast<Eigen::Index>(p.index);
    switch (p.target) {
      case Target::AddedMass:
        s.vehicle.added_mass(i, i) = value;
        break;
      case Target::LinearDamping:
        s.vehicle.linear_damping(i, i) = value;
        break;
      case Target::QuadraticDamping:
        s.vehicle.quadratic_damping(i, i) = value;
        break;
      case Target::CurrentSpeed:
        speed = value;
        current_drawn = true;
        break;
      case Target::CurrentDirection:
        direction = value;
        current_drawn = true;
        break;
      case Target::InitialState:
        s.scenario.initial_state(i) = value;
        break;
      case Target::ThrusterTimeConstant:
        for (ThrusterModel& m : s.vehicle.thruster_models) {
          if (m.HasState()) m.time_constant_s *= value / p.nominal;
        }
        break;
      case Target::TetherLength:
        s.scenario.environment.tether->length_m = value;
        break;
      case Target::CurrentTimeConstant:
        s.scenario.environment.current_variation.speed.time_constant_s = value;
        break;
    }
  }
  // Only rebuilt when drawn: cos(atan2(...)) would move an untouched nominal current by an ulp.
  // A drawn tether too short for the anchor's distance is no vehicle to run, like a draw below a
  // physical bound.
  if (s.rejection.empty() && s.scenario.environment.tether) {
    try {
      CheckTetherReach(s.scenario.environment, s.scenario.initial_state, "draw rejected");
    } catch (const InputError& e) {
      s.rejection = e.what();
    }
  }
  if (current_drawn && s.scenario.environment.current_variation.gauss_markov) {
    // The processes keep their shape about the drawn means: their start moves with the mean.
    CurrentVariation& cv = s.scenario.environment.current_variation;
    cv.speed.initial = std::clamp(cv.speed.initial + speed - cv.speed.mean, cv.speed.min, cv.speed.max);
    cv.speed.mean = std::clamp(speed, cv.speed.min, cv.speed.max);
    cv.direction.initial =
        std::clamp(cv.direction.initial + direction - cv.direction.mean, cv.direction.min, cv.direction.max);
    cv.direction.mean = std::clamp(direction, cv.direction.min, cv.direction.max);
  } else if (current_drawn) {
    Vec3& c = s.scenario.environment.current_ned_m_s;
    c(0) = speed * std::cos(direction);
    c(1) = speed * std::sin(direction);
  }
  return s;
}

DrawnSample Draw(const UncertaintySpec& spec, const Vehicle& vehicle, const ClosedLoopScenario& scenario,
                 std::mt19937_64& rng) {
  return Draw(ResolveUncertainty(spec, vehicle, scenario), vehicle, scenario, rng);
}

}  // namespace rovbench
