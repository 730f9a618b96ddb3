// External controller plugins: shared libraries with one C entry point
// (TVSIM_PLUGIN_ENTRY_SYMBOL) that registers controller factories.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "tvsim/source.h"
#include "tvsim/controller.h"

namespace tvsim {

// Keeps the libraries loaded for as long as it lives (controllers made from them must die first).
class PluginLibraries {
 public:
  PluginLibraries() = default;
  ~PluginLibraries();
  PluginLibraries(const PluginLibraries&) = delete;
  PluginLibraries& operator=(const PluginLibraries&) = delete;

  // dlopen, find the entry point, check the API version, register. InputError at `where`
  // for a missing file, a library without the entry point, another API version, or a
  // controller type that the registry already has (built in or from another library).
  void load(const std::string& path, const SourceLoc& where, ControllerRegistry& registry);

 private:
  std::vector<void*> handles_;
  std::map<std::string, std::string> registered_;  // controller type -> library that added it
};

}  // namespace tvsim
