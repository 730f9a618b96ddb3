// Caps, timeouts and messages (docs/run-directory.md "Limits", scenes/sweeps/README.md):
// inputs that would take minutes and gigabytes are refused at their file:line, a case that
// hangs is stopped, a campaign honours signals at every stage, --emit slurm runs no scene
// code, and the run loop says how a run ended without contradicting itself.
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <thread>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/e2e/cli_helpers.h"

namespace fs = std::filesystem;
using namespace tvsim::testing;
using ::testing::HasSubstr;
using nlohmann::json;

namespace {

json summary_of(const fs::path& d) { return json::parse(read_file(d / "summary.json")); }

std::string plugin_args() {
  return std::string(" --set plugin=") + TVSIM_HOSTILE_PLUGIN + " --allow-root " +
         fs::path(TVSIM_HOSTILE_PLUGIN).parent_path().string();
}

// 40 chained ${x}${x} parameters grew to 3.2 GB in 7 s, then std::bad_alloc
// without file:line.
TEST(Limits, ParametersThatRepeatEachOtherAreRefusedAtTheirLine) {
  auto root = fresh_dir("param_chain");
  std::ofstream f(root / "chain.xml");
  f << "<tvsim>\n  <param name=\"x0\" value=\"ab\"/>\n";
  for (int i = 1; i <= 40; ++i) f << fmt::format("  <param name=\"x{}\" value=\"${{x{}}}${{x{}}}\"/>\n", i, i - 1, i - 1);
  f << "  <physics dt=\"0.001\" duration=\"0.01\"/>\n</tvsim>\n";
  f.close();
  const auto t0 = std::chrono::steady_clock::now();
  auto r = run_tvsim("check " + (root / "chain.xml").string(), "chain");
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.exit_code, 2) << r.err;
  // 2 bytes doubled 19 times is 1 MiB: the 20th doubling (x20, line 22) is refused.
  EXPECT_THAT(r.err, HasSubstr("chain.xml:22: error: <param>: attribute 'value': the value grows beyond 1 MiB"));
  EXPECT_LT(s, 5.0) << "refused before it grows";
}

// A 3 GB mesh took 52 s and 6.3 GB to check. Sparse files stand in for the
// large ones (no disk is used).
TEST(Limits, MeshModelAndIncludeFilesOverTheirCapsAreRefusedAtTheirLine) {
  auto root = fresh_dir("big_files");
  const auto sparse = [&](const char* name, std::uintmax_t mib) {
    std::ofstream(root / name) << "solid x\n";
    fs::resize_file(root / name, mib << 20);
  };
  sparse("big.stl", 300);
  sparse("big.urdf", 70);
  sparse("big.xml", 70);
  const std::string body =
      "  <multibody name=\"b\" base=\"fixed\">\n    <link name=\"l\" parent=\"base\">\n"
      "      <joint name=\"j\" type=\"revolute\" axis=\"0 0 1\"/>\n      <inertial mass=\"1\" diag=\"1 1 1\"/>\n";
  struct Case {
    const char* name;
    std::string xml;
    const char* element;
    const char* cap;
  } cases[] = {
      {"mesh", "<tvsim>\n  <physics dt=\"0.001\" duration=\"0.01\"/>\n" + body +
                   "      <visual type=\"mesh\" file=\"big.stl\"/>\n    </link>\n  </multibody>\n</tvsim>\n",
       ":7: error: <visual>", "256 MiB"},
      {"model", "<tvsim>\n  <physics dt=\"0.001\" duration=\"0.01\"/>\n  <multibody name=\"m\" urdf=\"big.urdf\"/>\n</tvsim>\n",
       ":3: error: <multibody>", "64 MiB"},
      {"include", "<tvsim>\n  <include file=\"big.xml\"/>\n</tvsim>\n", ":2: error: <include>", "64 MiB"},
  };
  for (const auto& c : cases) {
    const fs::path scene = root / (std::string(c.name) + ".xml");
    std::ofstream(scene) << c.xml;
    auto r = run_tvsim("check " + scene.string(), c.name);
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr(std::string(c.name) + ".xml" + c.element)) << c.name << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr(c.cap)) << c.name;
  }
}

// /dev/zero was "does not exist".
TEST(Limits, ADeviceIsNotARegularFile) {
  auto r = run_tvsim("check /dev/zero", "devzero");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("'/dev/zero' is not a regular file"));
  auto root = fresh_dir("devzero_inc");
  std::ofstream(root / "s.xml") << "<tvsim>\n  <include file=\"/dev/zero\"/>\n</tvsim>\n";
  r = run_tvsim("check " + (root / "s.xml").string() + " --allow-root /dev", "devzero2");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("s.xml:2: error: <include>"));
  EXPECT_THAT(r.err, HasSubstr("not a regular file"));
}

// A glTF buffer at an absolute path outside the allowed roots was "could not
// open referenced file" rather than "outside the allowed roots".
TEST(Limits, AnAbsoluteGltfBufferPathOutsideTheRootsIsNamed) {
  auto root = fresh_dir("gltf_abs");
  fs::create_directories(root / "scene");
  fs::create_directories(root / "outside");
  std::string gltf = read_file(fixture("meshes/tetra.gltf"));
  const auto uri = gltf.find("\"uri\"");
  ASSERT_NE(uri, std::string::npos);
  const auto open = gltf.find('"', gltf.find(':', uri)), close = gltf.find('"', open + 1);
  const std::string b64 = gltf.substr(open + 1, close - open - 1).substr(gltf.substr(open + 1, close - open - 1).find(',') + 1);
  std::string bin;
  {
    const std::string chars = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    int val = 0, bits = -8;
    for (char c : b64) {
      if (c == '=') break;
      val = (val << 6) + int(chars.find(c));
      bits += 6;
      if (bits >= 0) {
        bin.push_back(char((val >> bits) & 0xFF));
        bits -= 8;
      }
    }
  }
  std::ofstream(root / "outside" / "tetra.bin", std::ios::binary) << bin;
  for (const std::string prefix : {"", "file://"}) {
    std::ofstream(root / "scene" / "abs.gltf")
        << gltf.substr(0, open + 1) + prefix + (root / "outside" / "tetra.bin").string() + gltf.substr(close);
    std::ofstream(root / "scene" / "abs.xml")
        << "<tvsim>\n  <physics dt=\"0.001\" duration=\"0.01\"/>\n  <multibody name=\"b\" base=\"fixed\">\n"
           "    <link name=\"l\" parent=\"base\">\n      <joint name=\"j\" type=\"revolute\" axis=\"0 0 1\"/>\n"
           "      <inertial mass=\"1\" diag=\"1 1 1\"/>\n      <visual type=\"mesh\" file=\"abs.gltf\"/>\n"
           "    </link>\n  </multibody>\n  <camera name=\"c\" eye=\"3 -3 2\" width=\"32\" height=\"32\" period=\"0.005\"/>\n"
           "</tvsim>\n";
    auto r = run_tvsim("check " + (root / "scene" / "abs.xml").string(), "gltf_abs");
    EXPECT_EQ(r.exit_code, 2) << prefix << r.err;
    EXPECT_THAT(r.err, HasSubstr("abs.xml:7: error: <mesh>")) << prefix;
    EXPECT_THAT(r.err, HasSubstr("outside/tetra.bin', outside the allowed roots")) << prefix << r.err;
    auto ok = run_tvsim("check " + (root / "scene" / "abs.xml").string() + " --allow-root " + (root / "outside").string(),
                        "gltf_ok");
    EXPECT_EQ(ok.exit_code, 0) << prefix << ok.err;
  }
}

// Dt 0.6 s with duration 1 s simulated 1.2 s and said done.
TEST(RunLoop, ADurationThatIsNotAWholeNumberOfStepsIsRefused) {
  auto root = fresh_dir("dt06");
  std::string scene = read_file(fixture("scenes/minimal.xml"));
  const std::string from = "dt=\"0.001\" duration=\"2\"";
  scene.replace(scene.find(from), from.size(), "dt=\"0.6\" duration=\"1\"");
  std::ofstream(root / "s.xml") << scene;
  for (const char* cmd : {"check ", "run --quiet --out "}) {
    const std::string out = std::string(cmd).find("run") == 0 ? (root / "run").string() + " " : "";
    auto r = run_tvsim(cmd + out + (root / "s.xml").string(), "dt06");
    EXPECT_EQ(r.exit_code, 2) << cmd << r.err;
    EXPECT_THAT(r.err, HasSubstr("s.xml:7: error: <physics>: duration 1 s is not a whole number of steps")) << cmd;
  }
  EXPECT_FALSE(fs::exists(root / "run"));
}

// On_velocity_clamp="fail" gave two rows at t = 0, steps 0, and a reason
// whose two times disagreed.
TEST(RunLoop, AFailureInsideAStepEndsTheRunAtThatStepOnce) {
  auto out = fresh_dir("vclamp") / "run";
  auto r = run_tvsim("run " + fixture("scenes/e2e_velocity_clamp.xml") + " --quiet --out " + out.string(), "vc");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  json s = summary_of(out);
  EXPECT_EQ(s["status"], "failed");
  const double t = s["simulated_time"].get<double>();
  EXPECT_EQ(s["steps"].get<long>(), std::lround(t / 0.001));
  const std::string reason = s["reason"];
  EXPECT_THAT(reason, HasSubstr(fmt::format("at t = {} s: ", t)));
  EXPECT_THAT(reason, HasSubstr(fmt::format("clamp (max_coordinate_velocity = 50) at t = {} s", t)));
  auto rows = lines(read_file(out / "log.csv"));
  std::vector<double> times;
  for (std::size_t i = 1; i < rows.size(); ++i) times.push_back(std::stod(rows[i].substr(0, rows[i].find(','))));
  for (std::size_t i = 1; i < times.size(); ++i) EXPECT_GT(times[i], times[i - 1]) << "row " << i;
  ASSERT_FALSE(times.empty());
  EXPECT_DOUBLE_EQ(times.back(), t) << "the state that failed is the last row";
}

// A plugin that called exit(0) gave exit 0 and a summary that said running.
TEST(RunLoop, APluginThatCallsExitEndsTheRunWithASummaryThatSaysSo) {
  auto root = fresh_dir("plugin_exit");
  auto out = root / "run";
  auto r = run_tvsim("run " + fixture("scenes/e2e_hostile.xml") + plugin_args() + " --set how=exit --quiet --out " +
                         out.string(), "pexit");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  json s = summary_of(out);
  EXPECT_EQ(s["status"], "crashed");
  EXPECT_THAT(s["reason"].get<std::string>(), HasSubstr("called exit()"));
  EXPECT_EQ(s["steps"].get<long>(), 200);
}

// A plugin channel with '/' under HDF5, or a channel named time: check said
// ok, run exited 2 without file:line (and CSV got two time columns).
TEST(RunLoop, ChannelNamesALogCannotHoldAreRefusedByCheckAndRunAtTheLogLine) {
  struct Case {
    const char* channel;
    const char* format;
    const char* says;
  } cases[] = {{"ctl.a/b", "hdf5", "cannot be a dataset of log.h5"},
               {"time", "csv", "a channel named 'time'"},
               {"time", "hdf5", "a channel named 'time'"}};
  for (const auto& c : cases) {
    const std::string args = fixture("scenes/e2e_hostile_log.xml") + plugin_args() + " --set how=none --set channel=" +
                             c.channel + " --set format=" + c.format;
    auto chk = run_tvsim("check --load-plugins " + args, "chan_c");
    EXPECT_EQ(chk.exit_code, 2) << c.channel << ": " << chk.err << chk.out;
    EXPECT_THAT(chk.err, HasSubstr("e2e_hostile_log.xml:19: error: <log>: ")) << c.channel;
    EXPECT_THAT(chk.err, HasSubstr(c.says)) << c.channel;
    const auto out = fresh_dir("chan_r") / "run";
    auto run = run_tvsim("run --quiet --out " + out.string() + " " + args, "chan_r");
    EXPECT_EQ(run.exit_code, 2) << c.channel << ": " << run.err;
    EXPECT_EQ(run.err.substr(0, run.err.find('\n')), chk.err.substr(0, chk.err.find('\n'))) << c.channel;
    EXPECT_FALSE(fs::exists(out)) << c.channel;
  }
}

// ---------------------------------------------------------------- sweeps

// The hostile scene with the plugin's path as its default (a sweep's base scene must load
// with its own defaults).
fs::path hostile_scene(const fs::path& root) {
  std::string text = read_file(fixture("scenes/e2e_hostile_log.xml"));
  const std::string from = "value=\"libtvsim_hostile_plugin.so\"";
  text.replace(text.find(from), from.size(), std::string("value=\"") + TVSIM_HOSTILE_PLUGIN + "\"");
  std::ofstream(root / "hostile.xml") << text;
  return root / "hostile.xml";
}

// A sweep over the hostile plugin: case 0 does nothing, case 1 hangs (and does not stop on
// SIGTERM).
fs::path hostile_sweep(const fs::path& root, const std::string& extra_attrs = "") {
  const fs::path file = root / "hang.xml";
  std::ofstream(file) << "<sweep name=\"hang\" scene=\"" << hostile_scene(root).string() << "\"" << extra_attrs
                      << ">\n  <set param=\"at\" value=\"0.05\"/>\n  <grid param=\"how\" values=\"none hang\"/>\n"
                      << "</sweep>\n";
  return file;
}

// Case 0 simulates 0.01 s; case 1 10^4 s, 10^8 steps (hours of wall time: it stops on SIGTERM).
fs::path slow_sweep(const fs::path& root, const std::string& extra_attrs = "") {
  const fs::path file = root / "slow.xml";
  std::ofstream(file) << "<sweep name=\"slow\" scene=\"" << hostile_scene(root).string() << "\"" << extra_attrs
                      << ">\n  <set param=\"how\" value=\"none\"/>\n  <grid param=\"duration\" values=\"0.01 10000\"/>\n"
                      << "</sweep>\n";
  return file;
}

std::string allow() { return " --allow-root " + fs::path(TVSIM_HOSTILE_PLUGIN).parent_path().string(); }

// There was no per-case timeout: a hanging case hung the campaign.
TEST(SweepLimits, ACaseThatRunsPastItsTimeoutIsFailedWithReasonTimeout) {
  auto root = fresh_dir("sweep_timeout");
  for (const bool in_file : {false, true}) {
    const fs::path sweep = slow_sweep(root, in_file ? " timeout=\"1.5\"" : "");
    const fs::path out = root / (in_file ? "file" : "cli");
    const auto t0 = std::chrono::steady_clock::now();
    auto r = run_tvsim("sweep " + sweep.string() + allow() + " --quiet --jobs 2 --out " + out.string() +
                           (in_file ? "" : " --timeout 1.5"), "sto");
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_LT(s, 30.0);
    const json t = json::parse(read_file(out / "results.json"));
    ASSERT_EQ(t["rows"].size(), 2u);
    EXPECT_EQ(t["rows"][0]["status"], "done") << in_file;
    EXPECT_EQ(t["rows"][1]["status"], "failed") << in_file;
    EXPECT_THAT(t["rows"][1]["reason"].get<std::string>(), HasSubstr("timeout: the case ran longer than 1.5 s"));
  }
  // One case alone too, one that does not stop on SIGTERM (killed after the grace time).
  auto r = run_tvsim("sweep " + hostile_sweep(root).string() + allow() + " --timeout 0.5 --case 1 --out " +
                         (root / "one").string(), "sto1");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("case 1: failed: timeout: the case ran longer than 0.5 s"));
  EXPECT_THAT(r.err, HasSubstr("by signal 9"));
  // The timeout is checked where it is given.
  r = run_tvsim("sweep " + hostile_sweep(root, " timeout=\"-1\"").string() + " --list", "sto2");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("hang.xml:1: error: <sweep>: timeout"));
  r = run_tvsim("sweep " + hostile_sweep(root).string() + " --list --timeout 0", "sto3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--timeout"));
}

// --case -1 ran the whole campaign. --jobs had no cap.
// --chunk 0 said "not in range 0 to 1.8e308".
TEST(SweepLimits, OptionsOutOfRangeAreRefusedOnTheCommandLine) {
  auto root = fresh_dir("sweep_opts");
  const std::string sweep = "sweep " + fixture("sweeps/gains.xml") + " --quiet --out " + (root / "c").string();
  struct Case {
    const char* args;
    const char* says;
  } cases[] = {{" --case -1", "expected a case number, 0 or more"},
               {" --jobs 0", "from 1 to 1024"},
               {" --jobs 100000", "from 1 to 1024"},
               {" --emit slurm --chunk 0", "cases per array task, 1 or more"}};
  for (const auto& c : cases) {
    auto r = run_tvsim(sweep + c.args, "opt");
    EXPECT_EQ(r.exit_code, 2) << c.args << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr(c.says)) << c.args << ": " << r.err;
    EXPECT_FALSE(fs::exists(root / "c" / "cases" / "000000")) << c.args;
  }
}

// --emit slurm ran case 0 on the login node (plugins included, no timeout) to
// measure memory. --array=0-999999 went past Slurm's default MaxArraySize.
TEST(SweepLimits, EmitSlurmRunsNoSceneCodeUnlessAskedAndHintsAtChunks) {
  auto root = fresh_dir("slurm_code");
  const std::string marker = (root / "marker").string();
  ::setenv("TVSIM_TEST_PLUGIN_MARKER", marker.c_str(), 1);
  const fs::path sweep = hostile_sweep(root);
  auto r = run_tvsim("sweep " + sweep.string() + allow() + " --emit slurm --out " + (root / "a").string(), "sl1");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(marker)) << "--emit slurm loaded the plugin";
  EXPECT_THAT(read_file(root / "a" / "sweep.sbatch"), HasSubstr("#SBATCH --mem=1G"));
  r = run_tvsim("sweep " + sweep.string() + allow() + " --emit slurm --measure-mem --out " + (root / "b").string(), "sl2");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(marker)) << "--measure-mem runs case 0";
  ::unsetenv("TVSIM_TEST_PLUGIN_MARKER");
  // 2000 cases in tasks of one: more than Slurm's default 1001.
  std::ofstream(root / "many.xml") << "<sweep name=\"many\" scene=\"" << fixture("sweeps/single_link_pd.xml")
                                   << "\">\n  <grid param=\"kp\" from=\"100\" to=\"200\" count=\"2000\"/>\n</sweep>\n";
  r = run_tvsim("sweep " + (root / "many.xml").string() + " --emit slurm --out " + (root / "m").string(), "sl3");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("MaxArraySize"));
  EXPECT_THAT(r.err, HasSubstr("--chunk 2"));
  EXPECT_THAT(read_file(root / "m" / "sweep.sbatch"), HasSubstr("--chunk 2 or more"));
}

// Workers always reported "signal 15" whatever the campaign got.
TEST(SweepLimits, WorkersReportTheSignalTheCampaignGot) {
  auto root = fresh_dir("sweep_sigint");
  const fs::path out = root / "c";
  // Two cases of 10^4 s at 0.1 ms steps (hours each): both still run at the signal.
  std::ofstream(root / "two.xml") << "<sweep name=\"two\" scene=\"" << hostile_scene(root).string()
                                  << "\">\n  <set param=\"how\" value=\"none\"/>\n"
                                  << "  <set param=\"duration\" value=\"10000\"/>\n"
                                  << "  <grid param=\"at\" values=\"1 2\"/>\n</sweep>\n";
  pid_t pid = spawn_tvsim({"sweep", (root / "two.xml").string(), "--allow-root",
                           fs::path(TVSIM_HOSTILE_PLUGIN).parent_path().string(), "--quiet", "--jobs", "2", "--out",
                           out.string()},
                          root);
  // Until the hanging case's worker has started its run.
  for (int i = 0; i < 1000 && !fs::exists(out / "cases" / "000001" / "manifest.json"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  kill(pid, SIGINT);
  EXPECT_EQ(wait_exit(pid), 1) << read_file(root / "stderr");
  const json t = json::parse(read_file(out / "results.json"));
  ASSERT_EQ(t["rows"].size(), 2u);
  for (int i : {0, 1}) {
    EXPECT_EQ(t["rows"][i]["status"], "interrupted") << i;
    EXPECT_THAT(t["rows"][i]["reason"].get<std::string>(), HasSubstr("signal 2")) << i;
  }
  // A case that does not stop (a plugin that hangs) is killed after the grace time and
  // recorded interrupted.
  pid = spawn_tvsim({"sweep", hostile_sweep(root).string(), "--allow-root",
                     fs::path(TVSIM_HOSTILE_PLUGIN).parent_path().string(), "--quiet", "--jobs", "2", "--out",
                     (root / "h").string()},
                    root);
  for (int i = 0; i < 1000 && !fs::exists(root / "h" / "cases" / "000001" / "manifest.json"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(pid, SIGINT);
  EXPECT_EQ(wait_exit(pid), 1);
  const json h = json::parse(read_file(root / "h" / "results.json"));
  EXPECT_EQ(h["rows"][1]["status"], "interrupted");
  EXPECT_THAT(h["rows"][1]["reason"].get<std::string>(), HasSubstr("did not stop within 5 s"));
}

// The scan of a campaign's recorded results ignored SIGINT and SIGTERM.
TEST(SweepLimits, ASignalStopsTheScanOfRecordedResults) {
  auto root = fresh_dir("sweep_scan");
  std::ofstream(root / "big.xml") << "<sweep name=\"big\" scene=\"" << fixture("sweeps/single_link_pd.xml")
                                  << "\">\n  <grid param=\"kp\" from=\"100\" to=\"200\" count=\"10\"/>\n"
                                  << "  <seeds count=\"1000000\"/>\n</sweep>\n";
  const fs::path out = root / "c";
  pid_t pid = spawn_tvsim({"sweep", (root / "big.xml").string(), "--quiet", "--jobs", "1", "--out", out.string()}, root);
  for (int i = 0; i < 1000 && !fs::exists(out / "sweep.json"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const auto t0 = std::chrono::steady_clock::now();
  kill(pid, SIGTERM);
  int status = 0;
  pid_t w = 0;
  for (int i = 0; i < 1500 && (w = waitpid(pid, &status, WNOHANG)) == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  if (w == 0) {
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_NE(w, 0) << "still scanning 30 s after SIGTERM";
  EXPECT_LT(s, 10.0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << read_file(root / "stderr");
  EXPECT_THAT(read_file(root / "stderr"), HasSubstr("interrupted while reading the cases' recorded results"));
  EXPECT_TRUE(fs::is_empty(out / "cases")) << "no case ran";
}

}  // namespace
