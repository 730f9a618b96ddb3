// What the run loop writes and how it reports failures to write: the log on a full device,
// JSON files that cannot be written, frames that cannot be written, the run directory's
// lock, metrics without samples, and the one number parser.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "controllers/basic/tracking.h"
#include "controllers/builtin.h"
#include "engine/io/csv_log.h"
#include "engine/io/io_error.h"
#include "engine/io/json_file.h"
#include "engine/scene/load.h"
#include "engine/sim/run_directory.h"
#include "engine/sim/simulation.h"
#include "tvsim/error.h"
#include "tvsim/params.h"
#include "tests/read_file.h"

namespace fs = std::filesystem;

namespace tvsim {
namespace {

using ::testing::HasSubstr;

fs::path fresh(const std::string& name) {
  auto d = fs::temp_directory_path() / ("tvsim_outputs_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d.parent_path());
  return d;
}

using tvsim::testing::read_file;

// Failure 2: fflush results were ignored; a full device gave a silently cut log.
TEST(CsvLogOnAFullDevice, ThrowsIoErrorNamingTheFileAndTheReason) {
  ChannelTable t;
  double x = 1.0;
  t.add("x", "m", [&] { return x; });
  try {
    CsvLog log("/dev/full", t.select({"*"}));
    for (int i = 0; i < 10000; ++i) log.sample(i * 1e-3);
    log.close();
    FAIL() << "writing to /dev/full succeeded";
  } catch (const IoError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/dev/full"));
    EXPECT_THAT(e.what(), HasSubstr("No space left on device"));
  }
}

TEST(JsonFile, AFailedWriteNamesTheFileNotItsTemporaryAndLeavesNothing) {
  const fs::path dir = fresh("json");
  try {
    write_json_file((dir / "missing" / "summary.json").string(), nlohmann::json{{"a", 1}});
    FAIL();
  } catch (const IoError& e) {
    EXPECT_THAT(e.what(), HasSubstr("summary.json'"));
    EXPECT_THAT(std::string(e.what()), ::testing::Not(HasSubstr(".tmp")));
  }
  // Invalid UTF-8 in a string is replaced, not an exception from the JSON library.
  fs::create_directories(dir);
  write_json_file((dir / "x.json").string(), nlohmann::json{{"path", std::string("r\xe9sultat")}});
  EXPECT_THAT(read_file(dir / "x.json"), HasSubstr("r\xef\xbf\xbdsultat"));
}

TEST(RunDirectoryLock, ASecondClaimOfTheSameDirectoryIsRefused) {
  const fs::path d = fresh("lock");
  auto a = RunDirectory::claim(d.string(), false);
  try {
    auto b = RunDirectory::claim(d.string(), true);
    FAIL() << "two writers share one directory";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("being written by another tvsim"));
    EXPECT_THAT(e.what(), HasSubstr("pid " + std::to_string(::getpid())));
  }
  a.reset();
  EXPECT_FALSE(fs::exists(d / ".tvsim.lock")) << "the lock file goes with the writer";
  auto c = RunDirectory::claim(d.string(), false);  // free again
  EXPECT_EQ(c->work_path(), d.string());
}

// A frame sink that fails to write from its third frame on.
class FailingSink : public FrameSink {
 public:
  long next_frame_step() const override { return 0; }
  void capture(double, const std::vector<LinkPose>&, const Drawables&, const ChannelLookup&) override { ++frames_; }
  nlohmann::json finish() override { return {{"frames", frames_}}; }
  std::string write_error() const override {
    return frames_ >= 3 ? "frames: cannot write 'frames/side/000002.png': Read-only file system" : "";
  }

 private:
  long frames_ = 0;
};

const char* kPendulum = R"(<tvsim>
  <physics dt="0.001" duration="5" integrator="rk4"/>
  <multibody name="p" base="fixed">
    <link name="rod" parent="base">
      <joint name="q" type="revolute" axis="0 1 0" q0="0.5"/>
      <inertial mass="1" com="0 0 -0.5" diag="0.08 0.08 1e-4"/>
    </link>
  </multibody>
  <camera name="side" width="32" height="32" period="0.001"/>
</tvsim>)";

// Failure 9: frame write failures were invisible (done, exit 0).
TEST(FrameWriteFailure, EndsTheRunWithStatusIoError) {
  SceneSpec spec = parse_scene_string(kPendulum, "pendulum.xml");
  RunOptions opt;
  opt.out_dir = fresh("frames").string();
  opt.quiet = true;
  opt.frame_sink = [](const SceneSpec&, const std::string&) { return std::make_unique<FailingSink>(); };
  Simulation sim(spec, opt);
  RunResult r = sim.run();
  EXPECT_EQ(r.status, RunStatus::IoError);
  EXPECT_THAT(r.reason, HasSubstr("Read-only file system"));
  EXPECT_LT(r.time, 1.0) << "the run stops soon after the failure";
  auto s = read_json_file(opt.out_dir + "/summary.json");
  EXPECT_EQ(s["status"], "io_error");
}

// A torque of 1e308 N m on a light rod: the first RK4 stage's acceleration overflows,
// so the state after the first step holds infinities and NaNs. The run must stop at
// that step as failed, name the body, and keep the log up to it.
TEST(NonFiniteState, EndsTheRunAsFailedAtTheStepWithTheBodyNamed) {
  const char* xml = R"(<tvsim>
  <physics dt="0.001" duration="1" integrator="rk4"/>
  <multibody name="p" base="fixed">
    <link name="rod" parent="base">
      <joint name="q" type="revolute" axis="0 1 0"/>
      <inertial mass="1" com="0 0 -0.5" diag="0.08 0.08 1e-4"/>
    </link>
  </multibody>
  <load name="kick" type="joint_torque" body="p" link="rod">
    <constant value="1e308"/>
  </load>
</tvsim>)";
  SceneSpec spec = parse_scene_string(xml, "kick.xml");
  RunOptions opt;
  opt.out_dir = fresh("nonfinite").string();
  opt.quiet = true;
  Simulation sim(spec, opt);
  RunResult r = sim.run();
  EXPECT_EQ(r.status, RunStatus::Failed);
  EXPECT_THAT(r.reason, HasSubstr("non-finite state at t = 0.001 s: body 'p' link 'rod'"));
  EXPECT_THAT(r.reason, HasSubstr("is not finite"));
  EXPECT_NEAR(r.time, 0.001, 1e-15);
  auto s = read_json_file(opt.out_dir + "/summary.json");
  EXPECT_EQ(s["status"], "failed");
}

// The run's time in its messages is k dt read to 12 significant digits: 103 steps of
// 1 ms read "t = 0.103 s", not the double's "0.10300000000000001".
TEST(RunMessages, TimesReadAsTheStepTimeNotItsBinaryExpansion) {
  const char* xml = R"(<tvsim>
  <physics dt="0.001" duration="1" integrator="rk4"/>
  <multibody name="p" base="fixed">
    <link name="rod" parent="base">
      <joint name="q" type="revolute" axis="0 1 0"/>
      <inertial mass="1" com="0 0 -0.5" diag="0.08 0.08 1e-4"/>
    </link>
  </multibody>
</tvsim>)";
  SceneSpec spec = parse_scene_string(xml, "pendulum.xml");
  RunOptions opt;
  opt.quiet = true;
  Simulation sim(spec, opt);
  sim.begin();
  ASSERT_EQ(sim.advance(103), 103);
  const RunResult r = sim.end();
  EXPECT_EQ(r.status, RunStatus::Interrupted);
  EXPECT_THAT(r.reason, HasSubstr("stopped by the caller at t = 0.103 s (step 103 of 1000)")) << r.reason;
}

// Failure 4: tracking metrics without samples were published as 0.
TEST(TrackingMetrics, WithoutSamplesTheyAreNullWithAReason) {
  struct Recorder : Metrics {
    std::map<std::string, std::string> missing;
    std::map<std::string, double> values;
    void set(const std::string& n, double v, const std::string&) override { values[n] = v; }
    void unavailable(const std::string& n, const std::string&, const std::string& why) override { missing[n] = why; }
  } m;
  JointSelection sel;
  sel.index = {0};
  sel.plant_dof = 1;
  TrackingStats stats;
  stats.configure("ctl", sel, 0.5);
  stats.add(0.1, VecX::Constant(1, 0.3), VecX::Constant(1, 2.0));  // before the transient: not counted
  stats.publish(m);
  for (const char* k : {"ctl.e1_rms", "ctl.e1_peak", "ctl.tau1_peak", "ctl.tau1_rms", "ctl.tau1_tv_rate"}) {
    EXPECT_EQ(m.values.count(k), 0u) << k << " = " << m.values[k];
    EXPECT_THAT(m.missing[k], HasSubstr("no samples")) << k;
  }
  EXPECT_EQ(m.values["ctl.transient"], 0.5);
}

// pd_attitude published ctl.kappa_peak = 0: a law without SAC's switching gain has no
// kappa, so the metric is null with the reason; SAC's own is a number.
TEST(TrackingMetrics, KappaPeakIsNullForALawWithoutSwitchingGain) {
  for (const char* law : {"pd_attitude", "adaptive_slotine_li", "sac"}) {
    LoadOptions lo;
    lo.overrides = {{"controller", law}, {"physics.duration", "0.05"}};
    SceneSpec spec = load_scene(std::string(TVSIM_SOURCE_DIR) + "/scenes/paper_sac.xml", lo);
    RunOptions opt;
    opt.out_dir = fresh(std::string("kappa_") + law).string();
    opt.quiet = true;
    opt.frames = false;
    opt.plots = false;
    ControllerRegistry reg;
    register_builtin_controllers(reg);
    Simulation sim(spec, opt, &reg);
    ASSERT_EQ(sim.run().status, RunStatus::Done) << law;
    const auto s = read_json_file(opt.out_dir + "/summary.json");
    const auto& k = s["metrics"]["ctl.kappa_peak"];
    EXPECT_EQ(k["unit"], "N m s") << law;
    if (std::string(law) == "sac") {
      EXPECT_TRUE(k["value"].is_number()) << k.dump();
    } else {
      EXPECT_TRUE(k["value"].is_null()) << law << ": " << k.dump();
      EXPECT_THAT(k.value("reason", ""), HasSubstr("no switching gain")) << law;
    }
  }
}

// taylor_adaptive's Taylor coefficients had no unit, so "Estimated coefficients" drew
// kg m^2, N m and their rates on one axis labelled "(no unit)". phi(t) = sum k_i s^i with s
// in seconds: k_i is in (the parameter's unit) / s^i, and l_j in N m / s^j.
TEST(TaylorChannels, CoefficientsCarryTheirParametersUnitsPerPowerOfTime) {
  LoadOptions lo;
  lo.overrides = {{"physics.duration", "0.01"}};
  SceneSpec spec = load_scene(std::string(TVSIM_SOURCE_DIR) + "/scenes/single_link_taylor.xml", lo);
  spec.plots.clear();
  RunOptions opt;
  opt.out_dir = fresh("taylor_units").string();
  opt.quiet = true;
  opt.frames = false;
  opt.plots = false;
  ControllerRegistry reg;
  register_builtin_controllers(reg);
  Simulation sim(spec, opt, &reg);
  ASSERT_EQ(sim.run().status, RunStatus::Done);
  std::map<std::string, std::string> unit;
  const auto columns = read_json_file(opt.out_dir + "/log_columns.json");
  for (const auto& c : columns["columns"])
    unit[c["name"].get<std::string>()] = c["unit"].get<std::string>();
  ASSERT_EQ(unit.count("ctl.Ihat"), 1u);
  EXPECT_EQ(unit["ctl.Ihat"], "kg m^2");
  EXPECT_EQ(unit["ctl.khat0_0"], unit["ctl.Ihat"]);
  EXPECT_EQ(unit["ctl.khat1_0"], unit["ctl.Ihat"] + "/s");
  EXPECT_EQ(unit["ctl.lhat0_0"], "N m");
  EXPECT_EQ(unit["ctl.lhat1_0"], "N m/s");
}

// Failure 15: controller parameters accepted hex floats; sweep files accepted "1,,2".
TEST(NumberParser, OneStrictGrammarForScenesParametersAndSweeps) {
  for (const char* ok : {"1", "-2.5", "+3", ".5", "5.", "1e-3", "1E+3", " 7 ", "0"}) EXPECT_TRUE(parse_number(ok)) << ok;
  for (const char* bad : {"0x10", "0x1p3", "inf", "nan", "1e999", "1,5", "1 2", "", " ", "e3", ".", "-", "3x", "1e"})
    EXPECT_FALSE(parse_number(bad)) << bad;
  EXPECT_EQ(*parse_numbers("1 2,3, 4"), (std::vector<double>{1, 2, 3, 4}));
  for (const char* bad : {"1,,2", ",1", "1,", "1 , , 2", "1 0x2"}) EXPECT_FALSE(parse_numbers(bad)) << bad;
  EXPECT_EQ(*parse_unsigned("18446744073709551615"), 18446744073709551615ULL);
  EXPECT_FALSE(parse_unsigned("18446744073709551616"));
  EXPECT_FALSE(parse_unsigned("-1"));
  ParamMap pm("controller", {"scene.xml", 3});
  pm.set("Kp", {"0x10", {"scene.xml", 4}});
  try {
    pm.number("Kp");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("scene.xml:4: error: <controller>: parameter 'Kp'"));
  }
}

}  // namespace
}  // namespace tvsim
