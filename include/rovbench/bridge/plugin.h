// C++ controller plugins: a shared library, built out of tree against the installed rovbench
// package, that adds controller types (control/factory.h) when loaded. A plugin is
//
//   #include "rovbench/bridge/plugin.h"
//   void Register(rovbench::ControllerRegistrar& r) { r.Add(MyType()); }
//   ROVBENCH_PLUGIN(Register);
//
// built as a MODULE library that links rovbench::control (or any layer it uses), and loaded with
// LoadControllerPlugin (the command line's --plugin).
#pragma once

#include <string>
#include <vector>

#include "rovbench/control/factory.h"
#include "rovbench/version.h"

/// What a plugin is built against. The types crossing the boundary (ControllerType, Model,
/// Controller's vtable, std::string, std::function) must have one layout on both sides, so a
/// plugin loads only into the rovbench version it was built with.
#define ROVBENCH_PLUGIN_ABI ROVBENCH_VERSION

namespace rovbench {

/// Where a plugin adds its types. A plugin links rovbench's static libraries, so it has its own
/// copy of the registry behind RegisterControllerType: a type it registered there itself would be
/// invisible to the host. The registrar is the host's object, so this virtual call runs the host's
/// code and lands in the host's registry.
class ControllerRegistrar {
 public:
  virtual ~ControllerRegistrar() = default;
  /// Registers `type` in the host (RegisterControllerType) with its origin set to the plugin's
  /// file. Throws InputError when the name is malformed or taken; let it propagate.
  virtual void Add(ControllerType type) = 0;
};

/// Loads the plugin at `path` (dlopen; a name without '/' is searched as dlopen does), checks that
/// it was built against this version (ROVBENCH_PLUGIN_ABI) and lets it register its types, with
/// origin "plugin PATH". Returns the names it registered. InputError naming the file when it
/// cannot be loaded (the loader's reason), lacks the plugin symbols, was built against another
/// version, registers nothing, or registers a name that is taken; then none of its types stay
/// registered. A plugin that registered types is never unloaded (their code must stay).
/// Thread-safe.
std::vector<std::string> LoadControllerPlugin(const std::string& path);

}  // namespace rovbench

/// Defines the two entry points LoadControllerPlugin looks up, for a function
/// `void f(rovbench::ControllerRegistrar&)`:
///   extern "C" const char* rovbench_plugin_abi();  // ROVBENCH_PLUGIN_ABI
///   extern "C" void rovbench_plugin_register(rovbench::ControllerRegistrar*);
/// Use it once, at namespace scope, in one source file of the plugin, with a semicolon:
/// ROVBENCH_PLUGIN(Register);
#define ROVBENCH_PLUGIN(register_function)                                              \
  extern "C" __attribute__((visibility("default"))) const char* rovbench_plugin_abi() { \
    return ROVBENCH_PLUGIN_ABI;                                                         \
  }                                                                                     \
  extern "C" __attribute__((visibility("default"))) void rovbench_plugin_register(      \
      ::rovbench::ControllerRegistrar* registrar) {                                     \
    register_function(*registrar);                                                      \
  }                                                                                     \
  static_assert(true, "a declaration, so that ROVBENCH_PLUGIN(f); takes its semicolon")
