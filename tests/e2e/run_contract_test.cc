// The run-directory contract (docs/run-directory.md) as a user meets it: an existing
// --out, two writers, full disks, signals and crashes, metrics without samples, what
// `check` refuses, invalid UTF-8, frames that cannot be written.
#include <signal.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <thread>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <cstdlib>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/common/gltf_fixture.h"
#include "tests/e2e/cli_helpers.h"
#include "tests/e2e/small_disk.h"

namespace fs = std::filesystem;
using namespace tvsim::testing;
using ::testing::HasSubstr;
using ::testing::Not;
using nlohmann::json;

namespace {

json summary_of(const fs::path& d) { return json::parse(read_file(d / "summary.json")); }

std::string plugin_args(const char* lib) {
  fs::path p(lib);
  return " --set plugin=" + p.string() + " --allow-root " + p.parent_path().string();
}

// Every row of a log is whole: it ends with a newline and has the header's field count.
void expect_whole_rows(const fs::path& log) {
  const std::string text = read_file(log);
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n') << "the last row of " << log << " is cut";
  auto rows = lines(text);
  auto fields = [](const std::string& s) { return std::count(s.begin(), s.end(), ','); };
  for (const auto& r : rows) ASSERT_EQ(fields(r), fields(rows[0])) << log << ": " << r;
}

void wait_for(const fs::path& p, int ms = 20000) {
  for (int i = 0; i < ms / 20 && !fs::exists(p); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
}

// ---------------------------------------------------------------- an existing --out

// Failure 1: a re-run that fails at start-up (a mesh that does not load) destroyed the
// previous run (header-only log beside the old summary).
TEST(RunDirectory, ARefusedRerunLeavesThePreviousRunWhole) {
  auto root = fresh_dir("refused_rerun");
  fs::copy(fixture("startup/mesh_empty.xml"), root / "scene.xml");
  fs::copy(fixture("startup/empty.obj"), root / "empty.obj");
  auto out = root / "run";
  auto first = run_tvsim("run " + fixture("scenes/e2e_long.xml") + " --quiet --max-steps 2000 --out " + out.string(), "rr1");
  // The first run stops after 2000 steps (interrupted); it is a complete run.
  ASSERT_EQ(first.exit_code, 1) << first.err;
  const std::string log = read_file(out / "log.csv"), summary = read_file(out / "summary.json");
  ASSERT_THAT(log, HasSubstr("\n1,"));
  for (const char* flag : {"", " --overwrite"}) {
    auto second = run_tvsim("run " + (root / "scene.xml").string() + " --quiet --out " + out.string() + flag, "rr2");
    EXPECT_EQ(second.exit_code, 2) << flag << ": " << second.err;
    EXPECT_EQ(read_file(out / "log.csv"), log) << flag;
    EXPECT_EQ(read_file(out / "summary.json"), summary) << flag;
    EXPECT_FALSE(fs::exists(root / "run.unfinished")) << flag;
  }
}

TEST(RunDirectory, ADirectoryThatHoldsARunIsRefusedWithoutOverwrite) {
  auto out = fresh_dir("no_overwrite") / "run";
  ASSERT_EQ(run_tvsim("run " + fixture("scenes/minimal.xml") + " --quiet --no-frames --out " + out.string(), "no1").exit_code, 0);
  const std::string summary = read_file(out / "summary.json");
  auto again = run_tvsim("run " + fixture("scenes/minimal.xml") + " --quiet --no-frames --out " + out.string(), "no2");
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_THAT(again.err, HasSubstr("--overwrite"));
  EXPECT_EQ(read_file(out / "summary.json"), summary);
  // A directory with other files is never written into.
  auto foreign = fresh_dir("foreign");
  std::ofstream(foreign / "notes.txt") << "mine\n";
  auto f = run_tvsim("run " + fixture("scenes/minimal.xml") + " --quiet --no-frames --overwrite --out " + foreign.string(), "no3");
  EXPECT_EQ(f.exit_code, 2);
  EXPECT_THAT(f.err, HasSubstr("holds no tvsim run"));
  EXPECT_EQ(read_file(foreign / "notes.txt"), "mine\n");
  EXPECT_FALSE(fs::exists(foreign / "summary.json"));
}

// Failure 1 (second half): a shorter re-run left the previous run's extra frames beside
// the new ones.
TEST(RunDirectory, OverwriteReplacesTheWholeRunWhenTheNewOneEnds) {
  auto out = fresh_dir("overwrite") / "run";
  auto count_frames = [&] {
    int n = 0;
    for (const auto& e : fs::directory_iterator(out / "frames" / "side")) n += e.path().extension() == ".png";
    return n;
  };
  auto a = run_tvsim("run " + fixture("scenes/e2e_frames.xml") + " --quiet --out " + out.string(), "ow1");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(count_frames(), 51);  // 0.5 s every 10 ms
  auto b = run_tvsim("run " + fixture("scenes/e2e_frames.xml") + " --quiet --set duration=0.1 --overwrite --out " +
                         out.string(), "ow2");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_EQ(count_frames(), 11) << "only the new run's frames";
  EXPECT_EQ(summary_of(out)["simulated_time"].get<double>(), 0.1);
  EXPECT_FALSE(fs::exists(out.string() + ".unfinished"));
  EXPECT_FALSE(fs::exists(out / ".tvsim.lock"));
  EXPECT_FALSE(fs::exists(out / ".tvsim.reserve"));
}

// Failure 3: two runs on the same --out interleaved their rows and both exited 0.
TEST(RunDirectory, ASecondWriterIsRefusedWhileTheFirstRuns) {
  auto root = fresh_dir("two_writers");
  auto out = root / "run";
  pid_t first = spawn_tvsim({"run", fixture("scenes/e2e_long.xml"), "--quiet", "--out", out.string()}, root);
  wait_for(out / "manifest.json");
  ASSERT_TRUE(fs::exists(out / "manifest.json"));
  for (const std::vector<std::string>& extra : {std::vector<std::string>{}, std::vector<std::string>{"--overwrite"}}) {
    auto d = fresh_dir("two_writers_second");
    std::vector<std::string> args{"run", fixture("scenes/e2e_long.xml"), "--quiet", "--out", out.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    pid_t second = spawn_tvsim(args, d);
    // It must be refused at once; one that runs alongside the first is stopped here.
    int status = 0;
    pid_t w = 0;
    for (int i = 0; i < 500 && (w = waitpid(second, &status, WNOHANG)) == 0; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (w == 0) {
      kill(second, SIGKILL);
      waitpid(second, &status, 0);
      ADD_FAILURE() << "a second writer ran in the same directory alongside the first";
      continue;
    }
    const std::string err = read_file(d / "stderr");
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << err;
    EXPECT_THAT(err, HasSubstr("being written by another tvsim"));
    EXPECT_THAT(err, HasSubstr("pid " + std::to_string(first)));
  }
  kill(first, SIGTERM);
  EXPECT_EQ(wait_exit(first), 1);
  EXPECT_EQ(summary_of(out)["status"], "interrupted");
  expect_whole_rows(out / "log.csv");
}

// ---------------------------------------------------------------- full disks (failure 2)

TEST(FullDisk, ARunThatFillsTheDiskEndsWithAnIoErrorSummaryAndWholeRows) {
  SmallDisk disk("full_run");
  REQUIRE_SMALL_DISK(disk);
  auto out = disk.dir() / "run";
  auto r = run_tvsim("run " + fixture("scenes/e2e_big_log.xml") + " --out " + out.string(), "full1");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_THAT(r.err, HasSubstr("No space left on device"));
  json s = summary_of(out);
  EXPECT_EQ(s["status"], "io_error");
  EXPECT_THAT(s["reason"].get<std::string>(), HasSubstr("log.csv"));
  EXPECT_LT(s["simulated_time"].get<double>(), 20.0) << "the run stops at the I/O error";
  expect_whole_rows(out / "log.csv");
  EXPECT_EQ(s["log"]["rows"].get<size_t>(), lines(read_file(out / "log.csv")).size() - 1);
  for (const auto& e : fs::directory_iterator(out)) EXPECT_NE(e.path().extension(), ".tmp") << e.path();
}

// With less and less room: every outcome is either no run at all (there was no room to
// start, nothing left behind) or a run whose summary says io_error, never a "running" or
// "done" summary over a cut log, nor a lone .tmp file.
TEST(FullDisk, WithAnyAmountOfRoomTheRunEndsWithASummaryOrDoesNotStart) {
  SmallDisk disk("full_sizes");
  REQUIRE_SMALL_DISK(disk);
  int started = 0, refused = 0;
  for (long free_kb : {0L, 4L, 40L, 200L, 260L, 300L, 600L, 1200L}) {
    disk.fill_leaving(free_kb);
    const auto out = disk.dir() / ("run" + std::to_string(free_kb));
    auto r = run_tvsim("run " + fixture("scenes/e2e_big_log.xml") + " --quiet --out " + out.string(), "fs");
    EXPECT_EQ(r.exit_code, 3) << free_kb << " kB: " << r.err;
    if (fs::exists(out / "summary.json")) {
      ++started;
      json s = summary_of(out);
      EXPECT_EQ(s["status"], "io_error") << free_kb << " kB";
      expect_whole_rows(out / "log.csv");
      EXPECT_EQ(s["log"]["rows"].get<size_t>(), lines(read_file(out / "log.csv")).size() - 1) << free_kb;
    } else {
      ++refused;
      EXPECT_FALSE(fs::exists(out)) << free_kb << " kB: a run that cannot start leaves nothing";
      EXPECT_THAT(r.err, HasSubstr("No space left on device")) << free_kb;
    }
    std::error_code ec;
    fs::remove_all(out, ec);
  }
  EXPECT_GT(started, 0);
  EXPECT_GT(refused, 0);
}

// A sweep on a full disk aborted with no results table (exit 2, as if bad input).
TEST(FullDisk, ASweepOnAFullDiskWritesItsTableOrSaysWhereTheResultsAre) {
  SmallDisk disk("full_sweep");
  REQUIRE_SMALL_DISK(disk);
  int failed_with_table = 0;
  for (long free_kb : {20L, 150L, 300L, 700L}) {
    disk.fill_leaving(free_kb);
    const auto out = disk.dir() / ("sweep" + std::to_string(free_kb));
    auto r = run_tvsim("sweep " + fixture("sweeps/gains.xml") + " --jobs 2 --keep logs --quiet --out " + out.string(), "fsw");
    EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 3) << free_kb << " kB: exit " << r.exit_code << ": " << r.err;
    if (fs::exists(out / "results.csv")) {
      EXPECT_EQ(lines(read_file(out / "results.csv")).size(), 5u) << free_kb;
      if (r.exit_code == 3) {
        ++failed_with_table;
        EXPECT_THAT(read_file(out / "results.csv"), HasSubstr(",io_error,")) << free_kb;
      }
    } else {
      EXPECT_EQ(r.exit_code, 3) << free_kb;
      EXPECT_THAT(r.err, ::testing::AnyOf(HasSubstr("results table"), HasSubstr("No space left on device"))) << free_kb;
    }
    std::error_code ec;
    fs::remove_all(out, ec);
  }
  EXPECT_GT(failed_with_table, 0) << "some room should let the campaign fail a case and still write its table";
}

// ---------------------------------------------------------------- signals and crashes (failure 10)

TEST(Signals, SighupEndsTheRunWithAnInterruptedSummaryAndWholeRows) {
  auto root = fresh_dir("sighup");
  auto out = root / "run";
  pid_t pid = spawn_tvsim({"run", fixture("scenes/e2e_long.xml"), "--quiet", "--out", out.string()}, root);
  wait_for(out / "manifest.json");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(pid, SIGHUP);
  EXPECT_EQ(wait_exit(pid), 1);
  json s = summary_of(out);
  EXPECT_EQ(s["status"], "interrupted");
  EXPECT_THAT(s["reason"].get<std::string>(), HasSubstr("signal 1"));
  expect_whole_rows(out / "log.csv");
  EXPECT_EQ(s["log"]["rows"].get<size_t>(), lines(read_file(out / "log.csv")).size() - 1);
}

TEST(Signals, SigkillLeavesARunningSummaryAndWholeRows) {
  auto root = fresh_dir("sigkill");
  auto out = root / "run";
  pid_t pid = spawn_tvsim({"run", fixture("scenes/e2e_big_log.xml"), "--quiet", "--out", out.string()}, root);
  wait_for(out / "manifest.json");
  // Until the log holds some rows (a loaded machine may take longer than a fixed pause).
  for (int i = 0; i < 1000 && lines(read_file(out / "log.csv")).size() <= 10; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  kill(pid, SIGKILL);
  int status = wait_status(pid);
  ASSERT_TRUE(WIFSIGNALED(status));
  json s = summary_of(out);  // readable
  EXPECT_EQ(s["status"], "running") << "recognisably unfinished";
  EXPECT_EQ(s["pid"].get<long>(), long(pid));
  EXPECT_THAT(s["reason"].get<std::string>(), HasSubstr("killed"));
  // SIGKILL may stop the kernel inside a write at a 4 kB page (docs/run-directory.md): a
  // last line without its newline is cut; every row before it is whole.
  std::string text = read_file(out / "log.csv");
  if (!text.empty() && text.back() != '\n') text.erase(text.rfind('\n') + 1);
  const fs::path whole = root / "whole.csv";
  std::ofstream(whole) << text;
  expect_whole_rows(whole);
  EXPECT_GT(lines(text).size(), 10u);
}

TEST(Signals, ACrashInAPluginLeavesACrashedSummary) {
  // In a sanitizer build AddressSanitizer would take the SIGSEGV first and abort: the
  // child leaves it to tvsim's own handler, which is what this test is about.
  const char* asan = std::getenv("ASAN_OPTIONS");
  const std::string opts = asan && *asan ? std::string(asan) + ":handle_segv=0" : std::string("handle_segv=0");
  setenv("ASAN_OPTIONS", opts.c_str(), 1);
  for (const char* how : {"abort", "segv"}) {
    auto root = fresh_dir(std::string("crash_") + how);
    auto out = root / "run";
    pid_t pid = spawn_tvsim({"run", fixture("scenes/e2e_hostile.xml"), "--quiet", "--set",
                             std::string("plugin=") + TVSIM_HOSTILE_PLUGIN, "--allow-root",
                             fs::path(TVSIM_HOSTILE_PLUGIN).parent_path().string(), "--set",
                             std::string("how=") + how, "--out", out.string()},
                            root);
    int status = wait_status(pid);
    ASSERT_TRUE(WIFSIGNALED(status)) << how << ": " << read_file(root / "stderr");
    EXPECT_EQ(WTERMSIG(status), std::string(how) == "abort" ? SIGABRT : SIGSEGV);
    json s = summary_of(out);
    EXPECT_EQ(s["status"], "crashed") << how;
    EXPECT_THAT(s["reason"].get<std::string>(), HasSubstr(std::string(how) == "abort" ? "SIGABRT" : "SIGSEGV"));
    // The crash is at t = 0.2 s (dt = 1 ms): 200 steps taken.
    EXPECT_EQ(s["steps"].get<long>(), 200) << how;
    EXPECT_EQ(s["scene"].get<std::string>(), fixture("scenes/e2e_hostile.xml"));
    expect_whole_rows(out / "log.csv");
  }
}

// ---------------------------------------------------------------- metrics (failure 4)

TEST(Metrics, ADivergedRunHasNoTrackingMetricsRatherThanPerfectOnes) {
  auto out = fresh_dir("diverged") / "run";
  auto r = run_tvsim("run " + fixture("scenes/e2e_diverge_pd.xml") + " --quiet --out " + out.string(), "div");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  json s = summary_of(out);
  ASSERT_EQ(s["status"], "failed");
  ASSERT_LT(s["simulated_time"].get<double>(), 0.5) << "the run must fail before the transient ends";
  for (const char* m : {"ctl.e1_rms", "ctl.e1_peak", "ctl.tau1_peak", "ctl.tau1_rms", "ctl.tau1_tv_rate"}) {
    ASSERT_TRUE(s["metrics"].contains(m)) << m;
    EXPECT_TRUE(s["metrics"][m]["value"].is_null()) << m << " = " << s["metrics"][m].dump();
    EXPECT_THAT(s["metrics"][m].value("reason", ""), HasSubstr("no samples")) << m;
  }
  // Failure 15: with decimation 1 the diverged state is the last row of the log.
  auto rows = lines(read_file(out / "log.csv"));
  const double last_t = std::stod(rows.back().substr(0, rows.back().find(',')));
  EXPECT_DOUBLE_EQ(last_t, s["simulated_time"].get<double>());
}

// ---------------------------------------------------------------- check runs no plugin code (failure 5)

TEST(Check, RunsNoPluginCodeUnlessAskedTo) {
  auto root = fresh_dir("check_plugin");
  const std::string marker = (root / "marker").string();
  ::setenv("TVSIM_TEST_PLUGIN_MARKER", marker.c_str(), 1);
  auto r = run_tvsim("check " + fixture("scenes/e2e_hostile.xml") + plugin_args(TVSIM_HOSTILE_PLUGIN), "chk");
  EXPECT_FALSE(fs::exists(marker)) << "check ran the plugin's constructor";
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("e2e_hostile.xml:"));
  EXPECT_THAT(r.err, HasSubstr("--load-plugins"));
  auto loaded = run_tvsim("check " + fixture("scenes/e2e_hostile.xml") + plugin_args(TVSIM_HOSTILE_PLUGIN) +
                              " --load-plugins", "chk2");
  EXPECT_EQ(loaded.exit_code, 0) << loaded.err;
  EXPECT_TRUE(fs::exists(marker)) << "--load-plugins loads the library";
  ::unsetenv("TVSIM_TEST_PLUGIN_MARKER");
}

// A scene whose log and plots select only the plugin controller's channels: without
// --load-plugins those channels are unknown, so check refuses it at the <plugin> line (the
// refusal that says what to do), not at the log's pattern; with the plugin loaded it passes.
TEST(Check, RefusesAnUnloadedPluginAtItsLineBeforeItsChannels) {
  auto r = run_tvsim("check " + fixture("scenes/e2e_plugin_channels.xml") + plugin_args(TVSIM_EXAMPLE_PLUGIN), "chkch");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("e2e_plugin_channels.xml:14: error: <plugin>"));
  EXPECT_THAT(r.err, HasSubstr("--load-plugins"));
  EXPECT_THAT(r.err, Not(HasSubstr("matches no"))) << r.err;
  auto loaded = run_tvsim("check --load-plugins " + fixture("scenes/e2e_plugin_channels.xml") +
                              plugin_args(TVSIM_EXAMPLE_PLUGIN), "chkch2");
  EXPECT_EQ(loaded.exit_code, 0) << loaded.err;
}

// Failure 15: a plugin replaced a built-in controller of the same name silently.
TEST(Check, APluginThatRegistersABuiltInNameIsRefused) {
  for (const char* cmd : {"check --load-plugins ", "run --quiet --no-frames --out /nonexistent-tvsim-dir "}) {
    auto r = run_tvsim(cmd + fixture("scenes/e2e_shadow.xml") + plugin_args(TVSIM_SHADOW_PLUGIN), "shadow");
    EXPECT_EQ(r.exit_code, 2) << cmd << r.err;
    EXPECT_THAT(r.err, HasSubstr("e2e_shadow.xml:11: error: <plugin>"));
    EXPECT_THAT(r.err, HasSubstr("controller type 'pd'"));
  }
  EXPECT_FALSE(fs::exists("/nonexistent-tvsim-dir"));
}

// ---------------------------------------------------------------- check == run (failures 7, 8)

struct Outcome {
  int exit_code;
  std::string first_line;
};

Outcome outcome(const CommandResult& r) { return {r.exit_code, r.err.substr(0, r.err.find('\n'))}; }

// `check` and `run` (one step) on one scene: they must agree on whether the run starts,
// and on the error when it does not; a refused run writes nothing.
std::string disagreement(const fs::path& scene_path, const std::string& tag) {
  std::string extra, load;
  if (read_file(scene_path).find("${plugin}") != std::string::npos) {
    load = "--load-plugins ";
    const std::string text = read_file(scene_path);
    const char* lib = text.find("hostile") != std::string::npos  ? TVSIM_HOSTILE_PLUGIN
                      : text.find("shadow") != std::string::npos ? TVSIM_SHADOW_PLUGIN
                                                                 : TVSIM_EXAMPLE_PLUGIN;
    extra = plugin_args(lib);
  }
  const auto out = fresh_dir("agree_" + tag) / "run";
  const Outcome c = outcome(run_tvsim("check " + load + scene_path.string() + extra, "c_" + tag));
  const Outcome r = outcome(run_tvsim("run --quiet --max-steps 1 --out " + out.string() + " " + scene_path.string() + extra,
                                      "r_" + tag));
  const bool check_ok = c.exit_code == 0, run_started = r.exit_code == 0 || r.exit_code == 1;
  if (check_ok != run_started || (!check_ok && c.first_line != r.first_line))
    return fmt::format("{}: check exit {} '{}', run exit {} '{}'", scene_path.string(), c.exit_code, c.first_line,
                       r.exit_code, r.first_line);
  if (!run_started && fs::exists(out)) return scene_path.string() + ": a refused run left " + out.string();
  if (run_started && !fs::exists(out / "summary.json")) return scene_path.string() + ": the run wrote no summary";
  return "";
}

TEST(CheckAndRun, AgreeOnEveryFixtureAndEveryShippedScene) {
  std::vector<fs::path> all;
  // Scenes, sweep files (refused by both), and the URDF and MJCF models of the importer's
  // tests (run and check take a bare model too).
  for (const std::string& dir : std::vector<std::string>{fixture("scenes"), fixture("malformed"), fixture("startup"), fixture("sweeps"),
                                fixture("soak"), scene("scenes"), scene("tests/import/models"), scene("tests/import/malformed")})
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".xml" || e.path().extension() == ".urdf") all.push_back(e.path());
  std::sort(all.begin(), all.end());
  ASSERT_GT(all.size(), 100u);
  std::vector<std::string> problems(all.size());
  // Two at a time (the machine has two cores).
  std::vector<std::thread> workers;
  for (int w = 0; w < 2; ++w)
    workers.emplace_back([&, w] {
      for (size_t i = size_t(w); i < all.size(); i += 2)
        problems[i] = disagreement(all[i], std::to_string(i));
    });
  for (auto& t : workers) t.join();
  for (size_t i = 0; i < all.size(); ++i) EXPECT_EQ(problems[i], "");
  RecordProperty("scenes", int(all.size()));
}

// Each start-up fixture parses, but the run refuses it before its first step: check must
// refuse it too, with the file, the line and the element.
TEST(CheckAndRun, CheckRefusesWhatRunRefusesAtStartUp) {
  struct Case {
    const char* fixture;
    int line;
    const char* element;
    const char* detail;
  } cases[] = {
      {"mesh_empty", 8, "mesh", "empty.obj"},
      {"mesh_corrupt", 8, "mesh", "corrupt.stl"},
      {"overlay_unknown", 12, "camera", "unknown parameter 'nonsense'"},
      {"overlay_channel_missing", 12, "camera", "not in the log"},
      {"trail_length_negative", 13, "camera", "trail.tip.length"},
      {"log_matches_nothing", 11, "log", "'nothing.*' matches no channel"},
      {"plot_matches_nothing", 12, "plot", "matches no logged channel"},
      {"controller_hex_parameter", 11, "controller", "'0x10'"},
      {"controller_double_comma", 11, "controller", "'1,,2'"},
      {"element_name_twice", 10, "sensor", "give each element of body 'pendulum' a name of its own"},
  };
  for (const auto& c : cases) {
    const std::string path = fixture(std::string("startup/") + c.fixture + ".xml");
    auto r = run_tvsim("check " + path, std::string("st_") + c.fixture);
    EXPECT_EQ(r.exit_code, 2) << c.fixture << ": " << r.err << r.out;
    const std::string prefix = path + ":" + std::to_string(c.line) + ": error: <" + c.element + ">: ";
    EXPECT_EQ(r.err.substr(0, prefix.size()), prefix) << c.fixture << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr(c.detail)) << c.fixture;
  }
}

// Failure 7: invalid UTF-8 ended in a JSON library exception with a header-only log.
TEST(InvalidUtf8, ALatin1SceneAndALatin1OutAreBadInputBeforeAnythingIsWritten) {
  auto c = run_tvsim("check " + fixture("malformed/latin1_text.xml"), "l1");
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_THAT(c.err, HasSubstr("latin1_text.xml:1: error: <xml>: invalid UTF-8"));
  auto root = fresh_dir("latin1_out");
  const std::string out = (root / "r\xe9sultat").string();
  auto r = run_tvsim("run " + fixture("scenes/minimal.xml") + " --quiet --out '" + out + "'", "l2");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("not valid UTF-8"));
  EXPECT_FALSE(fs::exists(out));
}

// ---------------------------------------------------------------- frames (failures 9, 15)

// Failure 9: with the frames folder read-only the run said done, exit 0. (Root ignores
// permission bits, so the folder is made read-only by a read-only bind mount.)
TEST(Frames, AFramesFolderThatCannotBeWrittenIsAnIoError) {
  auto root = fresh_dir("frames_ro");
  auto out = root / "run";
  pid_t pid = spawn_tvsim({"run", fixture("scenes/e2e_frames.xml"), "--set", "duration=30", "--quiet", "--out",
                           out.string()},
                          root);
  const fs::path frames = out / "frames" / "side";
  wait_for(frames / "000001.png");
  bool ro = false;
  if (::mount(frames.c_str(), frames.c_str(), nullptr, MS_BIND, nullptr) == 0) {
    ro = ::mount(nullptr, frames.c_str(), nullptr, MS_BIND | MS_REMOUNT | MS_RDONLY, nullptr) == 0;
    if (!ro) ::umount2(frames.c_str(), MNT_DETACH);
  }
  if (!ro) {
    kill(pid, SIGKILL);
    wait_exit(pid);
    GTEST_SKIP() << "cannot make a read-only bind mount here: " << std::strerror(errno);
  }
  const int code = wait_exit(pid);
  ::umount2(frames.c_str(), MNT_DETACH);
  EXPECT_EQ(code, 3);
  json s = summary_of(out);
  EXPECT_EQ(s["status"], "io_error");
  EXPECT_THAT(s["reason"].get<std::string>(), HasSubstr("frames"));
  EXPECT_LT(s["simulated_time"].get<double>(), 30.0) << "the run stops at the failure";
  EXPECT_FALSE(s["frames"]["errors"].empty());
}

bool ffmpeg_on_path() { return std::system("command -v ffmpeg >/dev/null 2>&1") == 0; }

// Failure 15: an --out starting with '-' broke the video silently (ffmpeg took it for an option).
TEST(Frames, AnOutStartingWithADashGetsItsVideo) {
  if (!ffmpeg_on_path()) GTEST_SKIP() << "ffmpeg is not installed (Debian package ffmpeg)";
  auto root = fresh_dir("dash_out");
  const std::string cmd = "cd " + root.string() + " && " + tvsim_binary() + " run " + fixture("scenes/e2e_video.xml") +
                          " --quiet --out=-video > stdout 2> stderr";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << read_file(root / "stderr");
  json s = summary_of(root / "-video");
  EXPECT_TRUE(s["frames"]["warnings"].empty()) << s["frames"]["warnings"].dump();
  EXPECT_EQ(s["frames"]["cameras"]["side"]["video"], "video.mp4");
  EXPECT_GT(fs::file_size(root / "-video" / "video.mp4"), 100u);
}

}  // namespace

namespace {

// Failure 6: a glTF's buffer and an OBJ's mtllib could name ../outside/..., and assimp
// read them. The scene, its meshes and their side files must all lie under the allowed
// roots (the scene's folder, assets/, --allow-root).
TEST(Meshes, SideFilesOutsideTheAllowedRootsAreRefused) {
  auto root = fresh_dir("mesh_roots");
  fs::create_directories(root / "scene");
  fs::create_directories(root / "outside");
  // A glTF whose buffer is outside, from the fixture's embedded one.
  const tvsim::test::GltfFixture g = tvsim::test::split_gltf_buffer(read_file(fixture("meshes/tetra.gltf")));
  std::ofstream(root / "outside" / "tetra.bin", std::ios::binary) << g.bin;
  std::ofstream(root / "scene" / "tetra.gltf") << g.with_uri("../outside/tetra.bin");
  // An OBJ whose material library is outside.
  std::ofstream(root / "outside" / "tetra.mtl") << read_file(fixture("meshes/tetra.mtl"));
  std::string obj = read_file(fixture("meshes/tetra.obj"));
  obj.replace(obj.find("mtllib tetra.mtl"), 16, "mtllib ../outside/tetra.mtl");
  std::ofstream(root / "scene" / "tetra.obj") << obj;
  for (const char* mesh : {"tetra.gltf", "tetra.obj"}) {
    const fs::path scene_path = root / "scene" / (std::string("mesh_") + mesh + ".xml");
    std::ofstream(scene_path) << "<tvsim>\n  <physics dt=\"0.001\" duration=\"0.01\"/>\n"
                                 "  <multibody name=\"b\" base=\"fixed\">\n    <link name=\"l\" parent=\"base\">\n"
                                 "      <joint name=\"j\" type=\"revolute\" axis=\"0 0 1\"/>\n"
                                 "      <inertial mass=\"1\" diag=\"1 1 1\"/>\n"
                                 "      <visual type=\"mesh\" file=\"" << mesh << "\"/>\n    </link>\n  </multibody>\n"
                                 "  <camera name=\"c\" eye=\"3 -3 2\" width=\"32\" height=\"32\" period=\"0.005\"/>\n</tvsim>\n";
    const auto out = root / (std::string("run_") + mesh);
    auto r = run_tvsim("run " + scene_path.string() + " --quiet --out " + out.string(), "mesh_run");
    EXPECT_EQ(r.exit_code, 2) << mesh << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr(std::string("mesh_") + mesh + ".xml:7: error: <mesh>")) << mesh;
    EXPECT_THAT(r.err, HasSubstr("outside the allowed roots")) << mesh;
    EXPECT_THAT(r.err, HasSubstr(std::string("outside/tetra.") + (std::string(mesh) == "tetra.gltf" ? "bin" : "mtl")));
    EXPECT_FALSE(fs::exists(out)) << mesh;
    auto c = run_tvsim("check " + scene_path.string(), "mesh_check");
    EXPECT_EQ(c.exit_code, 2) << mesh << ": " << c.err;
    // Allowing the folder lets the mesh load.
    auto ok = run_tvsim("check " + scene_path.string() + " --allow-root " + (root / "outside").string(), "mesh_ok");
    EXPECT_EQ(ok.exit_code, 0) << mesh << ": " << ok.err;
  }
}

}  // namespace
