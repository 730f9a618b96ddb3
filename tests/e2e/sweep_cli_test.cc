// `tvsim sweep` as a user runs it, and interrupted runs and campaigns (SIGINT).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <set>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/e2e/cli_helpers.h"

namespace fs = std::filesystem;
using namespace tvsim::testing;
using ::testing::HasSubstr;

namespace {

std::string sweep(const std::string& name) { return fixture("sweeps/" + name); }

TEST(SweepCli, OneAndTwoJobsWriteTheSameTable) {
  auto a = fresh_dir("sweep_j1"), b = fresh_dir("sweep_j2");
  auto ra = run_tvsim("sweep " + sweep("gains.xml") + " --quiet --jobs 1 --out " + a.string(), "j1");
  auto rb = run_tvsim("sweep " + sweep("gains.xml") + " --quiet --jobs 2 --out " + b.string(), "j2");
  ASSERT_EQ(ra.exit_code, 0) << ra.err;
  ASSERT_EQ(rb.exit_code, 0) << rb.err;
  std::string csv = read_file(a / "results.csv");
  EXPECT_EQ(csv, read_file(b / "results.csv"));
  EXPECT_EQ(read_file(a / "results.json"), read_file(b / "results.json"));
  EXPECT_EQ(lines(csv).size(), 5u);
  EXPECT_TRUE(fs::exists(a / "timing.csv"));
  EXPECT_TRUE(fs::exists(a / "report.html")) << "the campaign report";
  // A rerun finds everything finished.
  auto again = run_tvsim("sweep " + sweep("gains.xml") + " --jobs 2 --out " + a.string(), "again");
  EXPECT_EQ(again.exit_code, 0);
  EXPECT_THAT(again.err, HasSubstr("ran 0, skipped 4"));
}

TEST(SweepCli, ListCaseAndCollect) {
  auto list = run_tvsim("sweep " + sweep("gains.xml") + " --list", "list");
  ASSERT_EQ(list.exit_code, 0) << list.err;
  auto l = lines(list.out);
  ASSERT_EQ(l.size(), 5u);
  EXPECT_EQ(l[0], "case,seed,kp,I0");
  EXPECT_THAT(l[4], ::testing::StartsWith("3,2,400,"));

  auto d = fresh_dir("sweep_case");
  auto one = run_tvsim("sweep " + sweep("gains.xml") + " --case 2 --keep logs --out " + d.string(), "case");
  EXPECT_EQ(one.exit_code, 0) << one.err;
  EXPECT_THAT(one.err, HasSubstr("case 2: done"));
  EXPECT_TRUE(fs::exists(d / "cases/000002/log.csv"));
  EXPECT_FALSE(fs::exists(d / "results.csv")) << "--case writes no table";
  auto col = run_tvsim("sweep " + sweep("gains.xml") + " --collect --out " + d.string(), "collect");
  EXPECT_EQ(col.exit_code, 1) << "three cases are still pending";
  auto rows = lines(read_file(d / "results.csv"));
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_THAT(rows[1], HasSubstr(",pending,"));
  EXPECT_THAT(rows[3], HasSubstr(",done,"));
  auto bad = run_tvsim("sweep " + sweep("gains.xml") + " --case 9 --out " + d.string(), "case9");
  EXPECT_EQ(bad.exit_code, 2);
}

TEST(SweepCli, BadSweepIsBadInputWithFileAndLine) {
  auto r = run_tvsim("sweep " + sweep("bad_param.xml") + " --out " + fresh_dir("sweep_bad").string(), "bad");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("bad_param.xml:3: error: <normal>: the scene"));
  EXPECT_THAT(r.err, HasSubstr("'stiffness'"));
}

TEST(SweepCli, EmitSlurmWritesAJobArray) {
  auto d = fresh_dir("sweep_slurm");
  auto r = run_tvsim("sweep " + sweep("gains.xml") + " --emit slurm --chunk 2 --time 00:10:00 --mem 500M --out " +
                         d.string(), "emit");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::string sc = read_file(d / "sweep.sbatch");
  EXPECT_THAT(sc, HasSubstr("#SBATCH --array=0-1\n"));
  EXPECT_THAT(sc, HasSubstr("#SBATCH --mem=500M\n"));
  EXPECT_THAT(sc, HasSubstr(" sweep '" + sweep("gains.xml") + "' --out '"));
  // The script runs as is without Slurm, one array task at a time.
  for (int task : {0, 1}) {
    std::string cmd = "SLURM_ARRAY_TASK_ID=" + std::to_string(task) + " bash " + (d / "sweep.sbatch").string() +
                      " >/dev/null 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0);
  }
  auto col = run_tvsim("sweep " + sweep("gains.xml") + " --collect --out " + d.string(), "emitcol");
  EXPECT_EQ(col.exit_code, 0) << col.err;
  auto local = fresh_dir("sweep_slurm_local");
  ASSERT_EQ(run_tvsim("sweep " + sweep("gains.xml") + " --quiet --out " + local.string(), "emitlocal").exit_code, 0);
  EXPECT_EQ(read_file(d / "results.csv"), read_file(local / "results.csv"));
}

// A sweep file beside a copy of the fixture scene.
fs::path sweep_beside_scene(const std::string& name, const std::string& body) {
  auto dir = fresh_dir("sweep_files_" + name);
  fs::copy_file(fixture("sweeps/single_link_pd.xml"), dir / "single_link_pd.xml");
  std::ofstream(dir / "sweep.xml") << "<sweep name=\"" << name << "\" scene=\"single_link_pd.xml\" seed=\"1\">\n"
                                   << body << "</sweep>\n";
  return dir / "sweep.xml";
}

// Failure 4: a case whose run ended before the transient reported errors of 0 and ranked
// as the best case of the table.
TEST(SweepCli, ACaseThatMeasuredNothingIsFailedInTheTable) {
  auto f = sweep_beside_scene("unmeasured", "<grid param=\"duration\" values=\"0.5 0.05\"/>\n<metrics names=\"ctl.e1_rms\"/>\n");
  auto d = fresh_dir("sweep_unmeasured");
  auto r = run_tvsim("sweep " + f.string() + " --quiet --jobs 2 --out " + d.string(), "unmeasured");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  auto rows = lines(read_file(d / "results.csv"));
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_THAT(rows[1], HasSubstr(",done,"));
  EXPECT_THAT(rows[2], HasSubstr(",failed,"));
  EXPECT_THAT(rows[2], HasSubstr("has no value"));
  EXPECT_EQ(rows[2].back(), ',') << "no value in the metric's column: " << rows[2];
}

// Failure 14: the Slurm script took --time and --out as they came: a newline in --time
// became a shell line of the job, a space in --out broke #SBATCH --output.
TEST(SweepCli, EmitSlurmRefusesWhatWouldBreakTheScriptAndQuotesPaths) {
  auto d = fresh_dir("sweep_slurm_quoted");
  auto bad = run_tvsim("sweep " + sweep("gains.xml") + " --emit slurm --time \"$(printf '00:10:00\\ntouch /tmp/tvsim-pwned')\" --out " +
                           d.string(), "emitbad");
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_THAT(bad.err, HasSubstr("--time"));
  EXPECT_FALSE(fs::exists(d / "sweep.sbatch"));
  const fs::path spaced = d / "with space";
  auto r = run_tvsim("sweep " + sweep("gains.xml") + " --emit slurm --out '" + spaced.string() + "'", "emitspace");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string sc = read_file(spaced / "sweep.sbatch");
  EXPECT_THAT(sc, HasSubstr("#SBATCH --output=\"" + spaced.string() + "/slurm/%A_%a.out\"\n"));
  const std::string cmd = "SLURM_ARRAY_TASK_ID=2 bash '" + (spaced / "sweep.sbatch").string() + "' >/dev/null 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_TRUE(fs::exists(spaced / "cases" / "000002" / "result.json"));
}

TEST(Signals, SigintFlushesTheLogAndWritesAnInterruptedSummary) {
  auto d = fresh_dir("sigint");
  pid_t pid = spawn_tvsim({"run", fixture("scenes/e2e_long.xml"), "--quiet", "--no-frames", "--no-plots", "--out",
                           d.string()}, d.parent_path());
  for (int i = 0; i < 200 && !fs::exists(d / "manifest.json"); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(pid, SIGINT);
  EXPECT_EQ(wait_exit(pid), 1);
  auto summary = nlohmann::json::parse(read_file(d / "summary.json"));
  EXPECT_EQ(summary["status"], "interrupted");
  EXPECT_THAT(summary["reason"].get<std::string>(), HasSubstr("signal 2"));
  // Every row of the log is complete: as many fields as the header.
  auto rows = lines(read_file(d / "log.csv"));
  ASSERT_GT(rows.size(), 2u);
  auto fields = [](const std::string& s) { return std::count(s.begin(), s.end(), ','); };
  for (const auto& r : rows) EXPECT_EQ(fields(r), fields(rows[0])) << r;
  EXPECT_EQ(summary["log"]["rows"].get<size_t>(), rows.size() - 1);
}

TEST(Signals, AnInterruptedCampaignKeepsAConsistentTableAndResumes) {
  auto d = fresh_dir("sweep_int");
  pid_t pid = spawn_tvsim({"sweep", sweep("interrupt.xml"), "--jobs", "1", "--quiet", "--out", d.string()},
                          d.parent_path());
  // Interrupt once the first case has finished (the second is then running).
  for (int i = 0; i < 1500 && !fs::exists(d / "cases/000000/result.json"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(fs::exists(d / "cases/000000/result.json"));
  kill(pid, SIGINT);
  EXPECT_EQ(wait_exit(pid), 1);
  auto t = nlohmann::json::parse(read_file(d / "results.json"));
  ASSERT_EQ(t["rows"].size(), 6u);
  std::multiset<std::string> st;
  for (const auto& r : t["rows"]) st.insert(r["status"].get<std::string>());
  EXPECT_GE(st.count("done"), 1u);
  EXPECT_EQ(st.count("done") + st.count("interrupted") + st.count("pending"), 6u);
  EXPECT_LT(st.count("done"), 6u) << "the campaign stopped before its end";
  EXPECT_EQ(lines(read_file(d / "results.csv")).size(), 7u);
  // An interrupted case says so in its own summary too.
  for (int i = 0; i < 6; ++i)
    if (t["rows"][size_t(i)]["status"] == "interrupted") {
      auto s = nlohmann::json::parse(read_file(d / ("cases/00000" + std::to_string(i)) / "summary.json"));
      EXPECT_EQ(s["status"], "interrupted");
    }
  // The rerun resumes: it runs only what is not done, and the table is the one an
  // uninterrupted campaign writes.
  auto r = run_tvsim("sweep " + sweep("interrupt.xml") + " --jobs 2 --out " + d.string(), "resume");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("skipped " + std::to_string(st.count("done"))));
  auto clean = fresh_dir("sweep_int_clean");
  ASSERT_EQ(run_tvsim("sweep " + sweep("interrupt.xml") + " --jobs 2 --quiet --out " + clean.string(), "clean").exit_code, 0);
  EXPECT_EQ(read_file(d / "results.csv"), read_file(clean / "results.csv"));
}

}  // namespace
