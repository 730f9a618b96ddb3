// A property of the readers of run directories (report, plot): fed run directories whose
// summary, manifest, log sidecar and campaign table were changed at random by an attacker
// (markup and script in any field, paths out of the run, wrong types, deep nesting), they
// never crash, throw only their documented errors, write only where they were asked to,
// read no file the manifest does not list inside the run, and every page they write holds
// only the elements and attributes the report itself writes (tests/common/rundir_mutation.h).
// The same run directories feed the fuzzer tests/fuzz/fuzz_rundir.cc.
#include <filesystem>
#include <random>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/app/report.h"
#include "engine/render/plot.h"
#include "tests/common/rundir_mutation.h"
#include "tests/read_file.h"

namespace tvsim {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::read_file;

fs::path root() {
  const fs::path d = fs::path(::testing::TempDir()) / "tvsim_rundir_property";
  fs::create_directories(d);
  return d;
}

std::string check_page(const std::string& page) {
  const std::string html = read_file(page);
  std::string why = testing::page_problem(html);
  if (why.empty() && html.find(base64(testing::kSecretMarker.substr(0, 24))) != std::string::npos)
    why = "the page embeds the secret file";
  return why;
}

// Everything below `dir`, to see that nothing is written outside where a reader was asked.
std::set<std::string> listing(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) out.insert(e.path().string());
  return out;
}

TEST(RunDirProperty, TheReportOfAMutatedRunIsAlwaysWrittenAndHoldsOnlyItsOwnMarkup) {
  const fs::path run = root() / "report" / "run";
  std::mt19937 rng(20261225);
  const auto palette = testing::hostile_values(run);
  int pages = 0;
  for (int i = 0; i < 300; ++i) {
    json s = testing::base_summary(), m = testing::base_manifest();
    const int changes = 1 + int(rng() % 6);
    for (int c = 0; c < changes; ++c) testing::mutate(rng() % 2 ? s : m, rng, palette);
    json columns = json::parse(testing::kColumns);
    if (i % 5 == 0) testing::mutate(columns, rng, palette);
    testing::write_run(run, s, m, testing::kLog, columns.dump(-1, ' ', false, json::error_handler_t::replace));
    ReportOptions ro;
    ro.out = (root() / "report" / "page.html").string();
    fs::remove(ro.out);  // the page of the previous mutation
    const auto before = listing(root() / "report");
    try {
      write_run_report({run.string()}, ro);
    } catch (const std::invalid_argument& e) {
      // Only a directory with neither a summary nor a manifest object is not a run.
      EXPECT_TRUE(!s.is_object() && !m.is_object()) << i << ": " << e.what();
      continue;
    }
    ++pages;
    const std::string why = check_page(ro.out);
    const auto shown = [](const json& j) {
      return j.dump(-1, ' ', false, json::error_handler_t::replace).substr(0, 400);
    };
    EXPECT_EQ(why, "") << "mutation " << i << ": summary " << shown(s) << " manifest " << shown(m);
    auto after = listing(root() / "report");
    after.erase(ro.out);
    EXPECT_EQ(after, before) << "mutation " << i << ": the report wrote into the run or beside it";
  }
  EXPECT_GT(pages, 250);
}

TEST(RunDirProperty, PlotsOfAMutatedManifestAreWrittenOnlyWhereAskedOrRefused) {
  const fs::path run = root() / "plot" / "run";
  const fs::path out = root() / "plot" / "out";
  std::mt19937 rng(7);
  const auto palette = testing::hostile_values(run);
  for (int i = 0; i < 40; ++i) {
    json m = testing::base_manifest();
    for (int c = 0; c < 3; ++c) testing::mutate(m["plots"], rng, palette);
    testing::write_run(run, testing::base_summary(), m);
    fs::remove_all(out);
    const auto before = listing(root() / "plot");
    PlotRequest req;
    req.out_dir = out.string();
    std::vector<std::string> written;
    try {
      written = plot_runs({run.string()}, req);
    } catch (const std::invalid_argument&) {
    } catch (const std::runtime_error&) {
    }
    for (const auto& f : written)
      EXPECT_EQ(fs::path(f).parent_path(), out) << "mutation " << i << ": " << f << " from " << m["plots"].dump(-1, ' ', false, json::error_handler_t::replace);
    auto after = listing(root() / "plot");
    for (auto it = after.begin(); it != after.end();)
      it = it->rfind(out.string(), 0) == 0 ? after.erase(it) : std::next(it);
    EXPECT_EQ(after, before) << "mutation " << i << ": " << m["plots"].dump(-1, ' ', false, json::error_handler_t::replace);
  }
}

TEST(RunDirProperty, TheCampaignPageOfAMutatedTableHoldsOnlyItsOwnMarkup) {
  const fs::path dir = root() / "campaign";
  std::mt19937 rng(11);
  const auto palette = testing::hostile_values(dir / "x");
  const json base = json::parse(R"({"sweep": "gains", "scene": "s.xml", "cases": 4, "parameters": ["kp"],
      "metrics": [{"name": "ctl.e1_rms", "unit": "rad"}],
      "rows": [{"case": 0, "seed": 1, "params": {"kp": "100"}, "status": "done", "reason": "", "metrics": {"ctl.e1_rms": 0.1}},
               {"case": 1, "seed": 2, "params": {"kp": "200"}, "status": "done", "reason": "", "metrics": {"ctl.e1_rms": 0.2}},
               {"case": 2, "seed": 1, "params": {"kp": "400"}, "status": "failed", "reason": "x", "metrics": {"ctl.e1_rms": null}}]})");
  for (int i = 0; i < 60; ++i) {
    json t = base;
    for (int c = 0; c < 1 + int(rng() % 4); ++c) testing::mutate(t, rng, palette);
    fs::create_directories(dir);
    std::ofstream(dir / "results.json") << t.dump(-1, ' ', false, json::error_handler_t::replace);
    std::ofstream(dir / "secret.txt") << testing::kSecretMarker;
    try {
      const std::string page = write_campaign_report(dir.string());
      EXPECT_EQ(check_page(page), "") << "mutation " << i << ": " << t.dump(-1, ' ', false, json::error_handler_t::replace).substr(0, 600);
    } catch (const std::invalid_argument&) {
      EXPECT_FALSE(t.is_object()) << i;
    }
  }
}

}  // namespace
}  // namespace tvsim
