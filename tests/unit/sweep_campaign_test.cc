// Campaigns run in worker processes: the results table, resuming, failed, diverged and
// crashed cases, one case alone, collecting, and the Slurm script.
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "controllers/builtin.h"
#include "engine/campaign/campaign.h"
#include "tvsim/error.h"
#include "engine/io/json_file.h"
#include "tests/read_file.h"

namespace fs = std::filesystem;
using namespace tvsim;
using ::testing::HasSubstr;
using nlohmann::json;

namespace {

std::string fixture(const std::string& rel) { return std::string(TVSIM_TEST_DIR) + "/fixtures/sweeps/" + rel; }

using tvsim::testing::read_file;

fs::path fresh(const std::string& name) {
  auto d = fs::temp_directory_path() / ("tvsim_sweep_unit_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A controller that kills its worker process at its first update, as a segfaulting
// controller would.
class CrashingController : public Controller {
 public:
  void init(ControllerContext& ctx) override {
    for (const auto& [name, v] : ctx.params->values()) (void)ctx.params->string(name);  // accept any parameter
  }
  void update(double, Plant&) override { ::raise(SIGSEGV); }
};

ControllerRegistry registry() {
  ControllerRegistry r;
  register_builtin_controllers(r);
  r.add("test_crash", [] { return std::make_unique<CrashingController>(); });
  return r;
}

// A sweep file next to the fixture scene (so its relative scene path resolves).
std::string write_sweep(const std::string& name, const std::string& body) {
  auto dir = fresh("files_" + name);
  fs::copy_file(fixture("single_link_pd.xml"), dir / "single_link_pd.xml");
  std::ofstream(dir / "sweep.xml") << "<sweep name=\"" << name << "\" scene=\"single_link_pd.xml\" seed=\"1\">\n"
                                   << body << "</sweep>\n";
  return (dir / "sweep.xml").string();
}

CampaignOptions options(const fs::path& out, int jobs = 2) {
  CampaignOptions o;
  o.out_dir = out.string();
  o.jobs = jobs;
  o.quiet = true;
  return o;
}

json results(const fs::path& out) { return read_json_file((out / "results.json").string()); }

TEST(SweepCampaign, RunsEveryCaseWritesTheTableAndARerunSkipsThem) {
  SweepSpec s = load_sweep(fixture("gains.xml"));
  auto out = fresh("gains");
  ControllerRegistry reg = registry();
  CampaignReport r = run_campaign(s, options(out), &reg);
  EXPECT_EQ(r.total, 4);
  EXPECT_EQ(r.done, 4);
  EXPECT_EQ(r.ran, 4);
  json t = results(out);
  ASSERT_EQ(t["rows"].size(), 4u);
  for (int i = 0; i < 4; ++i) {
    const json& row = t["rows"][size_t(i)];
    EXPECT_EQ(row["case"], i);
    EXPECT_EQ(row["status"], "done");
    EXPECT_EQ(row["seed"], 1 + i % 2);
    EXPECT_EQ(row["params"]["kp"], i < 2 ? "100" : "400");
    // Each case's own summary holds the same metric as the table.
    json summary = read_json_file(case_dir(out.string(), i, 4) + "/summary.json");
    EXPECT_EQ(row["metrics"]["ctl.e1_rms"], summary["metrics"]["ctl.e1_rms"]["value"]);
    EXPECT_FALSE(fs::exists(case_dir(out.string(), i, 4) + "/log.csv")) << "logs are kept only with --keep logs";
    // The manifest records the case's overrides and seed.
    json manifest = read_json_file(case_dir(out.string(), i, 4) + "/manifest.json");
    EXPECT_EQ(manifest["parameters"]["kp"]["value"], row["params"]["kp"]);
    EXPECT_TRUE(manifest["parameters"]["I0"]["overridden"].get<bool>());
    EXPECT_EQ(manifest["seed"], row["seed"]);
  }
  // Higher gain, smaller tracking error: the table is the physics, not noise.
  EXPECT_LT(t["rows"][2]["metrics"]["ctl.e1_rms"].get<double>(), t["rows"][0]["metrics"]["ctl.e1_rms"].get<double>());
  std::string csv = read_file(out / "results.csv");
  EXPECT_THAT(csv, ::testing::StartsWith("case,seed,kp,I0,status,reason,steps,simulated_time[s],ctl.e1_rms[rad],"
                                         "ctl.tau1_peak[N m]\n"));
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);

  CampaignReport again = run_campaign(s, options(out), &reg);
  EXPECT_EQ(again.ran, 0);
  EXPECT_EQ(again.skipped, 4);
  EXPECT_EQ(read_file(out / "results.csv"), csv);
}

TEST(SweepCampaign, OneJobAndTwoJobsGiveTheSameTable) {
  SweepSpec s = load_sweep(fixture("gains.xml"));
  auto a = fresh("jobs1"), b = fresh("jobs2");
  ControllerRegistry reg = registry();
  run_campaign(s, options(a, 1), &reg);
  run_campaign(s, options(b, 2), &reg);
  EXPECT_EQ(read_file(a / "results.csv"), read_file(b / "results.csv"));
  EXPECT_EQ(read_file(a / "results.json"), read_file(b / "results.json"));
}

TEST(SweepCampaign, DivergedBadAndCrashedCasesAreRecordedAndNeverStopTheCampaign) {
  std::string f = write_sweep("mixed", R"(<grid param="kp" values="400 1e9"/>
<grid param="I0" values="3 -1"/>
<grid param="controller" values="pd test_crash"/>
<set param="duration" value="0.5"/>
)");
  SweepSpec s = load_sweep(f);
  ASSERT_EQ(case_count(s), 8);
  auto out = fresh("mixed");
  ControllerRegistry reg = registry();
  CampaignReport r = run_campaign(s, options(out), &reg);
  EXPECT_EQ(r.total, 8);
  EXPECT_EQ(r.ran, 8);
  json t = results(out);
  // case = (kp, I0, controller): 0 = (400, 3, pd) is the only good one.
  EXPECT_EQ(t["rows"][0]["status"], "done");
  // (1e9, 3, pd) = case 4 diverges: the sampled loop is unstable (omega T = sqrt(kp / I) T
  // = 37 > 2), its error grows about (omega T)^2 = 1300-fold per 2 ms update, past 1e308.
  EXPECT_EQ(t["rows"][4]["status"], "failed");
  EXPECT_THAT(t["rows"][4]["reason"].get<std::string>(), HasSubstr("non-finite"));
  // I0 = -1 (cases 2, 6 with pd) is bad input for that case: file:line of the scene.
  EXPECT_EQ(t["rows"][2]["status"], "failed");
  EXPECT_THAT(t["rows"][2]["reason"].get<std::string>(), HasSubstr("single_link_pd.xml:"));
  // The crashing controller (odd cases with a valid I0) kills its worker only.
  for (int i : {1, 5}) {
    EXPECT_EQ(t["rows"][size_t(i)]["status"], "crashed") << i;
    // "killed by signal 11" (or, under AddressSanitizer, which catches the signal, "exited with code 1")
    EXPECT_THAT(t["rows"][size_t(i)]["reason"].get<std::string>(), HasSubstr("the worker")) << i;
  }
  EXPECT_EQ(r.done, 1);
  EXPECT_EQ(r.crashed, 2);
  EXPECT_EQ(r.failed, 5);

  // A rerun leaves the failures alone; --retry-failed runs them again (to the same end).
  EXPECT_EQ(run_campaign(s, options(out), &reg).ran, 0);
  CampaignOptions retry = options(out);
  retry.retry_failed = true;
  CampaignReport rr = run_campaign(s, retry, &reg);
  EXPECT_EQ(rr.ran, 7);
  EXPECT_EQ(rr.skipped, 1);
  EXPECT_EQ(results(out), t);
}

TEST(SweepCampaign, OneCaseAloneMatchesItsRowAndCollectGathersTheTable) {
  SweepSpec s = load_sweep(fixture("gains.xml"));
  auto full = fresh("full"), parts = fresh("parts");
  ControllerRegistry reg = registry();
  run_campaign(s, options(full), &reg);
  json one = run_single_case(s, 3, options(parts), &reg);
  EXPECT_EQ(one["status"], "done");
  CampaignReport partial = collect_results(s, parts.string());
  EXPECT_EQ(partial.done, 1);
  EXPECT_EQ(partial.pending, 3);
  json tp = results(parts);
  EXPECT_EQ(tp["rows"][0]["status"], "pending");
  EXPECT_EQ(tp["rows"][3], results(full)["rows"][3]);
  for (long i : {0, 1, 2}) run_single_case(s, i, options(parts), &reg);
  collect_results(s, parts.string());
  EXPECT_EQ(read_file(parts / "results.csv"), read_file(full / "results.csv"));
  EXPECT_THROW(run_single_case(s, 4, options(parts), &reg), InputError);
}

TEST(SweepCampaign, KeepLogsKeepsEachCasesLog) {
  SweepSpec s = load_sweep(fixture("gains.xml"));
  auto out = fresh("keep");
  ControllerRegistry reg = registry();
  CampaignOptions o = options(out);
  o.keep = Keep::Logs;
  run_single_case(s, 0, o, &reg);
  std::string log = read_file(case_dir(out.string(), 0, 4) + "/log.csv");
  // 0.5 s at dt 1 ms, every 10th step: 51 rows and the header.
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 52);
}

TEST(SweepCampaign, ADirectoryOfAnotherCampaignIsRefused) {
  SweepSpec s = load_sweep(fixture("gains.xml"));
  auto out = fresh("other");
  ControllerRegistry reg = registry();
  run_single_case(s, 0, options(out), &reg);
  SweepSpec other = load_sweep(write_sweep("other", "<grid param=\"kp\" values=\"1 2\"/>\n"));
  try {
    run_campaign(other, options(out), &reg);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("different campaign"));
  }
}

TEST(SweepCampaign, ASweptParameterTheSceneDoesNotDeclareIsAnErrorAtItsLine) {
  std::string f = write_sweep("undeclared", "<grid param=\"kp\" values=\"1\"/>\n<uniform param=\"mass\" low=\"1\" high=\"2\"/>\n");
  SweepSpec s = load_sweep(f);
  try {
    check_sweep_against_scene(s, {});
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(f + ":3: error: <uniform>: the scene"));
    EXPECT_THAT(e.what(), HasSubstr("declares no parameter 'mass'"));
  }
  SweepSpec set = load_sweep(write_sweep("badset", "<set param=\"nope\" value=\"1\"/>\n"));
  EXPECT_THROW(check_sweep_against_scene(set, {}), InputError);
}

// Failure 4: a case that measured nothing (its run ended before the tracking transient)
// reported errors of 0 and looked like the best case in the table.
TEST(SweepCampaign, ACaseWhoseMetricsHaveNoValueIsFailedInTheTable) {
  // duration 0.05 s < the controller's transient of 0.1 s: no samples.
  std::string f = write_sweep("unmeasured", "<grid param=\"duration\" values=\"0.5 0.05\"/>\n"
                                            "<metrics names=\"ctl.e1_rms\"/>\n");
  SweepSpec s = load_sweep(f);
  auto out = fresh("unmeasured");
  ControllerRegistry reg = registry();
  CampaignReport r = run_campaign(s, options(out), &reg);
  json t = results(out);
  EXPECT_EQ(t["rows"][0]["status"], "done");
  EXPECT_EQ(t["rows"][1]["status"], "failed");
  EXPECT_THAT(t["rows"][1]["reason"].get<std::string>(), HasSubstr("'ctl.e1_rms' has no value"));
  EXPECT_TRUE(t["rows"][1]["metrics"]["ctl.e1_rms"].is_null());
  EXPECT_EQ(r.done, 1);
  EXPECT_EQ(r.failed, 1);
}

// Failure 13: `--case K` expanded every case of the sweep first (one case of a 10M-case
// sweep: 48 s and 2.7 GB). Now only case K is expanded: the peak memory of the process
// that runs it stays far below what 10M expanded cases take (each holds its parameters'
// text: hundreds of bytes, so gigabytes in all).
TEST(SweepCampaign, OneCaseOfATenMillionCaseSweepExpandsOnlyThatCase) {
  std::string f = write_sweep("huge", "<grid param=\"kp\" from=\"100\" to=\"400\" count=\"1000000\"/>\n"
                                      "<uniform param=\"I0\" low=\"2.5\" high=\"3.5\"/>\n<seeds count=\"10\"/>\n"
                                      "<set param=\"duration\" value=\"0.01\"/>\n");
  SweepSpec s = load_sweep(f);
  ASSERT_EQ(case_count(s), 10'000'000);
  auto out = fresh("huge");
  ControllerRegistry reg = registry();
  std::fflush(nullptr);
  pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    json r = run_single_case(s, 9'999'999, options(out), &reg);
    ::_exit(r["status"] == "done" ? 0 : 1);
  }
  int status = 0;
  struct rusage ru {};
  ASSERT_EQ(::wait4(pid, &status, 0, &ru), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  const double peak_mib = double(ru.ru_maxrss) / 1024.0;
  RecordProperty("peak_mib", int(peak_mib));
  EXPECT_LT(peak_mib, 500.0);
  json r = read_json_file(case_dir(out.string(), 9'999'999, 10'000'000) + "/result.json");
  EXPECT_EQ(r["params"]["kp"], "400");
  EXPECT_EQ(r["seed"], 10);
}

// Failure 14: the Slurm script was unquoted and unvalidated: a newline in --time injected
// a shell line, an --out with spaces broke #SBATCH --output.
TEST(SweepCampaign, TheSlurmScriptRefusesWhatItCannotWriteSafelyAndQuotesPaths) {
  SweepSpec s = load_sweep(fixture("gains.xml"));
  auto out = fresh("slurm quoted") / "with space";
  CampaignOptions o = options(out);
  SlurmOptions so;
  so.tvsim_binary = "/opt/tvsim/bin/tvsim";
  so.sweep_file = "/data/gains.xml";
  for (const char* bad : {"00:10:00\ntouch /tmp/pwned", "10 minutes", "1:2:3:4", ""}) {
    so.time = bad;
    EXPECT_THROW(emit_slurm(s, o, so), InputError) << bad;
  }
  so.time = "1-12:00:00";
  for (const char* bad : {"1G\n#SBATCH --x", "lots", "1GB"}) {
    so.mem = bad;
    EXPECT_THROW(emit_slurm(s, o, so), InputError) << bad;
  }
  so.mem = "";
  so.partition = "debug; rm -rf /";
  EXPECT_THROW(emit_slurm(s, o, so), InputError);
  so.partition = "";
  CampaignOptions nl = options(fresh("slurm") / "line\nbreak");
  EXPECT_THROW(emit_slurm(s, nl, so), InputError);
  ControllerRegistry reg = registry();
  so.measure_mem = true;
  std::string sc = read_file(emit_slurm(s, o, so, &reg));
  const std::string abs = fs::absolute(out).lexically_normal().string();
  EXPECT_THAT(sc, HasSubstr("#SBATCH --output=\"" + abs + "/slurm/%A_%a.out\"\n"));
  EXPECT_THAT(sc, HasSubstr("--out '" + abs + "'"));
  EXPECT_THAT(sc, HasSubstr("#SBATCH --time=1-12:00:00\n"));
  // The memory asked for is measured, and it is at least what a case takes.
  EXPECT_THAT(sc, HasSubstr("# memory: case 0 peaked at "));
  const auto mem_at = sc.find("#SBATCH --mem=");
  ASSERT_NE(mem_at, std::string::npos);
  const long mem_mib = std::stol(sc.substr(mem_at + 14));
  const auto peak_at = sc.find("peaked at ");
  const long peak_mib = std::stol(sc.substr(peak_at + 10));
  EXPECT_GE(mem_mib, 2 * peak_mib);
  EXPECT_GE(mem_mib, 256);
  // It runs as is (one task, without Slurm) and writes that case's result.
  const std::string script = (out / "sweep.sbatch").string();
  std::string local = sc;
  auto replace_all = [&](const std::string& from, const std::string& to) {
    for (size_t at = local.find(from); at != std::string::npos; at = local.find(from, at + to.size()))
      local.replace(at, from.size(), to);
  };
  replace_all("'/opt/tvsim/bin/tvsim'", "'" + std::string(TVSIM_BINARY) + "'");
  replace_all("'/data/gains.xml'", "'" + fixture("gains.xml") + "'");
  std::ofstream(script) << local;
  const std::string cmd = "SLURM_ARRAY_TASK_ID=1 bash '" + script + "' >/dev/null 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_TRUE(fs::exists(case_dir(out.string(), 1, 4) + "/result.json"));
}

TEST(SweepCampaign, SlurmScriptIsAJobArrayOverChunksOfCases) {
  SweepSpec s = load_sweep(fixture("gains.xml"));
  auto out = fresh("slurm");
  CampaignOptions o = options(out);
  SlurmOptions so;
  so.chunk = 3;
  so.time = "00:05:00";
  so.partition = "debug";
  so.tvsim_binary = "/opt/tvsim/bin/tvsim";
  so.sweep_file = "/data/gains.xml";
  std::string path = emit_slurm(s, o, so);
  std::string sc = read_file(path);
  EXPECT_THAT(sc, ::testing::StartsWith("#!/bin/bash\n"));
  EXPECT_THAT(sc, HasSubstr("#SBATCH --array=0-1\n"));  // 4 cases in chunks of 3: 2 tasks
  EXPECT_THAT(sc, HasSubstr("#SBATCH --time=00:05:00\n"));
  EXPECT_THAT(sc, HasSubstr("#SBATCH --partition=debug\n"));
  EXPECT_THAT(sc, HasSubstr("'/opt/tvsim/bin/tvsim' sweep '/data/gains.xml' --out '"));
  EXPECT_THAT(sc, HasSubstr("--case \"$i\""));
  EXPECT_TRUE(fs::exists(out / "sweep.json"));
}

}  // namespace
