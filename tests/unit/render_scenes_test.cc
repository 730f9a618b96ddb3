// The shipped scenes' frames show what they are about: run each briefly through the run
// loop with the real renderer and count, in the segmentation images, the pixels of what
// the physics holds (particles, liquid in tanks and cups, slosh masses). Fails when any
// of them stops being drawn.
#include <filesystem>
#include <functional>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "controllers/builtin.h"
#include "engine/render/plot.h"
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

// Every shipped scene's every camera frames its subject: in the first frame (t = 0),
// drawn without the floor and the text overlays, what is drawn (every pixel unlike the
// camera's background) spans a sensible part of the image, 35 % to 97 % of its width or
// height, and none of it touches the image's edges (a box at the top edge, a cup cut
// off). The floor is checked apart: it takes at most 55 % of the full frame. Each scene
// runs for one step.
TEST(RenderScenes, EveryShippedCameraFramesItsSubject) {
  constexpr double kMinExtent = 0.35, kMaxExtent = 0.97, kMaxFloor = 0.55;
  constexpr int kBorder = 2;  // [px] the edge rows and columns
  int cameras = 0;
  for (const auto& e : fs::directory_iterator(kScenes)) {
    if (e.path().extension() != ".xml") continue;
    const std::string scene = e.path().filename().string();
    if (load_scene(e.path().string()).cameras.empty()) continue;
    const std::string stem = e.path().stem().string();
    const std::string bare = fresh_dir("framing_" + stem), full = fresh_dir("framing_full_" + stem);
    const auto one_step = [](SceneSpec& s) {
      s.physics.duration = s.physics.dt;
      for (auto& c : s.cameras)
        for (const char* o : {"time", "fuel", "particles", "payload"}) c.overlays.set(o, {"false", {}});
    };
    const auto j = run_briefly(scene, 0.0, bare, {}, [&](SceneSpec& s) {
      one_step(s);
      s.statics.clear();
      s.static_visuals.clear();
    });
    const auto jf = run_briefly(scene, 0.0, full, {}, one_step);
    const SceneSpec spec = load_scene(e.path().string());
    for (const auto& cs : spec.cameras) {
      ++cameras;
      const std::string what = scene + " camera '" + cs.name + "'";
      const PngImage im = read_png(bare + "/frames/" + cs.name + "/000000.png");
      const int bg[3] = {int(std::lround(255 * cs.background.x())), int(std::lround(255 * cs.background.y())),
                         int(std::lround(255 * cs.background.z()))};
      int x0 = im.width, x1 = -1, y0 = im.height, y1 = -1;
      long edge = 0;
      for (int y = 0; y < im.height; ++y)
        for (int x = 0; x < im.width; ++x) {
          const std::uint8_t* p = px(im, x, y);
          if (std::abs(p[0] - bg[0]) + std::abs(p[1] - bg[1]) + std::abs(p[2] - bg[2]) <= 6) continue;
          x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
          edge += x < kBorder || y < kBorder || x >= im.width - kBorder || y >= im.height - kBorder;
        }
      const double extent = std::max(double(x1 - x0 + 1) / im.width, double(y1 - y0 + 1) / im.height);
      EXPECT_GE(extent, kMinExtent) << what << ": the subject spans " << 100 * extent << " % of the image";
      EXPECT_LE(extent, kMaxExtent) << what << ": the subject spans " << 100 * extent << " % of the image";
      EXPECT_EQ(edge, 0) << what << ": " << edge << " subject pixels on the image's edges";
      // The floor: pixels the full frame draws where the bare one shows background.
      const PngImage fl = read_png(full + "/frames/" + cs.name + "/000000.png");
      long floor = 0;
      for (int y = 0; y < im.height; ++y)
        for (int x = 0; x < im.width; ++x) {
          const std::uint8_t *p = px(im, x, y), *q = px(fl, x, y);
          const bool bare_bg = std::abs(p[0] - bg[0]) + std::abs(p[1] - bg[1]) + std::abs(p[2] - bg[2]) <= 6;
          const bool full_bg = std::abs(q[0] - bg[0]) + std::abs(q[1] - bg[1]) + std::abs(q[2] - bg[2]) <= 6;
          floor += bare_bg && !full_bg;
        }
      const double floor_share = double(floor) / (double(im.width) * im.height);
      EXPECT_LE(floor_share, kMaxFloor) << what << ": the floor is " << 100 * floor_share << " % of the frame";
      std::printf("%s: subject spans %.0f %% (x %d..%d, y %d..%d of %d x %d), floor %.0f %%\n", what.c_str(),
                  100 * extent, x0, x1, y0, y1, im.width, im.height, 100 * floor_share);
    }
    (void)j;
    (void)jf;
  }
  EXPECT_GE(cameras, 8);
}

// Every shipped scene's plots show what their titles and labels say, whichever plant the
// scene runs on. Each scene runs for a few steps on each plant it offers (plant=analytic
// and plant=bullet when it declares both an analytic plant and a multibody), its plots are
// drawn, and what each figure drew (its panels, one per unit, and their channels) is read
// back from the plot's layout data:
//  - a figure whose scene gives it a y label ("rad") draws one panel: its channels share
//    one unit (a glob like arm*.q* for "Joint angles" also took the rates, arm.qd1 [rad/s]);
//  - a figure draws the same units, with as many curves of each, on every plant (the
//    Bullet twin's extra joints, a slider's position [m], are not "angular position");
//  - no channel is drawn twice (two patterns of a plot that match it, link*.q* link*.qd*).
TEST(RenderScenes, EveryShippedPlotShowsOneQuantityPerLabelOnEveryPlant) {
  int figures = 0;
  for (const auto& e : fs::directory_iterator(kScenes)) {
    if (e.path().extension() != ".xml") continue;
    const std::string scene = e.path().filename().string();
    const SceneSpec spec = load_scene(e.path().string());
    if (spec.plots.empty()) continue;
    std::vector<std::string> plants = {""};
    if (spec.params.count("plant")) {
      LoadOptions a, b;
      a.overrides["plant"] = "analytic";
      b.overrides["plant"] = "bullet";
      const SceneSpec sa = load_scene(e.path().string(), a);
      if (sa.analytic && !sa.bodies.empty()) plants = {"analytic", "bullet"};
    }
    // figure name -> unit -> curves, per plant
    std::vector<std::map<std::string, std::map<std::string, int>>> shown;
    for (const auto& plant : plants) {
      const std::string what = scene + (plant.empty() ? "" : " (plant=" + plant + ")");
      const std::string dir = fresh_dir("plots_" + e.path().stem().string() + (plant.empty() ? "" : "_" + plant));
      std::vector<std::pair<std::string, std::string>> set;
      if (!plant.empty()) set.push_back({"plant", plant});
      run_briefly(scene, 0.0, dir, set, [](SceneSpec& s) {
        s.physics.duration = 20 * s.physics.dt;
        s.log.decimation = 1;
        s.cameras.clear();
      });
      std::vector<FigureDrawn> drawn;
      PlotRequest req;
      req.width = 400;
      req.height = 300;
      req.out_dir = dir + "/plots";
      plot_runs({dir}, req, &drawn);
      EXPECT_EQ(drawn.size(), spec.plots.size()) << what;
      auto& mine = shown.emplace_back();
      for (std::size_t i = 0; i < drawn.size() && i < spec.plots.size(); ++i) {
        const PlotSpec& ps = spec.plots[i];
        const FigureDrawn& fd = drawn[i];
        ++figures;
        std::string panels;
        for (const auto& p : fd.panels) {
          panels += " [" + p.unit + ":";
          for (const auto& c : p.channels) panels += " " + c;
          panels += "]";
          mine[ps.name][p.unit] = int(p.channels.size());
          for (std::size_t a = 0; a < p.channels.size(); ++a)
            for (std::size_t b = 0; b < a; ++b)
              EXPECT_NE(p.channels[a], p.channels[b]) << what << ": plot '" << ps.name << "' draws " << p.channels[a] << " twice";
        }
        if (!ps.ylabel.empty()) {
          EXPECT_EQ(fd.panels.size(), 1u) << what << ": plot '" << ps.name << "' (\"" << ps.title << "\", ylabel \""
                                          << ps.ylabel << "\") at line " << ps.loc.line << " draws" << panels;
        }
        std::printf("%s: %s:%s\n", what.c_str(), ps.name.c_str(), panels.c_str());
      }
    }
    for (std::size_t k = 1; k < shown.size(); ++k)
      for (const auto& [name, units] : shown[0]) {
        std::string a, b;
        for (const auto& [u, n] : units) a += " " + std::to_string(n) + " x [" + u + "]";
        for (const auto& [u, n] : shown[k][name]) b += " " + std::to_string(n) + " x [" + u + "]";
        EXPECT_EQ(a, b) << scene << ": plot '" << name << "' draws" << a << " on plant=" << plants[0] << " but" << b
                        << " on plant=" << plants[k];
      }
  }
  EXPECT_GE(figures, 60);
}

}  // namespace
}  // namespace tvsim
