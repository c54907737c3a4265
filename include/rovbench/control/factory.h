// Controllers by name, with named gain presets and per-gain overrides: what the command line and
// the scenario files' `controllers:` list build (docs/control.md, docs/file-formats.md).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "rovbench/control/controller.h"

namespace rovbench {

struct ControllerType;

/// A controller to build.
struct ControllerSpec {
  /// "pid-p", "pd-gravity", "backstepping" (vectorial) or "backstepping-book" (Eqs. 4.16-4.33).
  std::string type = "pid-p";
  /// A named gain set; "" or "default" is the type's default. pid-p: "tuned" (default), "book"
  /// (Sect. 4.2, unstable: docs/model.md, erratum 10); pd-gravity: "book"; backstepping: "default";
  /// backstepping-book: "book" (station keeping, Eqs. 4.23, 4.25-4.27, as simulated in Sect. 4.4.4),
  /// "horizontal" (Eqs. 4.28-4.30), "vertical" (Eqs. 4.31-4.33).
  std::string preset;
  /// Gains replacing the preset's, by name (ControllerGainNames). A vector gain takes 1 value (every
  /// degree of freedom) or 6 (x/u, y/v, z/w, phi/p, theta/q, psi/r); a scalar gain takes 1.
  std::vector<std::pair<std::string, VecX>> gains;
  /// The name in tables, plots and files; "" gives type, or type:preset for a non-default preset.
  std::string label;
  /// A type given whole rather than by name (a Python class, an --exec command): then `type` is only
  /// its name in messages. Null: `type` names a built-in or a registered type.
  std::shared_ptr<const ControllerType> custom;
};

/// One gain of a type from outside the library, as the built-in ones have.
struct ControllerGain {
  std::string name;  ///< e.g. "kp"
  std::string unit;  ///< e.g. "N/m, N m/rad"
  int size = 1;      ///< 1 (a number) or 6 (per degree of freedom: takes 1 value or 6)
};

/// A controller type from outside the library: a C++ plugin (bridge/plugin.h), a Python class, a
/// command speaking the exec protocol (bridge/exec_controller.h). It has what a built-in type has:
/// a name, presets (the first the default), settable gains and a builder.
struct ControllerType {
  std::string name;                                ///< lower case, digits, '-', '_', '.'; not a built-in's
  std::vector<std::string> presets = {"default"};  ///< at least one
  std::vector<ControllerGain> gains;               ///< what ControllerSpec::gains may set
  std::string origin;                              ///< where it came from, for messages ("plugin lib.so")
  /// Builds a controller for `model` (which outlives it). spec.preset is one of `presets` (never
  /// ""), spec.gains are names of `gains` with finite values of the right size. Called from worker
  /// threads (Monte Carlo, the suite), so it must be thread-safe; it may throw InputError.
  std::function<std::unique_ptr<Controller>(const ControllerSpec& spec, const Model& model)> make;
};

/// Adds a type that ControllerTypes, MakeController and every front end then know by name.
/// InputError when the name is malformed, taken (by a built-in type or an earlier registration,
/// naming its origin), or the type has no presets or no builder. Thread-safe.
void RegisterControllerType(ControllerType type);
/// Removes a registered type (true) or does nothing (false); built-in types stay.
bool UnregisterControllerType(const std::string& name);
/// Where a type comes from: "" for a built-in type, the registration's origin otherwise ("plugin
/// lib.so"). InputError for an unknown type.
std::string ControllerTypeOrigin(const std::string& type);

/// The controller types, in the order `rovbench compare` runs them: the built-in ones, then the
/// registered ones in the order they were registered.
std::vector<std::string> ControllerTypes();
/// The presets of a type, its default first. InputError for an unknown type.
std::vector<std::string> ControllerPresets(const std::string& type);
/// The gains a spec of this type may set, with their units, e.g. "kp [N/m, N m/rad] (6)".
std::vector<std::string> ControllerGainNames(const std::string& type);
/// spec.label, or the label derived from type and preset.
std::string ControllerLabel(const ControllerSpec& spec);

/// Checks one gain of a type without building anything (the file readers call it per key so that
/// the message can name the line): InputError "unknown gain ..." or "... must be ...".
void CheckControllerGain(const std::string& type, const std::string& gain, const VecX& value);

/// Builds the controller for `model` (which must outlive it). InputError naming the type, preset or
/// gain that is unknown or invalid (gains must be finite and non-negative).
std::unique_ptr<Controller> MakeController(const ControllerSpec& spec, const Model& model);
std::unique_ptr<Controller> MakeController(const ControllerSpec&, Model&&) = delete;  // would dangle
/// The type's default preset, no overrides.
std::unique_ptr<Controller> MakeController(const std::string& type, const Model& model);
std::unique_ptr<Controller> MakeController(const std::string&, Model&&) = delete;

}  // namespace rovbench
