// The interface between a scene reader and a model importer (engine/import): a scene's
// <multibody name="arm" urdf="arm.urdf"/> asks for a model file to be turned into a
// MultibodySpec. The reader resolves the file, passes a request to the importer it was
// given (LoadOptions::import_model) and splices the result into the scene. Plain data: the
// reader never sees URDF or MJCF and the importer never sees the scene's XML.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "engine/spec/spec.h"

namespace tvsim {

struct ModelImportRequest {
  std::string file;                        // the model file (resolved, readable)
  std::string format;                      // "urdf" or "mjcf"
  std::string name;                        // the multibody's name in the scene
  std::string root;                        // MJCF: the top-level body to take ("" = the only tree)
  std::optional<bool> fixed_base;          // base="fixed|floating"; unset = the model decides
  bool collisions = false;                 // import collision geometry (contact: Bullet stepping)
  std::vector<std::string> package_path;   // roots searched for package://NAME/... URIs
  std::vector<std::string> allowed_roots;  // meshes must resolve under these (empty = anywhere)
  std::string key;                         // MJCF: the keyframe (name, or index) the state starts from; "" = qpos0
  SourceLoc key_loc;                       // where key was given
  bool world = true;                       // MJCF: import the world body's geoms (ModelImportResult::world_*)
  SourceLoc loc;                           // the scene element asking for it
};

struct ModelImportResult {
  MultibodySpec body;                      // loc and name as in the request
  ImportSpec record;                       // files read and warnings
  std::optional<PhysicsSpec> physics;      // what the model file says of time step, gravity, integrator
  // MJCF: the world body's geoms (a floor, walls), in world coordinates of the model:
  // those that collide (with collisions on) and those only drawn.
  std::vector<GeometrySpec> world_collisions, world_visuals;
};

using ModelImporter = std::function<ModelImportResult(const ModelImportRequest&)>;

}  // namespace tvsim
