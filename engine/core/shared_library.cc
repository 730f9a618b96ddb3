#include "engine/core/shared_library.h"

#include <dlfcn.h>

namespace tvsim::shared_library {

void* open(const std::string& path, std::string& error) {
  void* h = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!h) {
    const char* e = dlerror();
    error = e ? e : "unknown error";
  }
  return h;
}

void* symbol(void* handle, const char* name) { return handle ? dlsym(handle, name) : nullptr; }

void close(void* handle) {
  if (handle) dlclose(handle);
}

}  // namespace tvsim::shared_library
