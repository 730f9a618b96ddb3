// Loading a shared library at run time (dlopen): the one place tvsim does it. Used for
// controller plugins (engine/sim/plugin_loader) and for MuJoCo, which MJCF import loads
// when it first needs it (engine/import/mujoco/mujoco_library).
#pragma once

#include <string>

namespace tvsim::shared_library {

// Opens `path` (a file name, or a soname searched on the loader's path) with every symbol
// resolved now and kept local. Returns null and sets `error` when it cannot.
void* open(const std::string& path, std::string& error);

// The address of `name` in an opened library, or null.
void* symbol(void* handle, const char* name);

// Closes a handle from open(); null is ignored.
void close(void* handle);

}  // namespace tvsim::shared_library
