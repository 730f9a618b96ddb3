#include "engine/render/confined_io.h"

#include <algorithm>
#include <filesystem>

namespace fs = std::filesystem;

namespace tvsim {

ConfinedIoSystem::ConfinedIoSystem(std::vector<std::string> roots) : roots_(std::move(roots)) {}

namespace {

// An absolute path in a file (a glTF buffer "/x/y.bin" or "file:///x/y.bin") reaches the
// IO system joined to the mesh's folder ("/scene//x/y.bin"), which does not exist: the file
// names the absolute part, which is the path to check and open.
std::string named_path(const char* path) {
  const std::string p(path);
  std::error_code ec;
  if (fs::exists(p, ec)) return p;
  for (std::size_t at = p.find("//", 1); at != std::string::npos; at = p.find("//", at + 1)) {
    std::size_t start = at + 1;
    while (start + 1 < p.size() && p[start + 1] == '/') ++start;
    const std::string named = p.substr(start);
    if (named.size() > 1 && fs::exists(named, ec)) return named;
  }
  return p;
}

}  // namespace

bool ConfinedIoSystem::allowed(const char* given) const {
  if (roots_.empty()) return true;
  std::error_code ec;
  const std::string named = named_path(given);
  const char* path = named.c_str();
  const fs::path real = fs::weakly_canonical(fs::absolute(path, ec), ec);
  const std::string r = ec ? std::string(path) : real.string();
  for (const auto& root : roots_)
    if (root == "/" || r == root || r.rfind(root + "/", 0) == 0) return true;
  const std::string entry = std::string(path) + (r == path ? "" : " (" + r + ")");
  if (std::find(refused_.begin(), refused_.end(), entry) == refused_.end()) refused_.push_back(entry);
  return false;
}

bool ConfinedIoSystem::Exists(const char* path) const {
  return allowed(path) && Assimp::DefaultIOSystem::Exists(named_path(path).c_str());
}

Assimp::IOStream* ConfinedIoSystem::Open(const char* given, const char* mode) {
  if (!allowed(given)) return nullptr;
  const std::string named = named_path(given);
  const char* path = named.c_str();
  Assimp::IOStream* s = Assimp::DefaultIOSystem::Open(path, mode);
  if (s) {
    std::error_code ec;
    const std::string real = fs::weakly_canonical(fs::absolute(path, ec), ec).string();
    if (std::find(opened_.begin(), opened_.end(), real) == opened_.end()) opened_.push_back(real);
  }
  return s;
}

}  // namespace tvsim
