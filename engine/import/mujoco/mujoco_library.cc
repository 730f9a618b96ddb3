#include "engine/import/mujoco/mujoco_library.h"

#include <cstdlib>
#include <mutex>

#include <fmt/format.h>

#include "engine/core/shared_library.h"
#include "tvsim/error.h"

#ifndef TVSIM_MUJOCO_SONAME
#error "TVSIM_MUJOCO_SONAME must name the MuJoCo library tvsim was built against"
#endif

namespace tvsim::mujoco_library {
namespace {

struct Loaded {
  Functions fn;
  std::string error;  // why it could not be loaded; empty when loaded
};

Loaded load() {
  Loaded l;
  const std::string name = searched_name();
  std::string why;
  void* h = shared_library::open(name, why);
  if (!h) {
    l.error = fmt::format("MJCF import needs MuJoCo {}.{}.{} ({}; Debian package libmujoco2.2.2), which could not be "
                          "loaded: {}",
                          mjVERSION_HEADER / 100, mjVERSION_HEADER / 10 % 10, mjVERSION_HEADER % 10, name, why);
    return l;
  }
  auto sym = [&](const char* s) -> void* {
    void* p = shared_library::symbol(h, s);
    if (!p && l.error.empty()) l.error = fmt::format("the MuJoCo library {} has no function {}", name, s);
    return p;
  };
  l.fn.load_xml = reinterpret_cast<decltype(l.fn.load_xml)>(sym("mj_loadXML"));
  l.fn.delete_model = reinterpret_cast<decltype(l.fn.delete_model)>(sym("mj_deleteModel"));
  l.fn.version = reinterpret_cast<decltype(l.fn.version)>(sym("mj_version"));
  l.fn.default_vfs = reinterpret_cast<decltype(l.fn.default_vfs)>(sym("mj_defaultVFS"));
  l.fn.make_empty_file_vfs = reinterpret_cast<decltype(l.fn.make_empty_file_vfs)>(sym("mj_makeEmptyFileVFS"));
  l.fn.delete_vfs = reinterpret_cast<decltype(l.fn.delete_vfs)>(sym("mj_deleteVFS"));
  l.fn.user_warning = reinterpret_cast<decltype(l.fn.user_warning)>(sym("mju_user_warning"));
  if (l.error.empty() && l.fn.version() != mjVERSION_HEADER)
    l.error = fmt::format("the MuJoCo library {} is version {}, tvsim was built for {} (mjModel's layout differs)", name,
                          l.fn.version(), mjVERSION_HEADER);
  // The handle stays open for the life of the process: models it made may outlive any scope.
  return l;
}

}  // namespace

std::string searched_name() {
  const char* env = std::getenv("TVSIM_MUJOCO_LIBRARY");
  return env && *env ? std::string(env) : std::string(TVSIM_MUJOCO_SONAME);
}

const Functions& get(const std::string& file) {
  static std::once_flag once;
  static Loaded loaded;
  std::call_once(once, [] { loaded = load(); });
  if (!loaded.error.empty()) throw InputError({file, 1}, "mjcf", loaded.error);
  return loaded.fn;
}

}  // namespace tvsim::mujoco_library
