// The other direction of "docs and checks cannot drift": every parameter a built-in
// controller or analytic model declares (and so documents in docs/parameters.md) is one
// its code actually asks for. Each shipped scene (with both twins where it has them), and
// a few variants for settings no scene uses, is built the way `tvsim check` builds it,
// with its parameters declared; the names the code asked for (ParamMap::asked) are
// collected per type and must cover the declarations.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>

#include "controllers/builtin.h"
#include "engine/analytic/model.h"
#include "engine/app/describe_cmd.h"
#include "engine/io/channel_table.h"
#include "engine/scene/load.h"
#include "engine/sim/build_world.h"
#include "engine/spec/spec.h"

namespace tvsim {
namespace {

namespace fs = std::filesystem;

struct Coverage {
  std::map<std::string, std::set<std::string>> asked;  // "controller pd" -> names
  std::vector<std::string> built;
};

void add_asked(Coverage& c, const std::string& key, const ParamMap& pm) {
  c.asked[key].insert(pm.asked().begin(), pm.asked().end());
}

// Builds what `tvsim check` builds and records what the code asked for. Extra parameters
// are set on the first controller (or on the analytic model when `on_model`).
void build(Coverage& cov, const std::string& scene, const std::map<std::string, std::string>& overrides,
           const std::map<std::string, std::string>& extra = {}, bool on_model = false) {
  LoadOptions opt;
  opt.overrides = overrides;
  SceneSpec spec = load_scene(scene, opt);
  if (!extra.empty()) {
    ParamMap& target = on_model ? spec.analytic->params : spec.controllers.front().params;
    for (const auto& [k, v] : extra) target.set(k, {v, target.loc()});
  }
  if (spec.physics.plant == PlantKind::Analytic && spec.analytic) {
    AnalyticSpec a = *spec.analytic;
    a.params.declare(analytic_model_params().at(a.model));
    SceneSpec scene_copy = spec;
    (void)analytic_models().at(a.model)(a, scene_copy);
    add_asked(cov, "analytic model " + a.model, a.params);
  }
  std::unique_ptr<World> world = build_world(spec);
  ChannelTable channels;
  world->declare_channels(channels);
  ControllerRegistry reg;
  register_builtin_controllers(reg);
  for (const ControllerSpec& cs : spec.controllers) {
    if (!reg.has(cs.type)) continue;  // a plugin's
    ParamMap pm = cs.params;
    pm.declare(reg.params(cs.type));
    auto ctl = reg.create(cs.type);
    ControllerContext ctx;
    ctx.name = cs.name;
    ctx.plant = cs.body.empty() ? world->plants().front() : world->plant(cs.body);
    ctx.params = &pm;
    ctx.channels = &channels;
    ctx.dt = spec.physics.dt;
    ctx.period = cs.period > 0 ? cs.period : spec.physics.dt;
    ctx.duration = spec.physics.duration;
    ctx.stop = [](RunStatus, const std::string&) {};
    ctl->init(ctx);
    pm.reject_unread();
    add_asked(cov, "controller " + cs.type, pm);
  }
  cov.built.push_back(scene);
}

TEST(ParamCoverage, EveryDeclaredParameterIsOneTheCodeAsksFor) {
  Coverage cov;
  const fs::path scenes = fs::path(TVSIM_SOURCE_DIR) / "scenes";
  for (const auto& e : fs::directory_iterator(scenes)) {
    if (e.path().extension() != ".xml") continue;
    const std::string scene = e.path().string();
    SceneSpec spec = load_scene(scene);
    build(cov, scene, {});
    if (spec.params.count("plant") && spec.analytic && !spec.bodies.empty()) {  // both twins
      build(cov, scene, {{"plant", "analytic"}});
      build(cov, scene, {{"plant", "bullet"}});
    }
  }
  // Every attitude law on the paper's plant, and on a genuine spacecraft.
  for (const char* law : {"sac", "adaptive_slotine_li", "pd_attitude", "computed_torque_attitude"}) {
    build(cov, (scenes / "paper_sac.xml").string(), {{"controller", law}});
    build(cov, (scenes / "spacecraft_transfer.xml").string(), {{"controller", law}});
  }
  // The test kit's rigid body (rigid_body model, constant_torque).
  build(cov, std::string(TVSIM_TEST_DIR) + "/kit/scenes/rigid_body_twins.xml", {});
  // Settings that no shipped scene uses.
  const std::string robust = (scenes / "single_link_robust.xml").string();
  const std::string taylor = (scenes / "single_link_taylor.xml").string();
  build(cov, robust, {}, {{"switch", "sat"}, {"boundary", "0.1"}});
  build(cov, taylor, {}, {{"switch", "sat"}, {"boundary", "0.1"}, {"khat0", "3"}, {"lhat0", "0"}});
  build(cov, taylor, {}, {{"I_poly", "0"}, {"d_poly", "0"}}, true);

  std::vector<std::string> missing;
  for (const DescribedType& t : builtin_types()) {
    if (!t.params || t.kind == "element") continue;
    const std::string key = t.kind + " " + t.name;
    const auto& asked = cov.asked[key];
    if (asked.empty()) {
      missing.push_back(key + ": no scene builds it");
      continue;
    }
    for (const ParamDecl& d : t.params->all()) {
      bool found = false;
      for (const auto& a : asked) found = found || d.matches(a) || d.name == a;
      if (!found) missing.push_back(key + ": '" + d.name + "' is declared but the code never asked for it");
    }
  }
  std::string all;
  for (const auto& m : missing) all += m + "\n";
  EXPECT_TRUE(missing.empty()) << all << "(over " << cov.built.size() << " builds)";
}

}  // namespace
}  // namespace tvsim
