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
    dlclose(h);
    throw InputError(where, "plugin",
                     fmt::format("'{}' was built against plugin API version {}, this tvsim has version {}; "
                                 "rebuild the plugin against this tvsim's headers",
                                 path, version, TVSIM_PLUGIN_API_VERSION));
  }
  registry.merge(scratch);
  handles_.push_back(h);
}

}  // namespace tvsim
