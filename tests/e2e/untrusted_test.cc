// Run directories and campaign directories are input anyone may have edited: `report`,
// `plot`, `--collect` and a resumed sweep escape every string, print numbers only from
// parsed numbers, read only the files the manifest lists inside the run directory, and
// write plots only under plain file names (docs/run-directory.md, "Reading a run
// directory"). The browser side (no script runs) is tests/browser/report_browser_test.py.
#include <fstream>
#include <regex>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/e2e/cli_helpers.h"

namespace fs = std::filesystem;
using namespace tvsim::testing;
using ::testing::HasSubstr;
using ::testing::Not;
using nlohmann::json;

namespace {

json read_json(const fs::path& p) { return json::parse(read_file(p)); }
void write_json(const fs::path& p, const json& j) { std::ofstream(p) << j.dump(2); }

const std::string kScript = "<script>document.title='PWNED'</script>";
const std::string kImg = "<img src=x onerror=\"document.title='PWNED'\">";

// A finished run of the outputs fixture (plots, a camera, both log formats).
fs::path make_run(const std::string& name) {
  auto out = fresh_dir(name) / "run";
  auto r = run_tvsim("run " + fixture("scenes/outputs.xml") + " --quiet --out " + out.string(), name);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return out;
}

// Values report.cc's num() wrote went into the page unescaped (a hand-edited
// summary ran script), and the report embedded any file the manifest named.
TEST(Untrusted, ATamperedRunDirectoryIsShownAsTextAndNoFileOutsideItIsRead) {
  const fs::path run = make_run("tampered_report");
  json s = read_json(run / "summary.json");
  for (const char* k : {"simulated_time", "steps", "wall_time", "steps_per_second", "realtime_factor", "duration"})
    s[k] = kImg;
  s["status"] = "done\"><b id=pwn>x</b>";
  s["reason"] = kScript;
  s["log"]["rows"] = kScript;
  s["log"]["rate"] = kImg;
  s["log"]["files"] = {kScript};
  s["metrics"]["ctl.e1_rms"]["value"] = kImg;
  s["metrics"][kScript] = {{"value", 1}, {"unit", kImg}};
  s["events"] = {kScript, 42, json::object()};
  s["frames"]["cameras"]["side"]["video"] = "/etc/passwd";
  s["frames"]["cameras"]["side"]["dir"] = "/etc";
  s["frames"]["cameras"]["side"]["fps"] = kScript;
  s["frames"]["cameras"][kScript] = {{"dir", "../../"}};
  write_json(run / "summary.json", s);
  json m = read_json(run / "manifest.json");
  m["title"] = "</title>" + kScript;
  m["seed"] = kImg;
  m["dt"] = kScript;
  m["scene"] = "/etc/passwd";
  m["scene_copy"] = {{{"file", "/etc/passwd"}, {"copy", "../../../../../../etc/passwd"}, {"sha256", "x"}},
                     {{"file", kScript}, {"copy", "/etc/passwd"}, {"sha256", "x"}}};
  m["parameters"]["kp"]["value"] = kImg;
  m["parameters"][kScript] = {{"value", 1}};
  m["command_line"] = {kScript};
  m["versions"][kScript] = kImg;
  m["outputs"]["files"].push_back("plots/evil.png");
  m["outputs"]["files"].push_back("../../../../etc/passwd");
  write_json(run / "manifest.json", m);
  fs::create_symlink("/etc/passwd", run / "plots" / "evil.png");  // listed, but leads outside
  const fs::path page = run.parent_path() / "page.html";
  auto r = run_tvsim("report " + run.string() + " --out " + page.string(), "tamper_report");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string html = read_file(page);
  for (const char* bad : {"<script", "<img src=x", "onerror=\"", "<b id=pwn>", "</title><script", "root:x:0:0",
                          "cm9vdDp4OjA6MD" /* /etc/passwd in base64 */})
    EXPECT_EQ(html.find(bad), std::string::npos) << "the page holds " << bad;
  // The strings are there, as text.
  EXPECT_NE(html.find("&lt;script&gt;document.title=&#39;PWNED&#39;&lt;/script&gt;"), std::string::npos);
  // The real plots and frames of the run still show.
  EXPECT_NE(html.find("data:image/png;base64,"), std::string::npos);
}

// `tvsim plot` wrote where the manifest said: a plot named ../../x or an
// absolute path became a PNG written there.
TEST(Untrusted, APlotNameIsAPlainFileName) {
  const fs::path run = make_run("tampered_plot");
  const fs::path outside = run.parent_path() / "outside";
  json m = read_json(run / "manifest.json");
  fs::remove("/tmp/tvsim_abs_plot.png");  // left by a tvsim that wrote it
  for (const std::string name : {"../outside", "../../x", "/tmp/tvsim_abs_plot", "a/b", ".hidden", ".."}) {
    m["plots"][0]["name"] = name;
    write_json(run / "manifest.json", m);
    auto r = run_tvsim("plot " + run.string(), "tplot");
    EXPECT_EQ(r.exit_code, 2) << name << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr("not a plain file name")) << name;
    EXPECT_FALSE(fs::exists(outside.string() + ".png")) << name;
    EXPECT_FALSE(fs::exists("/tmp/tvsim_abs_plot.png")) << name;
  }
  // A size the manifest inflates is refused too (not a 10^9 px image).
  m["plots"][0]["name"] = "ok";
  m["plots"][0]["width"] = 1000000000;
  write_json(run / "manifest.json", m);
  auto r = run_tvsim("plot " + run.string(), "tplot2");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("px"));
}

// The report showed the scene file as it is now, not as it was run.
TEST(Untrusted, TheReportShowsTheSceneAsItWasRun) {
  auto root = fresh_dir("scene_copy");
  fs::copy(fixture("scenes/minimal.xml"), root / "scene.xml");
  const auto out = root / "run";
  ASSERT_EQ(run_tvsim("run " + (root / "scene.xml").string() + " --quiet --no-frames --out " + out.string(), "sc1").exit_code, 0);
  const std::string as_run = read_file(root / "scene.xml");
  std::ofstream(root / "scene.xml") << "<tvsim title=\"edited later\"/>\n";
  json m = read_json(out / "manifest.json");
  ASSERT_EQ(m["scene_copy"].size(), 1u);
  EXPECT_EQ(m["scene_copy"][0]["copy"], "scene/scene.xml");
  EXPECT_EQ(read_file(out / "scene" / "scene.xml"), as_run);
  ASSERT_EQ(run_tvsim("report " + out.string(), "sc2").exit_code, 0);
  const std::string html = read_file(out / "report.html");
  EXPECT_THAT(html, HasSubstr("Small-angle period"));  // a line of the scene as run
  EXPECT_THAT(html, Not(HasSubstr("edited later")));
  // A copy that no longer matches its recorded hash says so.
  std::ofstream(out / "scene" / "scene.xml") << "<tvsim title=\"tampered copy\"/>\n";
  ASSERT_EQ(run_tvsim("report " + out.string(), "sc3").exit_code, 0);
  EXPECT_THAT(read_file(out / "report.html"), HasSubstr("does not match the recorded SHA-256"));
}

// --collect and a resumed sweep believe a case's result.json only when it is the result of
// that case: a tampered one is pending (run again), and its strings never reach the table
// or the page unescaped.
TEST(Untrusted, ACampaignBelievesOnlyResultsOfItsOwnCases) {
  auto out = fresh_dir("tampered_sweep") / "c";
  const std::string sweep = "sweep " + fixture("sweeps/gains.xml") + " --quiet --jobs 2 --out " + out.string();
  auto r = run_tvsim(sweep, "ts1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path case0 = out / "cases" / "000000" / "result.json", case1 = out / "cases" / "000001" / "result.json";
  json r0 = read_json(case0), r1 = read_json(case1);
  r0["case"] = 3;  // another case's result
  write_json(case0, r0);
  r1["reason"] = kScript;
  r1["metrics"]["x"] = {{"value", kImg}, {"unit", kScript}};
  r1["steps"] = kImg;
  r1["params"][r1["params"].begin().key()] = "1,2\n3";
  write_json(case1, r1);
  r = run_tvsim("sweep " + fixture("sweeps/gains.xml") + " --quiet --out " + out.string() + " --collect", "ts2");
  EXPECT_EQ(r.exit_code, 1) << r.err;  // two cases are pending now
  const std::string csv = read_file(out / "results.csv");
  EXPECT_THAT(csv, Not(HasSubstr("<script")));
  EXPECT_THAT(csv, Not(HasSubstr("1,2\n3")));
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5) << csv;
  EXPECT_THAT(csv, HasSubstr(",pending,"));
  const std::string html = read_file(out / "report.html");
  EXPECT_THAT(html, Not(HasSubstr("<script")));
  EXPECT_THAT(html, Not(HasSubstr("<img src=x")));
  // A resume runs the two cases again and ends with every case done.
  r = run_tvsim(sweep, "ts3");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_json(case0)["case"], 0);
  EXPECT_THAT(read_file(out / "results.csv"), Not(HasSubstr(",pending,")));
}

// Meshes, .mtl files and plugin libraries were not hashed in the manifest.
TEST(Untrusted, TheManifestHashesThePluginsMeshesAndTheirSideFiles) {
  auto root = fresh_dir("input_hashes");
  for (const char* f : {"tetra.obj", "tetra.mtl"}) fs::copy(fixture(std::string("meshes/") + f), root / f);
  std::string scene = read_file(fixture("scenes/e2e_hostile.xml"));
  const std::string link_end = "    </link>";
  scene.insert(scene.find(link_end), "      <visual type=\"mesh\" file=\"tetra.obj\"/>\n");
  std::ofstream(root / "s.xml") << scene;
  const auto out = root / "run";
  auto r = run_tvsim("run " + (root / "s.xml").string() + " --quiet --no-frames --set how=abort --set at=100" +
                         " --set plugin=" + TVSIM_HOSTILE_PLUGIN + " --allow-root " +
                         fs::path(TVSIM_HOSTILE_PLUGIN).parent_path().string() + " --out " + out.string(), "hash");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json m = read_json(out / "manifest.json");
  std::map<std::string, std::string> hashes;
  for (const auto& in : m["inputs"]) hashes[fs::path(in["file"].get<std::string>()).filename().string()] = in["sha256"];
  const auto sha = [](const fs::path& p) {
    FILE* f = ::popen(("sha256sum '" + p.string() + "'").c_str(), "r");
    char buf[65] = {0};
    if (f && std::fread(buf, 1, 64, f) != 64) buf[0] = 0;
    if (f) ::pclose(f);
    return std::string(buf);
  };
  EXPECT_EQ(hashes["tetra.obj"], sha(root / "tetra.obj"));
  EXPECT_EQ(hashes["tetra.mtl"], sha(root / "tetra.mtl")) << "the OBJ's material library";
  EXPECT_EQ(hashes[fs::path(TVSIM_HOSTILE_PLUGIN).filename().string()], sha(TVSIM_HOSTILE_PLUGIN));
}

}  // namespace
