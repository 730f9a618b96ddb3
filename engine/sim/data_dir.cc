#include "engine/sim/data_dir.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>

namespace fs = std::filesystem;

namespace tvsim {

namespace {

bool holds_data(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p / "scenes", ec);
}

// The directory of the binary this function is in: libtvsim.so when tvsim is linked
// as a shared library (installed), else the executable.
fs::path own_binary_dir() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&data_dir), &info) == 0 || !info.dli_fname) return {};
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(info.dli_fname), ec);
  return ec ? fs::path() : p.parent_path();
}

}  // namespace

std::string data_dir() {
  std::error_code ec;
  if (const char* env = std::getenv("TVSIM_DATA_DIR"); env && *env)
    return fs::weakly_canonical(fs::absolute(env), ec).string();
#ifdef TVSIM_DATA_DIR_FROM_LIB
  // e.g. "../share/tvsim" (or "../../share/tvsim" for a multiarch libdir), set by CMake.
  if (fs::path bin = own_binary_dir(); !bin.empty()) {
    fs::path p = fs::weakly_canonical(bin / TVSIM_DATA_DIR_FROM_LIB, ec);
    if (!ec && holds_data(p)) return p.string();
  }
#endif
#ifdef TVSIM_SOURCE_DIR
  if (holds_data(TVSIM_SOURCE_DIR)) return TVSIM_SOURCE_DIR;
#endif
  return {};
}

}  // namespace tvsim
