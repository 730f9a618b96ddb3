// What `run` and `check` share with the other front ends (the Python module), so that
// each reads a scene and validates a run exactly as the command does. Public to the front
// ends: exported from libtvsim.so (tvsim/export.h).
#pragma once

#include "tvsim/export.h"
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/app/import_cmd.h"
#include "engine/scene/load.h"
#include "engine/sim/simulation.h"
#include "tvsim/controller.h"

namespace tvsim {

// The load options of a scene: its overrides (--set), its directory, the data directory's
// scenes and assets and the extra roots (--allow-root) as allowed roots, the URDF and MJCF
// importer. InputError when a text is not valid UTF-8.
TVSIM_API LoadOptions scene_load_options(const std::string& scene, const std::map<std::string, std::string>& overrides,
                               const std::vector<std::string>& allow_roots, const ModelArgs& model = {});
// The options both validate with (cameras checked by the renderer's checker; the plots'
// channels must be logged when `plots`), so that check accepts exactly what run starts.
TVSIM_API RunOptions validation_options(bool frames, bool plots);
// run's drawing of the scene's plots after a run that is done (RunOptions::post_run).
TVSIM_API std::function<nlohmann::json(const std::string& dir)> plots_after_run(const std::string& out, bool quiet);
// The scene's files as read (each checked against the hash the reader recorded), for the
// run directory's scene/ copy, and the plugins and meshes the run reads, for the manifest.
TVSIM_API std::vector<RunFileCopy> scene_copies(const SceneSpec& spec);
TVSIM_API std::vector<RunInput> run_inputs(const SceneSpec& spec);
// The built-in controllers.
TVSIM_API ControllerRegistry builtin_registry();

}  // namespace tvsim
