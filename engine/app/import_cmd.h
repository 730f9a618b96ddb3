// The command line's face of engine/import: a scene or a bare model file (URDF, MJCF) as
// a SceneSpec, and what `check` and `run` print about imported models.
#pragma once

#include "tvsim/export.h"
#include <optional>
#include <string>

#include "engine/scene/load.h"
#include "engine/spec/spec.h"

namespace tvsim {

struct ModelArgs {
  std::vector<std::string> package_path;   // --package-path (ROS_PACKAGE_PATH is appended)
  std::optional<bool> fixed_base;          // --base fixed|floating for a bare model
  std::optional<bool> collisions;          // --collisions true|false for a bare model
  // A bare model's initial state and placement: what <multibody> takes in a scene
  // (--q0 "joint:value ...", --qd0, --key NAME, --pos "x y z", --quat "w x y z",
  // --rpy "r p y", --velocity "vx vy vz", --angular-velocity "wx wy wz").
  std::string q0, qd0, key, pos, quat, rpy, velocity, angular_velocity;
  bool any_model_option() const {
    return fixed_base || collisions || !q0.empty() || !qd0.empty() || !key.empty() || !pos.empty() || !quat.empty() ||
           !rpy.empty() || !velocity.empty() || !angular_velocity.empty();
  }
};

// Fills the importer and the package path into scene load options.
void add_importer(LoadOptions& options, const ModelArgs& args);

// A tvsim scene (load_scene) or, when the file is a URDF or MJCF model, its default scene
// (engine/import's model_scene) with the files' hashes.
TVSIM_API SceneSpec load_scene_or_model(const std::string& path, const LoadOptions& options, const ModelArgs& args);

// Every import warning, one per line (for run's start on stderr).
std::string import_warnings(const SceneSpec& spec);

}  // namespace tvsim
