// The plugin test kit (tvsim/testing.h), used the way a plugin author uses it: this file
// includes only <tvsim/testing.h> and GoogleTest, and links tvsim::testing (libtvsim).
#include <tvsim/testing.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace tt = tvsim::testing;
using ::testing::HasSubstr;

namespace {

const std::string kScenes = std::string(TVSIM_SOURCE_DIR) + "/scenes/";
const std::string kFixture = std::string(TVSIM_TEST_DIR) + "/kit/scenes/rigid_body_twins.xml";

// A body torque about the world... body z axis, constant: tau = (0, 0, torque).
class BodyTorque : public tvsim::Controller {
 public:
  void init(tvsim::ControllerContext& ctx) override {
    torque_ = ctx.params->number("torque");
    ctx.channels->add(ctx.name + ".calls", "", [this] { return double(calls_); });
  }
  void update(double, tvsim::Plant& plant) override {
    ++calls_;
    plant.set_base_torque(tvsim::Vec3(0, 0, torque_));
  }
  void finish(tvsim::Metrics& m) override { m.set("ctl.calls", double(calls_), ""); }

 private:
  double torque_ = 0.0;
  long calls_ = 0;
};

tvsim::ControllerFactory body_torque() {
  return [] { return std::make_unique<BodyTorque>(); };
}

// The torque-free body conserves its world angular momentum and its energy: the kit's
// drift() against a conserved quantity, on both twins; and the twins agree.
TEST(TestKit, TorqueFreeBodyConservesMomentumAndEnergyOnBothTwins) {
  tt::Scenario s(kFixture);
  s.controller("ctl", body_torque(), {{"torque", "0"}});
  const tt::RunResult a = s.plant("analytic").run();
  const tt::RunResult b = s.plant("bullet").run();
  ASSERT_TRUE(a.ok()) << a.reason;
  ASSERT_TRUE(b.ok()) << b.reason;
  EXPECT_EQ(a.history.size(), 201u);  // t = 0, 0.01, ..., 2 s (decimation 10)
  EXPECT_DOUBLE_EQ(a.history.time().back(), 2.0);
  for (const char* c : {"body.L.x", "body.L.y", "body.L.z", "body.energy"}) {
    const tt::ChannelDiff d = tt::drift(a.history, c);
    EXPECT_LT(d.max_abs, 1e-9 * std::max(1.0, d.scale)) << c;
  }
  // The Bullet floating base holds the same, and integrates the same motion.
  const tt::History bh = b.history.renamed("body_bt.", "body.");
  for (const char* c : {"body.L.x", "body.L.y", "body.L.z", "body.energy"})
    EXPECT_LT(tt::drift(bh, c).max_abs, 1e-9) << c;
  const tt::Comparison cmp = tt::compare(a.history, bh, {"body.L.*", "body.energy"});
  EXPECT_EQ(cmp.channels.size(), 4u);
  EXPECT_LT(cmp.max_abs(), 1e-9) << cmp.report();
  // The spin is not trivial: L is not along a principal axis, so the body axes tumble.
  EXPECT_GT(tt::drift(a.history, "body.wx").max_abs, 0.02);
  EXPECT_EQ(a.metric("ctl.calls"), 2001.0);  // every step from t = 0 to 2 s
}

// A body spinning about its principal z axis under a constant torque about that axis
// stays on it: wz(t) = wz(0) + torque t / Izz, E(t) = Izz wz(t)^2 / 2 (closed forms).
TEST(TestKit, ConstantTorqueAboutAPrincipalAxisAgainstItsClosedForm) {
  const double Izz = 4.0, w0 = 0.5, torque = 0.2;
  for (const char* plant : {"analytic", "bullet"}) {
    SCOPED_TRACE(plant);
    tt::Scenario s(kFixture);
    s.controller("ctl", body_torque(), {{"torque", "0.2"}}).set("w0", "0 0 0.5").plant(plant);
    const tt::RunResult r = s.run();
    ASSERT_TRUE(r.ok()) << r.reason;
    const tt::History h = r.history.renamed("body_bt.base.", "body.").renamed("body_bt.", "body.");
    const auto wz = [&](double t) { return w0 + torque * t / Izz; };
    const tt::ChannelDiff dw = tt::against(h, "body.wz", wz);
    const tt::ChannelDiff de = tt::against(h, "body.energy", [&](double t) { return 0.5 * Izz * wz(t) * wz(t); });
    EXPECT_LT(dw.max_abs, 1e-12) << dw.max_abs;
    EXPECT_LT(de.max_abs, 1e-12) << de.max_abs;
    EXPECT_NEAR(dw.scale, wz(2.0), 1e-12);  // the reference's size: wz grew from 0.5 to 0.6 rad/s
    EXPECT_LT(tt::against(h, "body.wx", [](double) { return 0.0; }).max_abs, 1e-12);
  }
}

// Linear interpolation of b at a's times: for a sine sampled every h, the error is at
// most h^2/8 max|f''| = h^2 w^2 / 8.
TEST(TestKit, CompareInterpolatesTheSecondHistoryWithinTheLinearInterpolationBound) {
  const double w = 3.0, ha = 0.001, hb = 0.01;
  tt::History a, b;
  a.add_channel("x", "m");
  b.add_channel("x", "m");
  for (int i = 0; i <= 2000; ++i) a.append(i * ha, {std::sin(w * i * ha)});
  for (int i = 0; i <= 200; ++i) b.append(i * hb, {std::sin(w * i * hb)});
  const tt::Comparison c = tt::compare(a, b);
  const double bound = hb * hb * w * w / 8.0;
  EXPECT_LE(c["x"].max_abs, bound);
  EXPECT_GT(c["x"].max_abs, 0.5 * bound);  // and it is that error, not something smaller by accident
  EXPECT_EQ(c["x"].samples, 2001u);
  // Against the closed form directly, a's own samples are exact.
  EXPECT_LT(tt::against(a, "x", [w](double t) { return std::sin(w * t); }).max_abs, 1e-15);
  // A window, and an offset that compare() sees.
  tt::History shifted = tt::derived(a, "x", "m", [](const auto& ch) { return ch("x") + 0.25; });
  const tt::Comparison d = tt::compare(shifted, a, {{"x"}, 0.5, 1.5});
  EXPECT_NEAR(d["x"].max_abs, 0.25, 1e-12);
  EXPECT_NEAR(d["x"].rms, 0.25, 1e-12);
  EXPECT_DOUBLE_EQ(d.t_begin, 0.5);
  EXPECT_DOUBLE_EQ(d.t_end, 1.5);
  EXPECT_THROW(tt::compare(a, b, {"y*"}), std::invalid_argument);
}

// The kit records where the log samples: its history equals the log.csv the same run writes.
// The history of a run with a run directory holds the numbers of its log.csv.
void expect_history_equals_log(tt::Scenario s, const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/" + name;
  std::filesystem::remove_all(dir);
  const tt::RunResult r = s.out_dir(dir).run();
  ASSERT_TRUE(r.ok()) << r.reason;
  std::ifstream in(dir + "/log.csv");
  ASSERT_TRUE(in.good());
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream hs(line);
  for (std::string h; std::getline(hs, h, ',');) header.push_back(h);
  ASSERT_EQ(header.size(), r.history.channels().size() + 1);
  EXPECT_EQ(header[0], "time");
  for (size_t i = 0; i < r.history.channels().size(); ++i) EXPECT_EQ(header[i + 1], r.history.channels()[i]);
  size_t row = 0;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::string cell;
    std::getline(ls, cell, ',');
    ASSERT_LT(row, r.history.size());
    EXPECT_EQ(std::stod(cell), r.history.time()[row]);
    for (const auto& c : r.history.channels()) {
      std::getline(ls, cell, ',');
      EXPECT_EQ(std::stod(cell), r.history[c][row]) << c << " at row " << row;
    }
    ++row;
  }
  EXPECT_EQ(row, r.history.size());
  std::filesystem::remove_all(dir);
}

TEST(TestKit, HistoryEqualsTheRunDirectoryLog) {
  tt::Scenario s(kFixture);
  s.controller("ctl", body_torque(), {{"torque", "0.2"}}).duration(0.5);
  expect_history_equals_log(s, "tvsim_kit_log");
}

// The single link's Bullet twin logs the prescribed-motion force (the force of the last
// stage the physics evaluated) before the joint-space disturbance, whose probe of the
// dynamics moves it: a history read apart from the log's own read would differ.
TEST(TestKit, HistoryEqualsTheRunDirectoryLogWhereASecondReadDiffers) {
  tt::Scenario s(kScenes + "single_link_taylor.xml");
  s.plant("bullet").set("period", "0.002").duration(0.2);
  expect_history_equals_log(s, "tvsim_kit_log_bullet");
}

// Bad input is reported like `tvsim check` reports it: the file, the line, the element.
TEST(TestKit, BadInputNamesTheSceneLine) {
  tt::Scenario s(kFixture);
  tvsim::ParamDecls decls("a body torque");
  decls.required("torque", tvsim::ParamType::Number, "N m", "about body z");
  s.controller("ctl", body_torque(), {{"Torque", "1"}}, decls);
  try {
    s.run();
    FAIL();
  } catch (const tvsim::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("rigid_body_twins.xml:17: error: <controller>: unknown parameter 'Torque'"));
    EXPECT_THAT(e.what(), HasSubstr("did you mean 'torque'?"));
  }
  EXPECT_THROW(tt::Scenario(kFixture).set("no_such_param", "1").run(), tvsim::InputError);
  EXPECT_THROW(tt::Scenario(kFixture).controller("nope", body_torque()).run(), tvsim::InputError);
  EXPECT_THROW(tt::Scenario(kFixture).record({"nothing.*"}).run(), tvsim::InputError);
}

// A run that fails returns its status, its reason and the history up to the failure.
class Diverge : public tvsim::Controller {
 public:
  void init(tvsim::ControllerContext&) override {}
  void update(double t, tvsim::Plant& plant) override {
    plant.set_base_torque(tvsim::Vec3::Constant(t >= 0.3 ? std::numeric_limits<double>::infinity() : 0.0));
  }
};

TEST(TestKit, AFailedRunKeepsItsHistory) {
  tt::Scenario s(kFixture);
  s.controller("ctl", [] { return std::make_unique<Diverge>(); });
  const tt::RunResult r = s.run();
  EXPECT_EQ(r.status, "failed");
  EXPECT_THAT(r.reason, HasSubstr("non-finite"));
  EXPECT_NEAR(r.time, 0.301, 1e-12);
  EXPECT_GE(r.history.time().back(), 0.3);
  EXPECT_THROW(r.metric("nope"), std::out_of_range);
}

// The seed-001 single link: a built-in baseline swapped in by type, on both twins, which
// agree (the Bullet twin's inertia comes from a sliding mass).
TEST(TestKit, BuiltinBaselineOnTheSingleLinkTwinsAgrees) {
  // The twins model Coulomb friction differently at a reversal (eq. 21's fc sgn(qd); the
  // Bullet joint sticks with qd = 0 while the other torques stay within fc), so they are
  // compared without it.
  tt::Scenario s(kScenes + "single_link_taylor.xml");
  s.set("fc", "0").duration(1.0).controller("ctl", "pd",
                             {{"Kp", "400"}, {"Kd", "40"}, {"amplitude", "0.5"}, {"frequency", "0.5"}});
  s.record({"link*", "ctl.*"});
  const tt::RunResult a = s.plant("analytic").run();
  const tt::RunResult b = s.plant("bullet").run();
  ASSERT_TRUE(a.ok() && b.ok()) << a.reason << b.reason;
  // The twins' channels: link.q1 (analytic) and link_bt.joint1.q (Bullet, by joint name).
  const tt::History bh = b.history.renamed({{"link_bt.joint1.q", "link.q1"}, {"link_bt.joint1.qd", "link.qd1"}});
  const tt::Comparison c = tt::compare(a.history, bh, {"link.q1", "link.qd1", "ctl.e1"});
  EXPECT_LT(c.max_abs(), 1e-6) << c.report();
  EXPECT_GT(a.metric("ctl.e1_rms"), 1e-3);  // PD without a model does track, but not well
  EXPECT_NEAR(a.metric("ctl.e1_rms"), b.metric("ctl.e1_rms"), 1e-6);
}

TEST(TestKit, InstalledScenesAreFound) {
  ASSERT_FALSE(tt::Scenario::data_dir().empty());
  EXPECT_TRUE(std::filesystem::exists(tt::Scenario::installed("single_link_taylor.xml").scene_file()));
}

// A shipped scene copied into the test's own folder (to change it) still finds its meshes,
// and set() reaches the built-in settings as --set does: 0.1 s at dt = 5 ms is 20 steps.
TEST(TestKit, ACopiedShippedSceneRunsWithBuiltInSettings) {
  const auto dir = std::filesystem::temp_directory_path() / "kit_copied_scene";  // the process's own
  std::filesystem::create_directories(dir);
  const auto copy = dir / "my_transfer.xml";
  std::filesystem::copy_file(kScenes + "spacecraft_transfer.xml", copy,
                             std::filesystem::copy_options::overwrite_existing);
  tt::Scenario s(copy.string());
  s.set("physics.dt", "0.005").set("physics.duration", "0.1");
  const tt::RunResult r = s.run();
  EXPECT_TRUE(r.ok()) << r.reason;
  EXPECT_EQ(r.steps, 20);
  EXPECT_DOUBLE_EQ(r.time, 0.1);
}

}  // namespace

namespace {

// A plugin library loaded by a scene in the test's own process: its declared parameters
// are checked (a misspelt name is an error at its line), and the controller runs.
TEST(TestKit, PluginLibraryInTheSceneIsLoadedAndItsDeclarationsChecked) {
  const std::string scene = std::string(TVSIM_TEST_DIR) + "/kit/scenes/plugin_typo.xml";
  const std::string lib = TVSIM_EXAMPLE_PLUGIN;
  tt::Scenario bad(scene);
  const std::string dir = lib.substr(0, lib.rfind('/'));
  bad.set("plugin", lib).allow_root(dir);
  try {
    bad.run();
    FAIL();
  } catch (const tvsim::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("plugin_typo.xml:15: error: <controller>: unknown parameter 'dampng'"));
  }
  tt::Scenario good(scene);
  good.set("plugin", lib).set("name", "damping").allow_root(dir).record({"ctl.*", "pendulum.*"});
  const tt::RunResult r = good.run();
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_EQ(r.history["ctl.calls"].back(), 21.0);  // t = 0, 0.005, ..., 0.1 s
}

}  // namespace
