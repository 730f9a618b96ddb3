#include "engine/render/confined_io.h"

#include <algorithm>
#include <filesystem>

namespace fs = std::filesystem;

namespace tvsim {

ConfinedIoSystem::ConfinedIoSystem(std::vector<std::string> roots) : roots_(std::move(roots)) {}

bool ConfinedIoSystem::allowed(const char* path) const {
  if (roots_.empty()) return true;
  std::error_code ec;
  const fs::path real = fs::weakly_canonical(fs::absolute(path, ec), ec);
  const std::string r = ec ? std::string(path) : real.string();
  for (const auto& root : roots_)
    if (root == "/" || r == root || r.rfind(root + "/", 0) == 0) return true;
  const std::string entry = std::string(path) + (r == path ? "" : " (" + r + ")");
  if (std::find(refused_.begin(), refused_.end(), entry) == refused_.end()) refused_.push_back(entry);
  return false;
}

bool ConfinedIoSystem::Exists(const char* path) const { return allowed(path) && Assimp::DefaultIOSystem::Exists(path); }

Assimp::IOStream* ConfinedIoSystem::Open(const char* path, const char* mode) {
  if (!allowed(path)) return nullptr;
  Assimp::IOStream* s = Assimp::DefaultIOSystem::Open(path, mode);
  if (s) {
    std::error_code ec;
    const std::string real = fs::weakly_canonical(fs::absolute(path, ec), ec).string();
    if (std::find(opened_.begin(), opened_.end(), real) == opened_.end()) opened_.push_back(real);
  }
  return s;
}

}  // namespace tvsim
