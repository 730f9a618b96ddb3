#include "engine/app/import_cmd.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tvsim/error.h"
#include "engine/import/import.h"
#include "engine/spec/initial_state.h"
#include "engine/core/sha256.h"

namespace tvsim {

void add_importer(LoadOptions& options, const ModelArgs& args) {
  options.import_model = import_model;
  options.package_path = args.package_path;
  for (const auto& p : ros_package_path()) options.package_path.push_back(p);
}

SceneSpec load_scene_or_model(const std::string& path, const LoadOptions& options, const ModelArgs& args) {
  if (model_format(path).empty()) {
    if (args.any_model_option())
      throw InputError({}, "tvsim",
                       "--base, --collisions, --q0, --qd0, --key, --pos, --quat, --rpy, --velocity and "
                       "--angular-velocity apply to a bare model file (URDF, MJCF); in a scene, write them on its "
                       "<multibody>");
    return load_scene(path, options);
  }
  if (!options.overrides.empty())
    throw InputError({}, "--set", "a bare model file declares no parameters; write a scene to set any");
  ModelSceneOptions mo;
  mo.package_path = options.package_path;
  mo.allowed_roots = options.allowed_roots;
  mo.fixed_base = args.fixed_base;
  mo.collisions = args.collisions;
  mo.q0 = args.q0;
  mo.qd0 = args.qd0;
  mo.key = args.key;
  auto vec3 = [](const std::string& text, const char* opt) {
    const std::vector<double> v = parse_numbers(text, 3, {}, opt, opt);
    return Vec3(v[0], v[1], v[2]);
  };
  if (!args.pos.empty() || !args.quat.empty() || !args.rpy.empty()) {
    if (!args.quat.empty() && !args.rpy.empty()) throw InputError({}, "--rpy", "give either --quat or --rpy, not both");
    Pose p;
    if (!args.pos.empty()) p.p = vec3(args.pos, "--pos");
    if (!args.quat.empty()) {
      const std::vector<double> q = parse_numbers(args.quat, 4, {}, "--quat", "--quat");
      const Quat Q(q[0], q[1], q[2], q[3]);
      if (!(std::fabs(Q.norm() - 1.0) <= 1e-3))
        throw InputError({}, "--quat", "option '--quat': a quaternion w x y z whose norm is within 1e-3 of 1");
      p.q = Q.normalized();
    }
    if (!args.rpy.empty()) {
      const Vec3 a = vec3(args.rpy, "--rpy");
      p.q = (Eigen::AngleAxisd(a[2], Vec3::UnitZ()) * Eigen::AngleAxisd(a[1], Vec3::UnitY()) *
             Eigen::AngleAxisd(a[0], Vec3::UnitX())).normalized();
    }
    mo.place = p;
  }
  if (!args.velocity.empty()) mo.velocity = vec3(args.velocity, "--velocity");
  if (!args.angular_velocity.empty()) mo.angular_velocity = vec3(args.angular_velocity, "--angular-velocity");
  SceneSpec spec = model_scene(path, mo);
  spec.file_hashes.resize(spec.files.size());
  for (size_t k = 0; k < spec.files.size(); ++k) {
    if (!spec.file_hashes[k].empty()) continue;  // hashed by the importer as it read the file
    const std::string& f = spec.files[k];
    std::error_code ec;
    if (!std::filesystem::is_regular_file(f, ec)) throw InputError({}, "import", "cannot read '" + f + "'");
    std::ifstream in(f, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    if (!in && !in.eof()) throw InputError({}, "import", "cannot read '" + f + "'");
    spec.file_hashes[k] = sha256_hex(ss.str());
  }
  return spec;
}

std::string import_warnings(const SceneSpec& spec) {
  std::string out;
  for (const auto& rec : spec.imports)
    for (const auto& w : rec.warnings) out += format_warning(w) + "\n";
  return out;
}

}  // namespace tvsim
