// Model importers: URDF (urdfdom) and MJCF (MuJoCo's own compiler, when tvsim is built
// with it) -> MultibodySpec, with every element the model file holds that tvsim cannot
// represent reported as a named warning (or an error) at the model file's line. They are
// front ends like the scene reader: nothing after the SceneSpec knows where a body came
// from, except the manifest, which lists the imported files (SceneSpec::imports).
//
// The mapping and its limits are documented in scenes/README.md ("Imported models").
#pragma once

#include "tvsim/export.h"
#include <optional>
#include <string>
#include <vector>

#include "engine/spec/model_import.h"
#include "engine/spec/spec.h"

namespace tvsim {

// "urdf" (root <robot>), "mjcf" (root <mujoco>) or "" (anything else, e.g. a tvsim scene)
// by a look at the file's root element; "" when the file cannot be read.
std::string model_format(const std::string& path);

// True when this build can import MJCF (MuJoCo was found at configure time).
bool mjcf_available();

// One model file -> one multibody (the importer LoadOptions::import_model takes).
ModelImportResult import_model(const ModelImportRequest& request);
ModelImportResult import_urdf(const ModelImportRequest& request);
ModelImportResult import_mjcf(const ModelImportRequest& request);

// MJCF: the names of the top-level bodies that become multibodies (bodies of the world
// with a joint, or with mass); used to pick `root` and for bare models with several trees.
// *world_contact (when given): whether the world body has geoms that collide.
std::vector<std::string> mjcf_trees(const ModelImportRequest& request, bool* world_contact = nullptr);

// A bare model file run as a scene: the model's bodies (URDF: one; MJCF: every tree),
// passive under gravity (the MJCF's <option> timestep, gravity and integrator when it has
// them; its world's geoms as static geometry, and then contact), a camera that frames the
// model by its bounding box, plots of its joint positions and rates, every channel logged. Files are listed in files, with the hashes of the bytes the importer
// read in file_hashes ("" where it read none, e.g. a URDF's meshes: the caller hashes them).
struct ModelSceneOptions {
  double duration = 5.0;                  // [s]
  double dt = 1e-3;                       // [s] unless the model says otherwise (MJCF)
  std::optional<bool> collisions;         // unset: on for an MJCF whose world has geoms that collide
  std::optional<bool> fixed_base;         // unset: the model decides
  std::vector<std::string> package_path;
  std::vector<std::string> allowed_roots;
  // The initial state (the command line's --q0, --qd0, --key, --pos, --quat, --rpy,
  // --velocity, --angular-velocity: what <multibody> takes in a scene).
  std::string q0, qd0;                    // "joint:value ..." (engine/spec/initial_state.h)
  std::string key;                        // MJCF keyframe
  std::optional<Pose> place;              // composed with every tree's base pose
  std::optional<Vec3> velocity;           // [m/s] world frame, the floating base (one tree)
  std::optional<Vec3> angular_velocity;   // [rad/s] base axes
};
SceneSpec model_scene(const std::string& path, const ModelSceneOptions& options);

// The text `tvsim check` prints for imported models: per import the tree (links, joints,
// masses, limits) and every warning as "file:line: warning: <element>: [code] message".
TVSIM_API std::string import_report(const SceneSpec& spec);
std::string format_warning(const ImportWarningSpec& w);

// ROS_PACKAGE_PATH (':'-separated) as a list, empty when unset.
std::vector<std::string> ros_package_path();

}  // namespace tvsim
