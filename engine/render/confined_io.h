// The file system assimp reads a mesh through: the mesh file and its side files (a glTF's
// buffers and images, an OBJ's mtllib, COLLADA's textures) open only when they lie, after
// symbolic links are resolved, under the scene's allowed roots (the ones its includes,
// meshes and plugins are held to). Any other path is refused, and remembered so that the
// load fails with a message that names it, instead of assimp reading ../outside/... .
#pragma once

#include <string>
#include <vector>

#include <assimp/DefaultIOSystem.h>

namespace tvsim {

class ConfinedIoSystem : public Assimp::DefaultIOSystem {
 public:
  // roots: canonical directories; empty = no restriction.
  explicit ConfinedIoSystem(std::vector<std::string> roots);

  bool Exists(const char* path) const override;
  Assimp::IOStream* Open(const char* path, const char* mode = "rb") override;

  // The paths refused so far (as assimp asked for them, and where they resolve).
  const std::vector<std::string>& refused() const { return refused_; }
  // The files opened so far (real paths, each once): the mesh and its side files.
  const std::vector<std::string>& opened() const { return opened_; }

 private:
  bool allowed(const char* path) const;
  std::vector<std::string> roots_;
  mutable std::vector<std::string> refused_;
  std::vector<std::string> opened_;
};

}  // namespace tvsim
