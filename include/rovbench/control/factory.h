// Controllers by name, with named gain presets and per-gain overrides: what the command line and
// the scenario files' `controllers:` list build (docs/control.md, docs/file-formats.md).
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "rovbench/control/controller.h"

namespace rovbench {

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
};

/// The controller types, in the order `rovbench compare` runs them.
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
