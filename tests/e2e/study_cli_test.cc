// `tvsim study` as a user runs it, on the shipped seed-000 studies reduced for CI (two
// replicates, a short horizon: the full studies are documented commands, docs/results.md):
// the tables, the report and the matching rule's outcome, resuming, the Slurm path (the
// emitted job arrays run as plain scripts, as the sweep tests do) giving the same tables as the
// local run, and bad input.
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/e2e/cli_helpers.h"

namespace fs = std::filesystem;
using namespace tvsim::testing;
using ::testing::HasSubstr;

namespace {

const std::string kReduced = " --replicates 2 --set duration=12 --quiet";

std::vector<std::map<std::string, std::string>> csv_rows(const std::string& text) {
  std::vector<std::map<std::string, std::string>> out;
  auto ls = lines(text);
  if (ls.empty()) return out;
  auto split = [](const std::string& l) {
    std::vector<std::string> f;
    std::stringstream ss(l);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    return f;
  };
  const auto head = split(ls[0]);
  for (size_t i = 1; i < ls.size(); ++i) {
    const auto f = split(ls[i]);
    std::map<std::string, std::string> r;
    for (size_t k = 0; k < head.size() && k < f.size(); ++k) r[head[k]] = f[k];
    out.push_back(r);
  }
  return out;
}

// Every matched baseline's metric within the tolerance of the candidate's, checked against the
// runs' own results (the rounds' results.json), not only the study's summary.
void expect_matched_within_1_percent(const fs::path& d) {
  const nlohmann::json st = nlohmann::json::parse(read_file(d / "study.json"));
  int matched = 0;
  for (const auto& r : st["runs"]) {
    if (!r.contains("match") || r["match"]["status"] != "matched") continue;
    ++matched;
    const std::string metric = r["match"]["metric"];
    const double target = r["match"]["target"], achieved = r["metrics"][metric];
    EXPECT_LE(std::fabs(achieved / target - 1.0), 0.01) << r.dump();
    // The candidate's own run on that replicate and level has the target value.
    bool found = false;
    for (const auto& c : st["runs"])
      if (c["controller"] == "sac" && c["level"] == r["level"] && c["replicate"] == r["replicate"]) {
        EXPECT_EQ(c["metrics"][metric].get<double>(), target);
        found = true;
      }
    EXPECT_TRUE(found);
  }
  EXPECT_GT(matched, 0);
  // Every candidate's and unmatched baseline's run ran to the end.
  for (const auto& r : st["runs"])
    if (!r.contains("match")) {
      EXPECT_EQ(r["status"], "done") << r.dump();
    }
}

TEST(StudyCli, ThePaperStudyReducedWritesItsTablesAndMatchesTheTorque) {
  auto d = fresh_dir("study_paper");
  auto r = run_tvsim("study " + scene("scenes/studies/seed000_paper.xml") + kReduced + " --jobs 2 --out " + d.string(),
                     "paper");
  // 1: some torque matches of Slotine-Li cannot be found (the table says so); 0 if all are.
  EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.err;
  for (const char* f : {"comparisons.csv", "comparisons.md", "matching.csv", "study.json", "report.html"})
    EXPECT_TRUE(fs::exists(d / f)) << f;
  EXPECT_THAT(r.out, HasSubstr("| m | baseline | metric | n |")) << "the markdown table on stdout";
  const auto rows = csv_rows(read_file(d / "comparisons.csv"));
  // 4 levels x 4 baselines x 7 metrics.
  EXPECT_EQ(rows.size(), 4u * 4u * 7u);
  for (const auto& row : rows) {
    if (row.at("baseline") == "slotine_li_P30") {
      EXPECT_EQ(row.at("n"), "2");
    }
    EXPECT_THAT(std::string("better worse no difference undetermined not judged"), HasSubstr(row.at("verdict")));
  }
  expect_matched_within_1_percent(d);
  EXPECT_GE(std::distance(fs::directory_iterator(d / "plots"), fs::directory_iterator{}), 14) << "two figures per metric";
  // A rerun finds every round finished and runs nothing.
  const std::string before = read_file(d / "comparisons.csv");
  auto again = run_tvsim("study " + scene("scenes/studies/seed000_paper.xml") +
                             " --replicates 2 --set duration=12 --jobs 2 --out " + d.string(), "paper_again");
  EXPECT_THAT(again.err, HasSubstr(" 0 runs this time"));
  EXPECT_EQ(read_file(d / "comparisons.csv"), before);
  // Another reduction into the same directory is another study: refused.
  auto other = run_tvsim("study " + scene("scenes/studies/seed000_paper.xml") + " --replicates 1 --out " + d.string(),
                         "paper_other");
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_THAT(other.err, HasSubstr("holds results of a different study"));
}

// The Bullet craft's study, one replicate: every run ends, the matches hold.
TEST(StudyCli, TheGrowthStudyRunsOnTheBulletCraft) {
  auto d = fresh_dir("study_growth");
  auto r = run_tvsim("study " + scene("scenes/studies/seed000_growth.xml") +
                         " --replicates 1 --set duration=10.5 --quiet --jobs 2 --out " + d.string(),
                     "growth");
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.err;
  expect_matched_within_1_percent(d);
  EXPECT_EQ(csv_rows(read_file(d / "comparisons.csv")).size(), 4u * 4u * 7u);
}

TEST(StudyCli, TheSlurmPathGivesTheLocalTables) {
  const std::string file = fixture("studies/small.xml");
  const std::string reduced = " --quiet";
  auto local = fresh_dir("study_slurm_local"), slurm = fresh_dir("study_slurm");
  auto r = run_tvsim("study " + file + reduced + " --jobs 2 --out " + local.string(), "local");
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.err;
  // Round by round: emit, run the array's tasks one after another (as Slurm would), emit again;
  // each --emit first gathers the round the tasks ran.
  int rounds = 0;
  for (;; ++rounds) {
    ASSERT_LT(rounds, 60);
    auto e = run_tvsim("study " + file + reduced + " --emit slurm --chunk 1000 --mem 500M --out " + slurm.string(), "emit");
    ASSERT_TRUE(e.exit_code == 0 || e.exit_code == 1) << e.err;
    const auto out = lines(e.out);
    ASSERT_FALSE(out.empty());
    const std::string script = out.back();
    if (!fs::exists(script)) break;  // complete: the table was printed instead
    const std::string sc = read_file(script);
    EXPECT_THAT(sc, HasSubstr("#SBATCH --array=0-0\n")) << "one task of up to 1000 runs";
    std::string cmd = "SLURM_ARRAY_TASK_ID=0 bash " + script + " >/dev/null 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0);
  }
  EXPECT_GT(rounds, 1);
  EXPECT_EQ(read_file(slurm / "comparisons.csv"), read_file(local / "comparisons.csv"));
  EXPECT_EQ(read_file(slurm / "matching.csv"), read_file(local / "matching.csv"));
}

TEST(StudyCli, BadStudiesNameTheFileAndLine) {
  auto dir = fresh_dir("study_bad");
  fs::copy_file(scene("scenes/paper_sac_study.xml"), dir / "paper_sac_study.xml");
  std::ofstream(dir / "bad.xml") << "<study scene=\"paper_sac_study.xml\">\n"
                                    "  <controller name=\"a\" role=\"candidate\"><set param=\"controller\" value=\"sac\"/></controller>\n"
                                    "  <controller name=\"b\"><match param=\"Q\" metric=\"ctl.tau_rms\" low=\"1\" high=\"2\"/></controller>\n"
                                    "  <metric name=\"ctl.err_rms\"/>\n"
                                    "</study>\n";
  auto r = run_tvsim("study " + (dir / "bad.xml").string() + " --out " + (dir / "out").string(), "bad");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("bad.xml:3: error: <match>: the scene"));
  EXPECT_THAT(r.err, HasSubstr("declares no parameter 'Q'"));
}

}  // namespace
