// `tvsim compare`: the Taylor-window and friction tables run every row to the end (short
// durations here; docs/results.md's tables use the scenes' own), a bad table name is a usage
// error, and the scenes of those experiments pass `tvsim check`.
#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "tests/e2e/cli_helpers.h"

namespace tvsim {
namespace {

using testing::run_tvsim;

int rows_done(const std::string& table, int* rows) {
  std::istringstream is(table);
  std::string line;
  int done = 0;
  *rows = 0;
  while (std::getline(is, line)) {
    if (line.rfind("| ", 0) != 0 || line.find("| status |") != std::string::npos) continue;
    ++*rows;
    if (line.size() >= 7 && line.compare(line.size() - 7, 7, " done |") == 0) ++done;
  }
  return done;
}

TEST(CompareCommand, TaylorWindowTableHasEveryRowDone) {
  const auto r = run_tvsim("compare --table taylor-window --duration 0.6", "taylor_window");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  int rows = 0;
  EXPECT_EQ(rows_done(r.out, &rows), 32) << r.out;
  EXPECT_EQ(rows, 32);
  EXPECT_NE(r.out.find("| single link, bullet | 1 | at T (eq. 28) | 20 (20) |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| single link, analytic | 2 | at s (eq. 10) | 1 (1) |"), std::string::npos) << r.out;
}

TEST(CompareCommand, FrictionIdentifiabilityTableHasEveryRowDone) {
  const auto r = run_tvsim("compare --table friction-identifiability --duration 2.5", "friction_identifiability");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  int rows = 0;
  EXPECT_EQ(rows_done(r.out, &rows), 16) << r.out;
  EXPECT_NE(r.out.find("| constant I, no d | 1 | 0 | 0.5 sin(pi t) |"), std::string::npos) << r.out;
}

TEST(CompareCommand, FrictionTableHasEveryRowDone) {
  const auto r = run_tvsim("compare --table friction --duration 3.2", "friction");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  int rows = 0;
  EXPECT_EQ(rows_done(r.out, &rows), 6) << r.out;
  EXPECT_NE(r.out.find("| adapted (eq. 27) |"), std::string::npos) << r.out;
}

// The default table (docs/results.md's seed-001 results) runs its 24 pairs to the end: the
// scenes' own <plot>s name channels of their own controllers (ctl.Ihat), which the other
// laws swapped in do not publish, so the pairs run without the scenes' plots.
TEST(CompareCommand, Seed001TableHasEveryRowDone) {
  const auto r = run_tvsim("compare --duration 0.05", "seed001");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  int rows = 0;
  EXPECT_EQ(rows_done(r.out, &rows), 24) << r.out << r.err;
  EXPECT_EQ(rows, 24);
}

// --plants and --controllers take several names, as --help shows ("..."), and refuse an
// unknown one.
TEST(CompareCommand, FiltersTakeSeveralNames) {
  const auto r = run_tvsim("compare --duration 0.05 --plants single_link twolink --controllers pd computed_torque",
                           "filters");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  int rows = 0;
  EXPECT_EQ(rows_done(r.out, &rows), 8) << r.out;
  EXPECT_NE(r.out.find("| two-link experiment, Bullet | computed_torque |"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("| pouring"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("| taylor_adaptive |"), std::string::npos) << r.out;
  const auto bad = run_tvsim("compare --duration 0.05 --controllers pd nope", "filters_bad");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("nope"), std::string::npos) << bad.err;
}

TEST(CompareCommand, UnknownTableIsAUsageError) {
  const auto r = run_tvsim("compare --table nope", "bad_table");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--table"), std::string::npos) << r.err;
}

// The scenes of these experiments pass `tvsim check` (what `run` would reject at start-up).
TEST(LawScenes, PassCheck) {
  for (const char* f : {"single_link_taylor_window.xml", "twolink_experiment_friction.xml",
                        "spacecraft_slosh_tracking.xml", "single_link_robust.xml", "single_link_friction.xml",
                        "paper_sac_study.xml", "spacecraft_growth.xml"}) {
    const auto r = run_tvsim("check " + testing::scene(std::string("scenes/") + f), "check");
    EXPECT_EQ(r.exit_code, 0) << f << ": " << r.err;
  }
}

}  // namespace
}  // namespace tvsim
