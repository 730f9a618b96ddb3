#include "engine/sim/plugin_loader.h"

#include <dlfcn.h>

#include <fmt/format.h>

#include "tvsim/error.h"

namespace tvsim {

PluginLibraries::~PluginLibraries() {
  for (auto it = handles_.rbegin(); it != handles_.rend(); ++it) dlclose(*it);
}

void PluginLibraries::load(const std::string& path, const SourceLoc& where, ControllerRegistry& registry) {
  void* h = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!h) {
    const char* e = dlerror();
    throw InputError(where, "plugin", fmt::format("cannot load '{}': {}", path, e ? e : "unknown error"));
  }
  auto entry = reinterpret_cast<tvsim_plugin_entry_fn>(dlsym(h, TVSIM_PLUGIN_ENTRY_SYMBOL));
  if (!entry) {
    dlclose(h);
    throw InputError(where, "plugin",
                     fmt::format("'{}' has no entry point {}(); build it with the TVSIM_PLUGIN macro "
                                 "of tvsim/controller.h", path, TVSIM_PLUGIN_ENTRY_SYMBOL));
  }
  // Register into a scratch registry first, so a refused library adds nothing.
  ControllerRegistry scratch;
  int version = entry(TVSIM_PLUGIN_API_VERSION, &scratch);
  if (version != TVSIM_PLUGIN_API_VERSION) {
    scratch = ControllerRegistry();
    dlclose(h);
    throw InputError(where, "plugin",
                     fmt::format("'{}' was built against plugin API version {}, this tvsim has version {}; "
                                 "rebuild the plugin against this tvsim's headers",
                                 path, version, TVSIM_PLUGIN_API_VERSION));
  }
  // A plugin adds controller types; it never replaces one (a built-in or another plugin's).
  for (const auto& [name, f] : scratch.all()) {
    if (!registry.has(name)) continue;
    auto by = registered_.find(name);
    const std::string what = fmt::format("'{}' registers controller type '{}', which {} already defines; a plugin may "
                                         "not replace a controller type: give it another name",
                                         path, name, by == registered_.end() ? std::string("tvsim") : "'" + by->second + "'");
    scratch = ControllerRegistry();  // its factories' code lives in the library: drop them before closing it
    dlclose(h);
    throw InputError(where, "plugin", what);
  }
  registry.merge(scratch);  // with the types' parameter declarations
  for (const auto& [name, f] : scratch.all()) registered_[name] = path;
  handles_.push_back(h);
}

}  // namespace tvsim
