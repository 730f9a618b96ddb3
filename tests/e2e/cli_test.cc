// The tvsim command as a user runs it: outputs, exit codes, errors with file:line,
// determinism, plugins, divergence and interruption.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/e2e/cli_helpers.h"
#include "tvsim/controller.h"

namespace fs = std::filesystem;
using namespace tvsim::testing;
using ::testing::HasSubstr;

namespace {

// "<something>.xml:<digits>: error: <element>: <text>" on the first line.
bool starts_with_file_line_element(const std::string& err) {
  std::string line = err.substr(0, err.find('\n'));
  size_t xml = line.find(".xml:");
  if (xml == std::string::npos) return false;
  size_t i = xml + 5, digits = 0;
  while (i < line.size() && std::isdigit(static_cast<unsigned char>(line[i]))) ++i, ++digits;
  if (digits == 0 || line.compare(i, 10, ": error: <") != 0) return false;
  size_t close = line.find(">: ", i + 10);
  if (close == std::string::npos || close == i + 10) return false;
  for (size_t k = i + 10; k < close; ++k)
    if (!(std::islower(static_cast<unsigned char>(line[k])) || line[k] == '_')) return false;
  return close + 3 < line.size();
}

std::string plugin_args(const char* lib) {
  fs::path p(lib);
  return " --set plugin=" + p.string() + " --allow-root " + p.parent_path().string();
}

TEST(Cli, RunWritesLogSummaryManifestAndIsByteIdentical) {
  auto a = fresh_dir("det_a"), b = fresh_dir("det_b");
  auto ra = run_tvsim("run " + scene("scenes/twolink_spinup.xml") + " --quiet --no-frames --no-plots --out " + a.string(), "a");
  auto rb = run_tvsim("run " + scene("scenes/twolink_spinup.xml") + " --quiet --no-frames --no-plots --out " + b.string(), "b");
  ASSERT_EQ(ra.exit_code, 0) << ra.err;
  ASSERT_EQ(rb.exit_code, 0) << rb.err;
  for (const char* f : {"log.csv", "summary.json", "manifest.json"}) ASSERT_TRUE(fs::exists(a / f)) << f;
  std::string la = read_file(a / "log.csv");
  EXPECT_EQ(la, read_file(b / "log.csv")) << "same scene and seed must give byte-identical logs";
  // The header has the channel names alone; their units are in the sidecar the manifest names.
  std::string header = la.substr(0, la.find('\n'));
  EXPECT_THAT(header, ::testing::StartsWith("time,"));
  EXPECT_EQ(header.find('['), std::string::npos) << header;
  auto columns = nlohmann::json::parse(read_file(a / "log_columns.json"));
  ASSERT_EQ(columns["columns"][0]["name"], "time");
  EXPECT_EQ(columns["columns"][0]["unit"], "s");
  long fields = std::count(header.begin(), header.end(), ',') + 1;
  EXPECT_EQ(long(columns["columns"].size()), fields);
  bool radians = false;
  for (const auto& c : columns["columns"]) radians = radians || c["unit"] == "rad";
  EXPECT_TRUE(radians);
  auto summary = nlohmann::json::parse(read_file(a / "summary.json"));
  EXPECT_EQ(summary["status"], "done");
  for (const char* k : {"reason", "steps", "simulated_time", "wall_time", "steps_per_second", "metrics"})
    EXPECT_TRUE(summary.contains(k)) << k;
  auto manifest = nlohmann::json::parse(read_file(a / "manifest.json"));
  for (const char* k : {"scene_hash", "parameters", "seed", "versions", "stepper"}) EXPECT_TRUE(manifest.contains(k)) << k;
  EXPECT_THAT(manifest["versions"]["bullet"].get<std::string>(), HasSubstr("double"));
  EXPECT_EQ(manifest["scene_hash"], nlohmann::json::parse(read_file(b / "manifest.json"))["scene_hash"]);
  EXPECT_EQ(manifest["log"]["columns"], "log_columns.json");
}

TEST(Cli, EveryMalformedFixtureFailsCheckWithFileLineAndExitTwo) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(fixture("malformed"))) {
    if (e.path().extension() != ".xml") continue;
    // Files named *_part.xml are included by other fixtures, not checked alone.
    if (e.path().stem().string().size() > 5 && e.path().stem().string().ends_with("_part")) continue;
    ++n;
    auto r = run_tvsim("check " + e.path().string(), "malformed");
    EXPECT_EQ(r.exit_code, 2) << e.path() << "\n" << r.err;
    EXPECT_TRUE(starts_with_file_line_element(r.err)) << e.path() << " printed: " << r.err;
  }
  EXPECT_GT(n, 10);
}

TEST(Cli, CheckAcceptsAGoodScene) {
  auto r = run_tvsim("check " + scene("scenes/twolink_spinup.xml"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST(Cli, ExternalPluginIsLoadedFromTheSceneAndRuns) {
  auto d = fresh_dir("plugin");
  auto r = run_tvsim("run " + fixture("scenes/e2e_plugin.xml") + plugin_args(TVSIM_EXAMPLE_PLUGIN) +
                     " --quiet --out " + d.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto summary = nlohmann::json::parse(read_file(d / "summary.json"));
  // 1 s at a 5 ms period: updates at t = 0, 0.005, ..., 1.0 (the last sample included).
  EXPECT_EQ(summary["metrics"]["example.calls"]["value"], 201);
}

TEST(Cli, PluginBuiltAgainstAnotherApiVersionIsRefused) {
  auto r = run_tvsim("check --load-plugins " + fixture("scenes/e2e_plugin.xml") + plugin_args(TVSIM_WRONG_VERSION_PLUGIN));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("e2e_plugin.xml:"));
  // The wrong-version library claims the host's version + 1.
  EXPECT_THAT(r.err, HasSubstr("plugin API version " + std::to_string(TVSIM_PLUGIN_API_VERSION + 1) +
                               ", this tvsim has version " + std::to_string(TVSIM_PLUGIN_API_VERSION)));
}

TEST(Cli, UnknownControllerTypeNamesTheLine) {
  auto r = run_tvsim("check --load-plugins " + fixture("scenes/e2e_plugin.xml") + plugin_args(TVSIM_EXAMPLE_PLUGIN) +
                     " --set controller=no_such_controller");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("e2e_plugin.xml:16: error: <controller>: unknown controller type 'no_such_controller'"));
}

// A camera overlay whose readout the plant does not have (pouring_outflow's payload
// readout is the Bullet arm's outflow; plant=analytic has none) is refused by check, as by
// run before its first step, at the overlay's line. (run failed at its first frame.)
TEST(Cli, CheckRefusesAnOverlayReadoutThePlantLacks) {
  const std::string dir = fresh_dir("overlay_readout").string();
  auto c = run_tvsim("check " + scene("scenes/pouring_outflow.xml") + " --set plant=analytic");
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_THAT(c.err, HasSubstr("pouring_outflow.xml:61: error: <camera>: overlay 'payload': channel 'arm_bt.pour.mass' is not in the log"));
  auto r = run_tvsim("run -q " + scene("scenes/pouring_outflow.xml") + " --set plant=analytic --out " + dir + "/run");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("pouring_outflow.xml:61: error: <camera>: overlay 'payload'"));
}

TEST(Cli, DivergenceStopsTheRunNamesTheQuantityAndKeepsTheLog) {
  auto d = fresh_dir("blowup");
  auto r = run_tvsim("run " + fixture("scenes/e2e_blow_up.xml") + plugin_args(TVSIM_EXAMPLE_PLUGIN) +
                     " --quiet --out " + d.string());
  EXPECT_EQ(r.exit_code, 1) << r.err;
  auto summary = nlohmann::json::parse(read_file(d / "summary.json"));
  EXPECT_EQ(summary["status"], "failed");
  std::string reason = summary["reason"];
  EXPECT_THAT(reason, HasSubstr("non-finite"));
  EXPECT_THAT(reason, HasSubstr("pendulum"));
  // Rows from t = 0 to the failing step are all there (dt = 1 ms, fail at 0.3 s).
  std::string log = read_file(d / "log.csv");
  long rows = std::count(log.begin(), log.end(), '\n') - 1;
  EXPECT_GE(rows, 300);
  EXPECT_LE(rows, 303);
}

TEST(Cli, SigtermFlushesTheLogAndWritesAnInterruptedSummary) {
  auto d = fresh_dir("sigterm");
  pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::string scene_path = fixture("scenes/e2e_long.xml"), out = d.string();
    const std::string bin = tvsim_binary();
    execl(bin.c_str(), bin.c_str(), "run", scene_path.c_str(), "--quiet", "--out", out.c_str(), (char*)nullptr);
    _exit(127);
  }
  // Wait until the run has started writing, then ask it to stop.
  for (int i = 0; i < 200 && !fs::exists(d / "manifest.json"); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  auto summary = nlohmann::json::parse(read_file(d / "summary.json"));
  EXPECT_EQ(summary["status"], "interrupted");
  std::string log = read_file(d / "log.csv");
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(log.back(), '\n') << "the last row is complete";
  EXPECT_GT(std::count(log.begin(), log.end(), '\n'), 2);
}

TEST(Cli, BadSetSyntaxIsBadInput) {
  auto r = run_tvsim("check " + scene("scenes/twolink_spinup.xml") + " --set nonsense");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("name=value"));
}

}  // namespace

namespace {

bool ffmpeg_on_path() { return std::system("command -v ffmpeg >/dev/null 2>&1") == 0; }

TEST(Cli, CameraWithVideoWritesFramesAndAnMp4) {
  if (!ffmpeg_on_path()) GTEST_SKIP() << "ffmpeg is not installed (Debian package ffmpeg)";
  auto d = fresh_dir("video");
  auto r = run_tvsim("run " + fixture("scenes/e2e_video.xml") + " --quiet --out " + d.string(), "video");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // 1 s at a 0.05 s period: frames at t = 0, 0.05, ..., 1.0.
  int pngs = 0;
  for (const auto& e : fs::directory_iterator(d / "frames" / "side")) pngs += e.path().extension() == ".png";
  EXPECT_EQ(pngs, 21);
  auto summary = nlohmann::json::parse(read_file(d / "summary.json"));
  EXPECT_TRUE(summary["frames"]["warnings"].empty()) << summary["frames"]["warnings"].dump();
  std::string mp4 = read_file(d / "video.mp4");
  ASSERT_GT(mp4.size(), 100u);
  EXPECT_EQ(mp4.substr(4, 4), "ftyp") << "an MP4 file starts with its ftyp box";
}

}  // namespace
