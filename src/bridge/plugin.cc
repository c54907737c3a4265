#include "rovbench/bridge/plugin.h"

#include <dlfcn.h>
#include <fmt/format.h>

#include <exception>
#include <optional>
#include <utility>

#include "rovbench/common/errors.h"

namespace rovbench {
namespace {

// The host's side of the boundary: the plugin's calls to Add run this code, in the host's copy of
// the library, so the types land in the registry the host's front ends read.
class HostRegistrar final : public ControllerRegistrar {
 public:
  explicit HostRegistrar(std::string origin) : origin_(std::move(origin)) {}

  void Add(ControllerType type) override {
    type.origin = origin_;
    std::string name = type.name;
    RegisterControllerType(std::move(type));
    names_.push_back(std::move(name));
  }

  const std::vector<std::string>& names() const { return names_; }

 private:
  std::string origin_;
  std::vector<std::string> names_;
};

}  // namespace

std::vector<std::string> LoadControllerPlugin(const std::string& path) {
  const std::string what = "plugin " + path;
  // RTLD_LOCAL: two plugins (each with its own copy of rovbench's static libraries) must not bind
  // to each other's symbols. RTLD_NOW: an unresolved symbol is reported here, not mid-run.
  void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* e = ::dlerror();
    throw InputError(fmt::format("{}: cannot be loaded: {}", what, e != nullptr ? e : "unknown reason"));
  }
  const auto reject = [&](const std::string& why) {
    ::dlclose(handle);  // nothing of it was registered: nothing can call into it
    throw InputError(fmt::format("{}: {}", what, why));
  };
  using AbiFn = const char* (*)();
  using RegisterFn = void (*)(ControllerRegistrar*);
  const auto abi = reinterpret_cast<AbiFn>(::dlsym(handle, "rovbench_plugin_abi"));
  const auto reg = reinterpret_cast<RegisterFn>(::dlsym(handle, "rovbench_plugin_register"));
  if (abi == nullptr || reg == nullptr) {
    reject(
        fmt::format("not a rovbench plugin: it lacks the symbol {} (define the entry points with "
                    "ROVBENCH_PLUGIN, rovbench/bridge/plugin.h)",
                    abi == nullptr ? "rovbench_plugin_abi" : "rovbench_plugin_register"));
  }
  const char* built = abi();
  const std::string built_for = built != nullptr ? built : "(null)";
  if (built_for != ROVBENCH_PLUGIN_ABI) {
    reject(fmt::format("built against rovbench {}, this is rovbench {}: rebuild it against this version",
                       built_for, ROVBENCH_PLUGIN_ABI));
  }

  HostRegistrar registrar(what);
  std::optional<std::string> error;
  try {
    reg(&registrar);
  } catch (const InputError& e) {
    // The registry's messages name the origin, hence the file; the plugin's own may not.
    const std::string m = e.what();
    error = m.find(path) != std::string::npos ? m : fmt::format("{}: {}", what, m);
  } catch (const std::exception& e) {
    error = fmt::format("{}: its registration failed: {}", what, e.what());
  } catch (...) {
    error = fmt::format("{}: its registration threw an exception that is not a std::exception", what);
  }
  // Past the catch blocks: an exception object thrown by the plugin is destroyed by its code, so
  // the library may only be closed after that.
  if (error) {
    // All or nothing: a plugin half registered would leave a front end with part of its types.
    for (const std::string& name : registrar.names()) UnregisterControllerType(name);
    // A type once registered may still be held by a lookup in another thread (the registry hands
    // out shared pointers): its code must stay loaded.
    if (registrar.names().empty()) ::dlclose(handle);
    throw InputError(*error);
  }
  if (registrar.names().empty()) reject("registered no controller types");
  return registrar.names();
}

}  // namespace rovbench
