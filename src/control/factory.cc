#include "rovbench/control/factory.h"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <mutex>
#include <shared_mutex>
#include <utility>

#include "rovbench/common/errors.h"
#include "rovbench/control/backstepping_book.h"
#include "rovbench/control/controllers.h"
#include "rovbench/control/fuzzy.h"
#include "rovbench/control/mpc_controllers.h"

namespace rovbench {

namespace {

// One settable gain: a name, its units, and where it lives in the type's gain struct.
struct GainSlot {
  const char* name;
  const char* unit;
  Vec6* vec = nullptr;       // per degree of freedom
  double* scalar = nullptr;  // one number
  int* integer = nullptr;    // one whole number >= 1
};

// The gain struct of one type with the table of its settable gains. Building the table over a
// struct instance lets presets, names and checks share one definition per type.
struct PidPSlots {
  PidPGains g;
  std::vector<GainSlot> slots() {
    return {{"outer_kp", "1/s", &g.outer_kp},
            {"outer_ki", "1/s^2", &g.outer_ki},
            {"outer_kd", "-", &g.outer_kd},
            {"inner_kp", "N s/m, N m s/rad", &g.inner_kp},
            {"integral_limit", "m/s, rad/s", nullptr, &g.integral_limit}};
  }
};
struct PdSlots {
  PdGravityGains g;
  std::vector<GainSlot> slots() { return {{"kp", "N/m, N m/rad", &g.kp}, {"kd", "N s/m, N m s/rad", &g.kd}}; }
};
struct BookBackSlots {
  BacksteppingBookGains g;
  std::vector<GainSlot> slots() {
    return {{"k", "-", &g.k}, {"lambda", "1/s", &g.lambda}, {"epsilon", "m/s, rad/s", nullptr, &g.epsilon}};
  }
};
struct MpcSlots {
  MpcGains g;
  std::vector<GainSlot> slots() {
    return {{"sample_time_s", "s", nullptr, &g.sample_time_s},
            {"horizon", "steps", nullptr, nullptr, &g.horizon},
            {"control_horizon", "moves", nullptr, nullptr, &g.control_horizon},
            {"q_pose", "1/m^2, 1/rad^2", &g.q_pose},
            {"q_velocity", "s^2/m^2, s^2/rad^2", &g.q_velocity},
            {"r_input", "1/V^2", nullptr, &g.r_input},
            {"s_rate", "1/V^2", nullptr, &g.s_rate},
            {"du_max_V", "V per step", nullptr, &g.du_max_V},
            {"disturbance_gain", "-", nullptr, &g.disturbance_gain},
            {"design_frequency_rad_s", "rad/s", nullptr, &g.design_frequency_rad_s}};
  }
};
struct FuzzySlots {
  FuzzyGains g;
  std::vector<GainSlot> slots() {
    return {{"error_scale", "m, rad per unit", &g.error_scale},
            {"rate_scale", "m/s, rad/s per unit", &g.rate_scale},
            {"output_scale", "N, N m per unit", &g.output_scale},
            {"integral_gain", "N/(m s), N m/(rad s)", &g.integral_gain}};
  }
};
struct BackSlots {
  BacksteppingGains g;
  std::vector<GainSlot> slots() { return {{"k1", "1/s", &g.k1}, {"k2", "N s/m, N m s/rad", &g.k2}}; }
};

const std::vector<std::string>& BuiltInTypes() {
  static const std::vector<std::string> t{"pid-p", "pd-gravity",  "backstepping", "backstepping-book",
                                          "mpc",   "mpc-central", "fuzzy"};
  return t;
}

bool IsBuiltIn(const std::string& type) {
  return std::find(BuiltInTypes().begin(), BuiltInTypes().end(), type) != BuiltInTypes().end();
}

// The registered types. Registration is rare (start-up, a plugin load) and lookups come from worker
// threads, hence a shared mutex; entries are shared_ptr so that a lookup's result outlives an
// unregistration that races with it.
struct Registry {
  std::shared_mutex mutex;
  std::vector<std::shared_ptr<const ControllerType>> types;
};
Registry& TheRegistry() {
  static Registry r;
  return r;
}

std::shared_ptr<const ControllerType> FindRegistered(const std::string& name) {
  Registry& r = TheRegistry();
  std::shared_lock lock(r.mutex);
  for (const auto& t : r.types)
    if (t->name == name) return t;
  return nullptr;
}

std::vector<std::string> Types() {
  std::vector<std::string> out = BuiltInTypes();
  Registry& r = TheRegistry();
  std::shared_lock lock(r.mutex);
  for (const auto& t : r.types) out.push_back(t->name);
  return out;
}

void RequireType(const std::string& type) {
  if (!IsBuiltIn(type) && FindRegistered(type) == nullptr) {
    throw InputError(fmt::format("unknown controller '{}' (known: {})", type, fmt::join(Types(), ", ")));
  }
}

// The external type a spec means: its own, or the registered one of its name (null: built-in).
std::shared_ptr<const ControllerType> External(const ControllerSpec& spec) {
  if (spec.custom) return spec.custom;
  if (IsBuiltIn(spec.type)) return nullptr;
  RequireType(spec.type);
  return FindRegistered(spec.type);
}

void CheckExternalGain(const ControllerType& t, const std::string& gain, const VecX& value) {
  const auto it =
      std::find_if(t.gains.begin(), t.gains.end(), [&](const ControllerGain& g) { return g.name == gain; });
  if (it == t.gains.end()) {
    std::vector<std::string> names;
    for (const ControllerGain& g : t.gains) names.push_back(g.name);
    throw InputError(
        fmt::format("unknown gain '{}' for controller '{}' (known: {})", gain, t.name,
                    names.empty() ? std::string("none") : fmt::format("{}", fmt::join(names, ", "))));
  }
  if (!value.allFinite())
    throw InputError(fmt::format("gain '{}' of controller '{}': must be finite", gain, t.name));
  if (value.size() != 1 && !(it->size == 6 && value.size() == 6)) {
    throw InputError(fmt::format("gain '{}' of controller '{}': takes {}, got {}", gain, t.name,
                                 it->size == 6 ? "1 number (every degree of freedom) or 6" : "one number",
                                 value.size()));
  }
}

std::vector<std::string> PresetsOf(const ControllerSpec& spec) {
  if (const auto ext = External(spec)) return ext->presets;
  return ControllerPresets(spec.type);
}

// Calls f with the slot table of a default-valued gain struct of `type` (a local, so that checking
// a gain from several threads is safe).
template <typename F>
void WithSlots(const std::string& type, F f) {
  RequireType(type);
  if (type == "pid-p") {
    PidPSlots s;
    f(s.slots());
  } else if (type == "pd-gravity") {
    PdSlots s;
    f(s.slots());
  } else if (type == "backstepping-book") {
    BookBackSlots s;
    f(s.slots());
  } else if (type == "mpc" || type == "mpc-central") {
    MpcSlots s;
    f(s.slots());
  } else if (type == "fuzzy") {
    FuzzySlots s;
    f(s.slots());
  } else {
    BackSlots s;
    f(s.slots());
  }
}

void Assign(const std::string& type, std::vector<GainSlot> slots, const std::string& gain,
            const VecX& value) {
  const auto it = std::find_if(slots.begin(), slots.end(), [&](const GainSlot& s) { return gain == s.name; });
  if (it == slots.end()) {
    std::vector<std::string> names;
    for (const GainSlot& s : slots) names.emplace_back(s.name);
    throw InputError(
        fmt::format("unknown gain '{}' for controller '{}' (known: {})", gain, type, fmt::join(names, ", ")));
  }
  for (Eigen::Index i = 0; i < value.size(); ++i) {
    if (!std::isfinite(value(i)) || value(i) < 0.0) {
      throw InputError(
          fmt::format("gain '{}' of controller '{}': must be finite and >= 0, got {}", gain, type, value(i)));
    }
  }
  if (it->integer != nullptr) {
    if (value.size() != 1 || value(0) < 1.0 || value(0) > 1000.0 || value(0) != std::floor(value(0))) {
      throw InputError(
          fmt::format("gain '{}' of controller '{}': takes one whole number from 1 to 1000", gain, type));
    }
    *it->integer = static_cast<int>(value(0));
    return;
  }
  if (it->scalar != nullptr) {
    if (value.size() != 1)
      throw InputError(fmt::format("gain '{}' of controller '{}': takes one number", gain, type));
    if ((gain == "integral_limit" || gain == "epsilon") && value(0) == 0.0)
      throw InputError(fmt::format("gain '{}' of controller '{}': must be > 0", gain, type));
    *it->scalar = value(0);
    return;
  }
  if (value.size() == 1) {
    it->vec->setConstant(value(0));
  } else if (value.size() == 6) {
    *it->vec = value;
  } else {
    throw InputError(
        fmt::format("gain '{}' of controller '{}': takes 1 number (every degree of freedom) or 6, got {}",
                    gain, type, value.size()));
  }
}

std::string Preset(const ControllerSpec& spec) {
  const std::vector<std::string> presets = PresetsOf(spec);
  if (spec.preset.empty() || spec.preset == "default") return presets.front();
  if (std::find(presets.begin(), presets.end(), spec.preset) == presets.end()) {
    throw InputError(fmt::format("unknown preset '{}' for controller '{}' (known: {})", spec.preset,
                                 spec.type, fmt::join(presets, ", ")));
  }
  return spec.preset;
}

template <typename SlotsT>
void ApplyOverrides(const ControllerSpec& spec, SlotsT& s) {
  for (const auto& [gain, value] : spec.gains) Assign(spec.type, s.slots(), gain, value);
}

}  // namespace

std::vector<std::string> ControllerTypes() { return Types(); }

void RegisterControllerType(ControllerType type) {
  const std::string& name = type.name;
  const bool well_formed = !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '_' || c == '.';
  });
  const std::string from = type.origin.empty() ? "" : " (from " + type.origin + ")";
  if (!well_formed) {
    throw InputError(fmt::format(
        "controller type name '{}'{}: must be lower-case letters, digits, '-', '_' or '.'", name, from));
  }
  if (IsBuiltIn(name))
    throw InputError(
        fmt::format("controller type '{}'{}: the name is taken by a built-in controller", name, from));
  if (type.presets.empty())
    throw InputError(fmt::format("controller type '{}'{}: has no presets", name, from));
  if (!type.make) throw InputError(fmt::format("controller type '{}'{}: has no builder", name, from));
  for (const ControllerGain& g : type.gains) {
    if (g.name.empty() || (g.size != 1 && g.size != 6))
      throw InputError(fmt::format("controller type '{}'{}: gain '{}' must have a name and size 1 or 6", name,
                                   from, g.name));
  }
  Registry& r = TheRegistry();
  std::unique_lock lock(r.mutex);
  for (const auto& t : r.types) {
    if (t->name == name) {
      throw InputError(fmt::format("controller type '{}'{}: the name is taken (registered by {})", name, from,
                                   t->origin.empty() ? "an earlier registration" : t->origin));
    }
  }
  r.types.push_back(std::make_shared<const ControllerType>(std::move(type)));
}

bool UnregisterControllerType(const std::string& name) {
  Registry& r = TheRegistry();
  std::unique_lock lock(r.mutex);
  const auto it =
      std::find_if(r.types.begin(), r.types.end(), [&](const auto& t) { return t->name == name; });
  if (it == r.types.end()) return false;
  r.types.erase(it);
  return true;
}

std::string ControllerTypeOrigin(const std::string& type) {
  RequireType(type);
  if (IsBuiltIn(type)) return "";
  const auto t = FindRegistered(type);
  return t->origin.empty() ? "registered" : t->origin;
}

std::vector<std::string> ControllerPresets(const std::string& type) {
  RequireType(type);
  if (const auto ext = FindRegistered(type)) return ext->presets;  // never a built-in's name
  if (type == "pid-p") return {"tuned", "book"};
  if (type == "pd-gravity") return {"book"};
  // The book's laws come in three sets; the book simulates station keeping (Sect. 4.4.4).
  if (type == "backstepping-book") return {"book", "horizontal", "vertical"};
  // The decentralised MPC's presets name the design scaling (Sect. 4.6.1).
  if (type == "mpc") return {"edmunds", "one-norm", "perron-frobenius", "thruster-pairing"};
  return {"default"};
}

std::vector<std::string> ControllerGainNames(const std::string& type) {
  std::vector<std::string> out;
  RequireType(type);
  if (!IsBuiltIn(type)) {
    for (const ControllerGain& g : FindRegistered(type)->gains)
      out.push_back(fmt::format("{} [{}] ({})", g.name, g.unit, g.size == 6 ? "1 or 6" : "1"));
    return out;
  }
  WithSlots(type, [&](const std::vector<GainSlot>& slots) {
    for (const GainSlot& s : slots) {
      out.push_back(fmt::format("{} [{}] ({})", s.name, s.unit, s.vec != nullptr ? "1 or 6" : "1"));
    }
  });
  return out;
}

std::string ControllerLabel(const ControllerSpec& spec) {
  if (!spec.label.empty()) return spec.label;
  const std::string preset = Preset(spec);
  return preset == PresetsOf(spec).front() ? spec.type : spec.type + ":" + preset;
}

void CheckControllerGain(const std::string& type, const std::string& gain, const VecX& value) {
  RequireType(type);
  if (!IsBuiltIn(type)) return CheckExternalGain(*FindRegistered(type), gain, value);
  WithSlots(type, [&](std::vector<GainSlot> slots) { Assign(type, std::move(slots), gain, value); });
}

std::unique_ptr<Controller> MakeController(const ControllerSpec& spec, const Model& model) {
  if (const auto ext = External(spec)) {
    ControllerSpec resolved = spec;
    resolved.preset = Preset(spec);
    for (const auto& [gain, value] : spec.gains) CheckExternalGain(*ext, gain, value);
    std::unique_ptr<Controller> c = ext->make(resolved, model);
    if (!c) throw InputError(fmt::format("controller type '{}' built no controller", ext->name));
    return c;
  }
  RequireType(spec.type);
  const std::string preset = Preset(spec);
  if (spec.type == "pid-p") {
    PidPSlots s;
    s.g = preset == "book" ? PidPGains::Book() : PidPGains::Tuned(model);
    ApplyOverrides(spec, s);
    return std::make_unique<PidPController>(model, s.g);
  }
  if (spec.type == "pd-gravity") {
    PdSlots s;
    ApplyOverrides(spec, s);
    return std::make_unique<PdGravityController>(model, s.g);
  }
  if (spec.type == "backstepping-book") {
    BookBackSlots s;
    s.g.plane = preset == "horizontal" ? BacksteppingBookPlane::Horizontal
                : preset == "vertical" ? BacksteppingBookPlane::Vertical
                                       : BacksteppingBookPlane::StationKeeping;
    ApplyOverrides(spec, s);
    return std::make_unique<BacksteppingBookController>(model, s.g);
  }
  if (spec.type == "mpc" || spec.type == "mpc-central") {
    MpcSlots s;
    ApplyOverrides(spec, s);
    if (spec.type == "mpc-central") return std::make_unique<MpcController>(model, s.g);
    if (preset == "thruster-pairing") {
      s.g.decentralised_input = MpcDecentralisedInput::Thrusters;  // the book's plant, Edmunds scaling
    } else {
      s.g.scaling = ParseScaling(preset);
    }
    return std::make_unique<DecentralisedMpcController>(model, s.g);
  }
  if (spec.type == "fuzzy") {
    FuzzySlots s;
    s.g = FuzzyGains::Tuned(model);  // the shipped rule bases (ROVBENCH_FUZZY_DIR overrides the directory)
    ApplyOverrides(spec, s);
    return std::make_unique<FuzzyController>(s.g);
  }
  BackSlots s;
  ApplyOverrides(spec, s);
  return std::make_unique<BacksteppingController>(model, s.g);
}

std::unique_ptr<Controller> MakeController(const std::string& type, const Model& model) {
  ControllerSpec spec;
  spec.type = type;
  return MakeController(spec, model);
}

}  // namespace rovbench
