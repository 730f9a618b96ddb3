// --overwrite replaces only what tvsim wrote (docs/run-directory.md): a directory that
// holds anything else, one inside a run directory or one that holds a run deeper down is
// refused with or without the flag; "D/", "D/." and a link to D are D; a replacing run
// that does not end done leaves the previous run where it was and stays in D.unfinished.
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/e2e/cli_helpers.h"
#include "tests/e2e/small_disk.h"

namespace fs = std::filesystem;
using namespace tvsim::testing;
using ::testing::HasSubstr;
using ::testing::Not;
using nlohmann::json;

namespace {

const std::string kRun = "run " + fixture("scenes/minimal.xml") + " --quiet --no-frames ";

json summary_of(const fs::path& d) { return json::parse(read_file(d / "summary.json")); }

// A finished run in `out` (2 s of the minimal pendulum).
void make_run(const fs::path& out, const std::string& extra = "") {
  auto r = run_tvsim(kRun + "--out " + out.string() + " " + extra, "mk");
  ASSERT_EQ(r.exit_code, 0) << r.err;
}

// Every file below d with its bytes.
std::map<std::string, std::string> snapshot(const fs::path& d) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::recursive_directory_iterator(d))
    if (e.is_regular_file()) m[fs::relative(e.path(), d).string()] = read_file(e.path());
  return m;
}

// A directory holding a manifest.json ({}) and the user's thesis was emptied.
TEST(Overwrite, ADirectoryWithAnEmptyManifestIsNotARun) {
  auto p = fresh_dir("ow_fake") / "p";
  fs::create_directories(p);
  std::ofstream(p / "manifest.json") << "{}\n";
  std::ofstream(p / "thesis.tex") << "my thesis\n";
  for (const char* flag : {"", "--overwrite"}) {
    auto r = run_tvsim(kRun + "--out " + p.string() + " " + flag, "fake");
    EXPECT_EQ(r.exit_code, 2) << flag << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr("holds no tvsim run")) << flag;
    EXPECT_THAT(r.err, Not(HasSubstr("pass --overwrite"))) << flag;
    EXPECT_EQ(read_file(p / "thesis.tex"), "my thesis\n") << flag;
    EXPECT_EQ(read_file(p / "manifest.json"), "{}\n") << flag;
  }
  // A summary.json that is not tvsim's either.
  fs::remove(p / "manifest.json");
  std::ofstream(p / "summary.json") << "{\"total\": 3}\n";
  auto r = run_tvsim(kRun + "--overwrite --out " + p.string(), "fake2");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(read_file(p / "thesis.tex"), "my thesis\n");
}

// A real run directory with the user's notes added lost the notes.
TEST(Overwrite, ARunWithTheUsersFilesIsRefusedNamingTheFirstStranger) {
  auto root = fresh_dir("ow_notes");
  auto out = root / "run";
  make_run(out);
  std::ofstream(out / "notes.txt") << "keep me\n";
  std::ofstream(out / "zz.txt") << "me too\n";
  const auto before = snapshot(out);
  for (const char* flag : {"", "--overwrite"}) {
    auto r = run_tvsim(kRun + "--out " + out.string() + " " + flag, "notes");
    EXPECT_EQ(r.exit_code, 2) << flag << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr("'notes.txt', which tvsim did not write")) << flag;
    EXPECT_EQ(snapshot(out), before) << flag;
  }
  // In a folder of the run too, and a folder of the user's.
  fs::remove(out / "notes.txt");
  fs::remove(out / "zz.txt");
  fs::create_directories(out / "scene" / "mine");
  auto r = run_tvsim(kRun + "--overwrite --out " + out.string(), "notes2");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("'scene/mine/'"));
  fs::remove(out / "scene" / "mine");
  // With nothing but the run it is replaced.
  r = run_tvsim(kRun + "--overwrite --set q0=0.25 --out " + out.string(), "notes3");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(json::parse(read_file(out / "manifest.json"))["parameters"]["q0"]["value"], "0.25");
}

// --out D/inner was accepted inside a run directory (even while D was being
// written), and a later --overwrite of D deleted it.
TEST(Overwrite, NoRunInsideARunAndNoneThatHoldsOne) {
  auto root = fresh_dir("ow_nested");
  auto outer = root / "outer";
  make_run(outer);
  auto r = run_tvsim(kRun + "--out " + (outer / "inner").string(), "nest1");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("inside the run directory"));
  EXPECT_FALSE(fs::exists(outer / "inner"));
  // Deeper, and while the outer one is being written.
  auto live = root / "live";
  pid_t pid = spawn_tvsim({"run", fixture("scenes/e2e_long.xml"), "--quiet", "--out", live.string()}, root);
  for (int i = 0; i < 1000 && !fs::exists(live / "manifest.json"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  r = run_tvsim(kRun + "--out " + (live / "a" / "b").string(), "nest2");
  kill(pid, SIGTERM);
  wait_exit(pid);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_FALSE(fs::exists(live / "a"));
  // A directory that holds a run below it is not a run to replace.
  auto holder = root / "holder";
  make_run(holder / "sub");
  r = run_tvsim(kRun + "--overwrite --out " + holder.string(), "nest3");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(fs::exists(holder / "sub" / "summary.json"));
}

// "D/" exited 3 and left the new run inside the old one as D/.tvsim-next; "D/."
// gave D/..tvsim-next.
TEST(Overwrite, ATrailingSlashOrDotNamesTheSameDirectory) {
  for (const char* tail : {"/", "/.", "//", "/./"}) {
    auto root = fresh_dir("ow_slash");
    auto out = root / "run";
    make_run(out);
    auto r = run_tvsim(kRun + "--overwrite --set q0=0.25 --out " + out.string() + tail, "slash");
    EXPECT_EQ(r.exit_code, 0) << tail << ": " << r.err;
    EXPECT_EQ(json::parse(read_file(out / "manifest.json"))["parameters"]["q0"]["value"], "0.25") << tail;
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(root)) names.push_back(e.path().filename().string());
    EXPECT_EQ(names, std::vector<std::string>{"run"}) << tail;
    for (const auto& e : fs::directory_iterator(out))
      EXPECT_THAT(e.path().filename().string(), Not(HasSubstr("tvsim-next"))) << tail;
  }
}

// With a link as --out the link became a real directory and the target kept
// the old run.
TEST(Overwrite, ALinkIsFollowedAndTheRunReplacedInsideItsTarget) {
  auto root = fresh_dir("ow_link");
  auto target = root / "target";
  make_run(target);
  fs::create_directory_symlink(target, root / "link");
  auto r = run_tvsim(kRun + "--overwrite --set q0=0.25 --out " + (root / "link").string(), "link");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(root / "link")) << "the link stays a link";
  EXPECT_EQ(json::parse(read_file(target / "manifest.json"))["parameters"]["q0"]["value"], "0.25");
  // A dangling link is refused, clearly.
  fs::create_directory_symlink(root / "nowhere", root / "dangling");
  r = run_tvsim(kRun + "--out " + (root / "dangling").string(), "dangling");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("symbolic link"));
  EXPECT_FALSE(fs::exists(root / "nowhere"));
}

// Ctrl-C (or a full disk) during --overwrite replaced a done run with an
// interrupted one.
TEST(Overwrite, ARunThatDoesNotEndDoneKeepsThePreviousRunAndSaysWhereItIs) {
  auto root = fresh_dir("ow_unfinished");
  auto out = root / "run";
  make_run(out);
  const auto before = snapshot(out);
  auto r = run_tvsim(kRun + "--overwrite --max-steps 10 --out " + out.string(), "unf");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(snapshot(out), before) << "the previous, done run stays";
  const fs::path kept = out.string() + ".unfinished";
  ASSERT_TRUE(fs::exists(kept / "summary.json"));
  json s = summary_of(kept);
  EXPECT_EQ(s["status"], "interrupted");
  EXPECT_EQ(s["unfinished"]["kept_in"], kept.string());
  EXPECT_EQ(s["unfinished"]["previous_run"], out.string());
  EXPECT_THAT(r.err, HasSubstr(kept.string()));
  // Interrupted by a signal too.
  pid_t pid = spawn_tvsim({"run", fixture("scenes/e2e_long.xml"), "--quiet", "--overwrite", "--out", out.string()}, root);
  const auto started = [&] {  // this process's run, not the one before
    try {
      return fs::exists(kept / "manifest.json") && summary_of(kept).value("pid", 0L) == long(pid);
    } catch (const std::exception&) {
      return false;
    }
  };
  for (int i = 0; i < 1000 && !started(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  kill(pid, SIGINT);
  EXPECT_EQ(wait_exit(pid), 1);
  EXPECT_EQ(snapshot(out), before);
  EXPECT_EQ(summary_of(kept)["status"], "interrupted");
  // A later run that ends done replaces the previous run and leaves no unfinished one.
  r = run_tvsim(kRun + "--overwrite --set q0=0.25 --out " + out.string(), "unf2");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(kept));
  EXPECT_EQ(json::parse(read_file(out / "manifest.json"))["parameters"]["q0"]["value"], "0.25");
}

// The io_error reason named a .tvsim-next/ path that no longer existed.
TEST(Overwrite, AFullDiskDuringAReplacementKeepsThePreviousRunAndNamesRealPaths) {
  SmallDisk disk("ow_full");
  REQUIRE_SMALL_DISK(disk);
  auto out = disk.dir() / "run";
  make_run(out);
  const auto before = snapshot(out);
  disk.fill_leaving(600);
  auto r = run_tvsim("run " + fixture("scenes/e2e_big_log.xml") + " --quiet --overwrite --out " + out.string(), "owf");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_EQ(snapshot(out), before);
  const fs::path kept = out.string() + ".unfinished";
  ASSERT_TRUE(fs::exists(kept / "summary.json")) << r.err;
  json s = summary_of(kept);
  EXPECT_EQ(s["status"], "io_error");
  const std::string reason = s["reason"];
  EXPECT_THAT(reason, HasSubstr(kept.string() + "/log.csv"));
  EXPECT_TRUE(fs::exists(kept / "log.csv")) << "the path the reason names exists";
}

// A done run with frames and plots, its report and an extra plot from `tvsim plot`: all
// of it is tvsim's, so --overwrite replaces it whole.
TEST(Overwrite, EverythingTvsimWroteIsListedAndReplaced) {
  auto root = fresh_dir("ow_all");
  auto out = root / "run";
  auto r = run_tvsim("run " + fixture("scenes/outputs.xml") + " --quiet --out " + out.string(), "all1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(run_tvsim("report " + out.string(), "all2").exit_code, 0);
  ASSERT_EQ(run_tvsim("plot " + out.string() + " --channels 'ctl.*' --title x", "all3").exit_code, 0);
  json m = json::parse(read_file(out / "manifest.json"));
  EXPECT_EQ(m["format"], "tvsim-run/1");
  std::set<std::string> listed;
  for (const auto& f : m["outputs"]["files"]) listed.insert(f.get<std::string>());
  for (const char* f : {"summary.json", "manifest.json", "log.csv", "log_columns.json", "report.html", "plots/channels.png"})
    EXPECT_TRUE(listed.count(f)) << f << " is not listed: " << m["outputs"].dump();
  r = run_tvsim("run " + fixture("scenes/outputs.xml") + " --quiet --overwrite --out " + out.string(), "all4");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(out / "report.html"));
}

}  // namespace
