#include "engine/app/import_cmd.h"

#include <fstream>
#include <sstream>

#include "tvsim/error.h"
#include "engine/import/import.h"
#include "engine/scene/sha256.h"

namespace tvsim {

void add_importer(LoadOptions& options, const ModelArgs& args) {
  options.import_model = import_model;
  options.package_path = args.package_path;
  for (const auto& p : ros_package_path()) options.package_path.push_back(p);
}

SceneSpec load_scene_or_model(const std::string& path, const LoadOptions& options, const ModelArgs& args) {
  if (model_format(path).empty()) return load_scene(path, options);
  if (!options.overrides.empty())
    throw InputError({}, "--set", "a bare model file declares no parameters; write a scene to set any");
  ModelSceneOptions mo;
  mo.package_path = options.package_path;
  mo.allowed_roots = options.allowed_roots;
  mo.fixed_base = args.fixed_base;
  SceneSpec spec = model_scene(path, mo);
  for (const auto& f : spec.files) {
    std::ifstream in(f, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    if (!in && !in.eof()) throw InputError({}, "import", "cannot read '" + f + "'");
    spec.file_hashes.push_back(sha256_hex(ss.str()));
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
