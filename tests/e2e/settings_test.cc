// Changing a scene from the command line, as a user of a shipped scene does: --set of the
// built-in settings (physics, log, cameras) without a declared <param>, with errors at the
// element's line; a copy of a shipped scene that still finds its meshes; a campaign
// shortened with --set; and a ground that nothing can touch, which keeps RK4.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/e2e/cli_helpers.h"

namespace tvsim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::fixture;
using testing::fresh_dir;
using testing::lines;
using testing::read_file;
using testing::run_tvsim;

nlohmann::json json_file(const fs::path& p) { return nlohmann::json::parse(read_file(p)); }

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

// minimal.xml: dt 0.001, duration 2, <log decimation="1">, csv. The settings given reach
// the run: steps = duration / dt, the HDF5 log instead of the CSV one, and the manifest
// records them as overridden.
TEST(SetSettings, ReachPhysicsAndLogWithoutADeclaredParam) {
  const fs::path d = fresh_dir("set_settings") / "run";
  const auto r = run_tvsim("run " + fixture("scenes/minimal.xml") +
                               " --set physics.dt=5e-4 --set physics.duration=0.5 --set log.format=hdf5 --quiet --out " +
                               d.string(),
                           "set_settings");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = json_file(d / "summary.json");
  EXPECT_EQ(s["steps"].get<long>(), 1000);  // 0.5 s / 5e-4 s
  EXPECT_DOUBLE_EQ(s["simulated_time"].get<double>(), 0.5);
  EXPECT_TRUE(fs::exists(d / "log.h5"));
  EXPECT_FALSE(fs::exists(d / "log.csv"));
  const auto m = json_file(d / "manifest.json");
  EXPECT_DOUBLE_EQ(m["dt"].get<double>(), 5e-4);
  ASSERT_TRUE(m["parameters"].contains("physics.dt")) << m["parameters"].dump();
  EXPECT_EQ(m["parameters"]["physics.dt"]["value"], "5e-4");
  EXPECT_TRUE(m["parameters"]["physics.dt"]["overridden"].get<bool>());
}

// A rate given on the command line replaces the scene's decimation (they exclude each other
// in a file): 100 Hz over 0.3 s is rows at 0, 0.01, ..., 0.3.
TEST(SetSettings, LogRateReplacesTheScenesDecimation) {
  const fs::path d = fresh_dir("set_rate") / "run";
  const auto r = run_tvsim("run " + fixture("scenes/minimal.xml") + " --set log.rate=100 --set physics.duration=0.3 " +
                               "--quiet --out " + d.string(),
                           "set_rate");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(lines(read_file(d / "log.csv")).size(), 1u + 31u);  // header + 31 samples
}

TEST(SetSettings, BadValuesAndUnknownNamesAreErrorsAtTheElementsLine) {
  const std::string scene = fixture("scenes/minimal.xml");
  struct Case {
    std::string set, want;
  };
  for (const Case& c : {
           Case{"physics.dt=abc",
                "minimal.xml:7: error: <physics>: attribute 'dt': expected a finite number, got 'abc' (from '--set "
                "physics.dt=abc')"},
           Case{"physics.duration=-1", "minimal.xml:7: error: <physics>: attribute 'duration': expected a number > 0"},
           Case{"physics.integrator=euler", "minimal.xml:7: error: <physics>: attribute 'integrator': unknown value 'euler'"},
           Case{"physics.dtt=1e-3", "minimal.xml:7: error: <physics>: --set physics.dtt=1e-3: <physics> has no "
                                    "attribute 'dtt' (it takes: dt, duration"},
           Case{"log.formt=hdf5", "minimal.xml:17: error: <log>: --set log.formt=hdf5: <log> has no attribute 'formt'"},
           Case{"log.format=xml", "minimal.xml:17: error: <log>: attribute 'format': unknown log format 'xml'"},
           Case{"camera.main.width=64", "error: <camera>: --set camera.main.width=64: the scene has no camera 'main' (it "
                                        "has none)"},
           Case{"physics=1", "the scene declares no parameter 'physics'"},
           Case{"physics.a.b=1", "--set physics.a.b=1: expected physics.ATTRIBUTE"},
       }) {
    const auto r = run_tvsim("check " + scene + " --set " + c.set, "set_bad");
    EXPECT_EQ(r.exit_code, 2) << c.set;
    EXPECT_THAT(r.err, HasSubstr(c.want)) << c.set;
  }
}

// A scene without <physics> and <log>: the settings stand for the elements (at the root's
// line), with the same checks.
TEST(SetSettings, WorkWithoutThePhysicsAndLogElements) {
  const fs::path dir = fresh_dir("set_bare");
  write(dir / "bare.xml",
        "<tvsim>\n"
        "  <multibody name=\"p\"><link name=\"rod\"><joint type=\"revolute\" axis=\"0 1 0\" q0=\"0.3\"/>\n"
        "    <inertial mass=\"1\" com=\"0 0 -0.5\" diag=\"0.08 0.08 1e-4\"/></link></multibody>\n"
        "</tvsim>\n");
  const fs::path out = dir / "run";
  const auto r = run_tvsim("run " + (dir / "bare.xml").string() +
                               " --set physics.duration=0.02 --set physics.dt=0.01 --set log.channels=p.* --quiet --out " +
                               out.string(),
                           "set_bare");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(json_file(out / "summary.json")["steps"].get<long>(), 2);
  EXPECT_EQ(lines(read_file(out / "log.csv")).front().rfind("time,p.", 0), 0u);
  const auto bad = run_tvsim("check " + (dir / "bare.xml").string() + " --set physics.dt=0", "set_bare_bad");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("bare.xml:1: error: <physics>: attribute 'dt': expected a number > 0, got 0"));
}

// Camera settings reach the frames: a 32 x 24 px frame every 0.5 s of a 1 s run.
TEST(SetSettings, ReachTheCameras) {
  const fs::path d = fresh_dir("set_camera") / "run";
  const auto r = run_tvsim("run " + testing::scene("scenes/minimal.xml") +
                               " --set camera.side.width=32 --set camera.side.height=24 --set camera.side.period=0.5 "
                               "--set physics.duration=1 --quiet --no-plots --out " + d.string(),
                           "set_camera");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int frames = 0;
  for (const auto& e : fs::directory_iterator(d / "frames" / "side")) frames += e.path().extension() == ".png";
  EXPECT_EQ(frames, 3);  // t = 0, 0.5, 1
  const std::string png = read_file(d / "frames" / "side" / "000000.png");
  ASSERT_GT(png.size(), 24u);
  auto be32 = [&](size_t at) {
    return (unsigned(uint8_t(png[at])) << 24) | (unsigned(uint8_t(png[at + 1])) << 16) |
           (unsigned(uint8_t(png[at + 2])) << 8) | unsigned(uint8_t(png[at + 3]));
  };
  EXPECT_EQ(be32(16), 32u);  // IHDR width
  EXPECT_EQ(be32(20), 24u);  // IHDR height
}

// A shipped scene copied elsewhere (to change it) still finds its ../assets/ meshes; a mesh
// that exists nowhere is an error naming both places looked in.
TEST(ShippedScenes, ACopyFindsTheShippedAssets) {
  const fs::path dir = fresh_dir("copied_scene");
  fs::copy_file(testing::scene("scenes/spacecraft_transfer.xml"), dir / "my_transfer.xml");
  const auto r = run_tvsim("check " + (dir / "my_transfer.xml").string(), "copied");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::string text = read_file(dir / "my_transfer.xml");
  const std::string from = "../assets/meshes/spacecraft_bus.obj";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), "../assets/meshes/no_such_bus.obj");
  write(dir / "missing.xml", text);
  const auto bad = run_tvsim("check " + (dir / "missing.xml").string(), "copied_missing");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("missing.xml:"));
  EXPECT_THAT(bad.err, HasSubstr("no_such_bus.obj' does not exist, nor '"));
}

// A shipped sweep copied elsewhere names its base scene as "../paper_sac.xml": the shipped
// scene is used when the copy has none beside it.
TEST(ShippedScenes, ACopiedSweepFindsTheShippedBaseScene) {
  const fs::path dir = fresh_dir("copied_sweep");
  fs::copy_file(testing::scene("scenes/sweeps/paper_sac_m_gamma.xml"), dir / "mine.xml");
  const auto r = run_tvsim("sweep " + (dir / "mine.xml").string() + " --list", "copied_sweep");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(lines(r.out).size(), 1u + 9u) << r.out;  // header + 3 x 3 cases
}

// A <ground> under a pendulum without collision shapes touches nothing: the run keeps RK4
// and its log is the same, bit for bit, as the run without the ground (Bullet's first-order
// stepping would differ at O(dt)); the summary says which stepping and why.
TEST(Stepping, AGroundNothingTouchesKeepsRk4AndSaysWhy) {
  const fs::path dir = fresh_dir("ground_rk4");
  std::string text = read_file(fixture("scenes/minimal.xml"));
  text.replace(text.find(" integrator=\"rk4\""), 17, "");  // integrator="auto"
  write(dir / "bare.xml", text);
  text.replace(text.find("  <log "), 0, "  <ground/>\n");
  write(dir / "floor.xml", text);
  for (const char* s : {"bare", "floor"}) {
    const auto r = run_tvsim(std::string("run ") + (dir / (std::string(s) + ".xml")).string() +
                                 " --set physics.duration=0.5 --quiet --no-frames --out " + (dir / s).string(),
                             s);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const auto sum = json_file(dir / "floor" / "summary.json");
  EXPECT_THAT(sum["stepper"].get<std::string>(), HasSubstr("rk4 over Bullet"));
  EXPECT_THAT(sum["stepper_reason"].get<std::string>(), HasSubstr("floor.xml:17 touches nothing"));
  EXPECT_TRUE(sum["events"].empty()) << sum["events"].dump();
  EXPECT_EQ(read_file(dir / "floor" / "log.csv"), read_file(dir / "bare" / "log.csv"));
  const auto man = json_file(dir / "floor" / "manifest.json");
  EXPECT_EQ(man["stepper_reason"], sum["stepper_reason"]);
}

// A campaign shortened for a quick trial: every case runs 10.5 s (its metrics start after
// 10 s); a --set of a parameter the sweep varies is refused.
TEST(SweepSet, AppliesToEveryCaseAndRefusesAVariedParameter) {
  const fs::path out = fresh_dir("sweep_set") / "campaign";
  const std::string sweep = testing::scene("scenes/sweeps/paper_sac_m_gamma.xml");
  const auto r = run_tvsim("sweep " + sweep + " --out " + out.string() +
                               " --jobs 2 --quiet --set physics.duration=10.5",
                           "sweep_set");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int cases = 0;
  for (const auto& e : fs::directory_iterator(out / "cases")) {
    if (!fs::exists(e.path() / "summary.json")) continue;
    ++cases;
    EXPECT_DOUBLE_EQ(json_file(e.path() / "summary.json")["simulated_time"].get<double>(), 10.5) << e.path();
  }
  EXPECT_EQ(cases, 9);
  const auto bad = run_tvsim("sweep " + sweep + " --out " + (out.string() + "_bad") + " --set m=0.1", "sweep_set_bad");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("--set m=0.1: the sweep sets 'm' itself"));
}

}  // namespace
}  // namespace tvsim
