// The shipped scenes' frames show what they are about: run each briefly through the run
// loop with the real renderer and count, in the segmentation images, the pixels of what
// the physics holds (particles, liquid in tanks and cups, slosh masses). Fails when any
// of them stops being drawn.
#include <filesystem>
#include <functional>
#include <string>

#include <gtest/gtest.h>

#include "controllers/builtin.h"
#include "engine/scene/load.h"
#include "engine/sim/simulation.h"
#include "tests/unit/render_helpers.h"

namespace tvsim {
namespace {

using namespace render_test;
namespace fs = std::filesystem;

const std::string kScenes = std::string(TVSIM_SOURCE_DIR) + "/scenes/";

// Runs `scene` for `duration` seconds with segmentation on every camera; returns the summary.
nlohmann::json run_briefly(const std::string& scene, double duration, const std::string& dir,
                           const std::vector<std::pair<std::string, std::string>>& set = {},
                           const std::function<void(SceneSpec&)>& edit = {}) {
  LoadOptions opt;
  for (const auto& [k, v] : set) opt.overrides[k] = v;
  SceneSpec spec = load_scene(kScenes + scene, opt);
  spec.physics.duration = duration;
  for (auto& c : spec.cameras) {
    c.segmentation = true;
    c.video = false;
  }
  if (edit) edit(spec);
  RunOptions ro;
  ro.out_dir = dir;
  ro.quiet = true;
  ro.frame_sink = FrameRecorder::factory();
  ControllerRegistry reg;
  register_builtin_controllers(reg);
  Simulation sim(spec, ro, &reg);
  const RunResult r = sim.run();
  EXPECT_EQ(r.status, RunStatus::Done) << r.reason;
  return r.summary;
}

// Pixels of drawable `name` in the last segmentation frame of `camera`.
long pixels_of(const nlohmann::json& summary, const std::string& dir, const std::string& camera, const std::string& name) {
  const auto& seg = summary["frames"]["segmentation"];
  if (!seg.contains(name)) {
    ADD_FAILURE() << "no segmentation colour for '" << name << "': " << seg.dump();
    return 0;
  }
  if (!summary["frames"]["cameras"].contains(camera)) {
    ADD_FAILURE() << "no camera '" << camera << "'";
    return 0;
  }
  const long frames = summary["frames"]["cameras"][camera]["frames"].get<long>();
  char stem[32];
  std::snprintf(stem, sizeof stem, "seg_%06ld.png", frames - 1);
  const PngImage img = read_png(dir + "/frames/" + camera + "/" + stem);
  return count_colour(img, seg[name].get<std::vector<int>>());
}

TEST(RenderScenes, PouringParticlesShowsTheParticlesAndTheBox) {
  const std::string dir = fresh_dir("scene_particles");
  // The scene's camera sees the box from the side (its walls label the pixels); a second
  // camera looks into the open box from above.
  const auto j = run_briefly("pouring_particles.xml", 0.2, dir, {}, [](SceneSpec& s) {
    CameraSpec top = s.cameras.at(0);
    top.name = "top";
    top.mode = CameraSpec::Mode::Fixed;
    top.body.clear();
    top.eye = Vec3(0.9, -0.25, 2.4);
    top.target = Vec3(0.92, 0, 1.45);
    top.segmentation = true;
    s.cameras.push_back(top);
  });
  EXPECT_GT(pixels_of(j, dir, "top", "arm_bt.water"), 300);
  EXPECT_GT(pixels_of(j, dir, "side", "arm_bt"), 300);  // the arm and the box's walls
}

TEST(RenderScenes, PouringOutflowShowsTheLiquidInTheCup) {
  const std::string dir = fresh_dir("scene_outflow");
  const auto j = run_briefly("pouring_outflow.xml", 0.2, dir);
  EXPECT_GT(pixels_of(j, dir, "side", "arm_bt.pour.liquid"), 300);
}

TEST(RenderScenes, SpacecraftInsideViewShowsTankLiquidAndSloshMasses) {
  const std::string dir = fresh_dir("scene_slosh");
  const auto j = run_briefly("spacecraft_slosh.xml", 1.0, dir);
  for (const char* n : {"sc.t1.liquid", "sc.t2.liquid", "sc.t1.p", "sc.t2.s"})
    EXPECT_GT(pixels_of(j, dir, "inside", n), 50) << n;
  EXPECT_EQ(j["frames"]["cameras"]["main"]["subject_out_of_view"], 0);
}

// The default scene's cameras keep the craft in view for the whole 150 s (it drifts some
// hundreds of metres during the burn). Frames shrunk to 160 x 120 every 2.5 s to keep the
// test short; the subject checks are in pixels of that size. The fixed eye the scene used
// before (look_at from 3 -3 2) loses it: the same check counts those frames.
TEST(RenderScenes, DefaultSceneKeepsTheCraftInViewForTheWholeRun) {
  const std::string dir = fresh_dir("scene_default");
  const auto j = run_briefly("spacecraft_slosh.xml", 150.0, dir, {}, [](SceneSpec& s) {
    CameraSpec old = s.cameras.at(0);
    old.name = "fixed_eye";
    old.mode = CameraSpec::Mode::LookAt;
    old.track = CameraSpec::Track::Origin;
    old.fit = 0;
    s.cameras.push_back(old);
    for (auto& c : s.cameras) {
      c.width = 160;
      c.height = 120;
      c.period = 2.5;
      c.segmentation = false;
      c.overlays.set("msaa", {"1", {}});
      c.overlays.set("shadows", {"false", {}});
    }
  });
  const auto& cams = j["frames"]["cameras"];
  EXPECT_EQ(cams["main"]["frames"], 61);
  EXPECT_EQ(cams["main"]["subject_out_of_view"], 0);
  EXPECT_EQ(cams["main"]["subject_too_small"], 0);
  EXPECT_EQ(cams["main"]["blank_frames"], 0);
  EXPECT_EQ(cams["inside"]["empty_frames"], 0);  // the tanks stay in the cut-away view
  EXPECT_GT(cams["fixed_eye"]["subject_too_small"].get<long>() + cams["fixed_eye"]["subject_out_of_view"].get<long>(), 10);
}

}  // namespace
}  // namespace tvsim
