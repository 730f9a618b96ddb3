// A study's rounds and its matching rule (engine/campaign/study.h), driven by results written
// here from known functions of the matched gain instead of simulations: the search must land
// within the tolerance of the target on every replicate, on the root the closed form gives,
// report the extremum that cannot reach a target, and give every controller and level the same
// replicate (seed and drawn initial conditions).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "engine/campaign/study.h"
#include "engine/io/json_file.h"
#include "tvsim/error.h"

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;

namespace tvsim {
namespace {

const char* kStudy = R"(<study name="fake" scene="scene.xml" seed="5">
  <factor param="m" values="0 1"/>
  <replicates count="3" first="11"/>
  <uniform param="x0" low="-1 -1 -1" high="1 1 1"/>
  <controller name="cand" role="candidate"><set param="controller" value="a"/></controller>
  <controller name="plain"><set param="controller" value="b"/></controller>
  <controller name="matched">
    <set param="controller" value="b"/>
    <match param="P" metric="tau" low="1" high="100" tolerance="0.01"/>
  </controller>
  <metric name="err"/>
  <metric name="tau"/>
</study>)";

// The metrics of a run: `tau(P, level, replicate)` for the matched baseline, the candidate's
// target 3 + r, the plain baseline's 4 + r.
using TauFn = std::function<double(double P, long level, long replicate)>;

// Runs the study's rounds against the functions; returns the number of rounds.
int drive(const StudySpec& s, const fs::path& dir, const TauFn& tau, const std::function<double(long, long)>& target) {
  int k = 0;
  for (;; ++k) {
    const StudyPlan plan = plan_study(s, dir.string());
    if (plan.next.empty()) return plan.rounds_done;
    EXPECT_EQ(plan.rounds_done, k);
    json rows = json::array();
    for (const StudyRun& u : plan.next) {
      double t = 0, e = 0;
      const std::string c = s.controllers[size_t(u.controller)].name;
      if (c == "cand") t = target(u.level, u.replicate), e = 0.1;
      else if (c == "plain") t = 4.0 + double(u.replicate), e = 0.2;
      else t = tau(*u.matched_value, u.level, u.replicate), e = 1.0 / *u.matched_value;
      rows.push_back({{"status", "done"}, {"reason", ""}, {"metrics", {{"err", e}, {"tau", t}}}});
    }
    fs::create_directories(dir / "rounds" / fmt::format("{:03d}", k));
    write_json_file((dir / "rounds" / fmt::format("{:03d}", k) / "results.json").string(),
                    {{"rows", rows}, {"metrics", {{{"name", "tau"}, {"unit", "N m"}}, {{"name", "err"}, {"unit", "rad"}}}}});
    if (k > 60) ADD_FAILURE() << "too many rounds";
    if (k > 60) return k;
  }
}

StudySpec fake(const std::string& text = kStudy) { return parse_study_string(text, "/virtual/fake_study.xml"); }

TEST(StudyPlan, AMonotoneMetricIsMatchedWithinTheToleranceOnEveryReplicate) {
  const StudySpec s = fake();
  const fs::path dir = fs::temp_directory_path() / "study_monotone";
  fs::remove_all(dir);
  // tau = (1 + m) sqrt(P): the root is P = ((3 + r) / (1 + m))^2.
  const TauFn tau = [](double P, long l, long) { return (1.0 + double(l)) * std::sqrt(P); };
  const int rounds = drive(s, dir, tau, [](long, long r) { return 3.0 + double(r); });
  EXPECT_LE(rounds, 8) << "ends, then false-position steps";
  const StudyAnalysis a = analyse_study(s, dir.string());
  ASSERT_EQ(a.matching.size(), 6u);  // 2 levels x 3 replicates
  for (const auto& m : a.matching) {
    EXPECT_EQ(m.status, "matched");
    const double target = 3.0 + double(m.replicate);
    EXPECT_EQ(m.target, target);
    EXPECT_LE(std::fabs(m.achieved / target - 1.0), 0.01) << "within 1 %";
    EXPECT_DOUBLE_EQ(m.achieved, tau(m.value, m.level, m.replicate)) << "the run at the matched value";
    const double root = std::pow(target / (1.0 + double(m.level)), 2);
    EXPECT_NEAR(m.value / root, 1.0, 0.021) << "|d tau / tau| = |dP / P| / 2";
  }
  // The table compares the matched baseline's values at the matched gain.
  int seen = 0;
  for (const auto& c : a.comparisons) {
    if (c.baseline != "matched" || c.metric != "tau") continue;
    ++seen;
    EXPECT_EQ(c.stats.n, 3);
    EXPECT_LE(std::fabs(c.stats.mean_diff), 0.01 * 4.0);
  }
  EXPECT_EQ(seen, 2);
  EXPECT_TRUE(fs::exists(dir / "comparisons.csv"));
  EXPECT_TRUE(fs::exists(dir / "matching.csv"));
  EXPECT_TRUE(fs::exists(dir / "study.json"));
  // The plain baseline: 4 + r against 3 + r, a difference of exactly -1 on every replicate.
  for (const auto& c : a.comparisons)
    if (c.baseline == "plain" && c.metric == "tau") {
      EXPECT_NEAR(c.stats.mean_diff, -1.0, 1e-12);
      EXPECT_EQ(c.stats.verdict, Verdict::Better);
    }
}

TEST(StudyPlan, BeyondTheBracketTheSearchWidensAndAnUnreachableTargetIsReported) {
  const StudySpec s = fake();
  {
    // tau = P, targets 500-502 beyond high = 100: widened to 400, 1600, then bracketed.
    const fs::path dir = fs::temp_directory_path() / "study_widen";
    fs::remove_all(dir);
    drive(s, dir, [](double P, long, long) { return P; }, [](long, long r) { return 500.0 + double(r); });
    for (const auto& m : analyse_study(s, dir.string()).matching) {
      EXPECT_EQ(m.status, "matched");
      EXPECT_NEAR(m.value / m.target, 1.0, 0.01);
    }
  }
  {
    // A minimum of 2 at P = 10: a target of 1.5 is out of reach; 2.5 has two roots,
    // 10 exp(-+sqrt(0.5)); the search takes the lower one.
    const TauFn u = [](double P, long, long) { return 2.0 + std::pow(std::log(P / 10.0), 2); };
    const fs::path dir = fs::temp_directory_path() / "study_extremum";
    fs::remove_all(dir);
    drive(s, dir, u, [](long l, long) { return l == 0 ? 1.5 : 2.5; });
    for (const auto& m : analyse_study(s, dir.string()).matching) {
      if (m.level == 0) {
        EXPECT_THAT(m.status, HasSubstr("unmatched"));
        EXPECT_THAT(m.status, HasSubstr("extremum"));
        EXPECT_THAT(m.status, HasSubstr("came closest at P = "));
      } else {
        EXPECT_EQ(m.status, "matched");
        EXPECT_NEAR(m.value, 10.0 * std::exp(-std::sqrt(0.5)), 0.03 * 4.93);
      }
    }
    // root="highest": the upper root, 10 exp(+sqrt(0.5)).
    std::string hi = kStudy;
    const std::string tol = "tolerance=\"0.01\"";
    hi.replace(hi.find(tol), tol.size(), tol + " root=\"highest\"");
    const StudySpec sh = parse_study_string(hi, "/virtual/fake_high.xml");
    const fs::path dh = fs::temp_directory_path() / "study_extremum_high";
    fs::remove_all(dh);
    drive(sh, dh, u, [](long, long) { return 2.5; });
    for (const auto& m : analyse_study(sh, dh.string()).matching) {
      EXPECT_EQ(m.status, "matched");
      EXPECT_NEAR(m.value, 10.0 * std::exp(std::sqrt(0.5)), 0.03 * 20.3);
    }
    // The unmatched pairs are left out of the comparisons of level 0.
    for (const auto& c : analyse_study(s, dir.string()).comparisons)
      if (c.baseline == "matched") {
        EXPECT_EQ(c.stats.n, c.level == 0 ? 0 : 3);
      }
  }
}

TEST(StudyPlan, EveryControllerAndLevelMeetsTheSameReplicates) {
  const StudySpec s = fake();
  const fs::path dir = fs::temp_directory_path() / "study_rounds";
  fs::remove_all(dir);
  fs::create_directories(dir / "rounds");
  const StudyPlan plan = plan_study(s, dir.string());
  // Round 0: per level and replicate, the candidate, the plain baseline, and the matched one at both ends.
  ASSERT_EQ(plan.next.size(), size_t(2 * 3 * 4));
  const std::string file = write_round(s, dir.string(), 0, plan.next);
  const SweepSpec round = load_sweep(file);
  ASSERT_EQ(case_count(round), long(plan.next.size()));
  std::map<long, std::string> x0_of_replicate;
  std::map<long, std::uint64_t> seed_of_replicate;
  for (long i = 0; i < case_count(round); ++i) {
    const SweepCase c = expand_case(round, i);
    const StudyRun& u = plan.next[size_t(i)];
    std::map<std::string, std::string> p(c.params.begin(), c.params.end());
    ASSERT_TRUE(p.count("x0") && p.count("m") && p.count("controller"));
    EXPECT_EQ(p["m"], u.level == 0 ? "0" : "1");
    if (u.matched_value) {
      EXPECT_EQ(std::stod(p["P"]), *u.matched_value);
    }
    auto it = x0_of_replicate.emplace(u.replicate, p["x0"]).first;
    EXPECT_EQ(it->second, p["x0"]) << "replicate " << u.replicate << " has the same initial conditions in every run";
    auto is = seed_of_replicate.emplace(u.replicate, *c.seed).first;
    EXPECT_EQ(is->second, *c.seed);
  }
  EXPECT_EQ(seed_of_replicate.at(0), 11u);
  EXPECT_EQ(seed_of_replicate.at(2), 13u);
  EXPECT_NE(x0_of_replicate.at(0), x0_of_replicate.at(1)) << "replicates differ from each other";
  // The replicates' draws are those of replicate_sets (a pure function of the study's seed).
  EXPECT_EQ(replicate_sets(s, 1).front().second, x0_of_replicate.at(1));
}

TEST(StudyPlan, BadStudiesAreRefusedAtTheirLine) {
  auto err = [](const std::string& body) {
    try {
      (void)parse_study_string("<study scene=\"s.xml\">\n" + body + "</study>\n", "bad.xml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string two = "<controller name=\"a\" role=\"candidate\"/>\n<controller name=\"b\"/>\n<metric name=\"e\"/>\n";
  EXPECT_THAT(err("<controller name=\"a\"/>\n<controller name=\"b\"/>\n<metric name=\"e\"/>\n"),
              HasSubstr("exactly one <controller role=\"candidate\">"));
  EXPECT_THAT(err(two + "<bogus/>\n"), HasSubstr("bad.xml:5: error: <bogus>: unknown element"));
  EXPECT_THAT(err("<controller name=\"a\" role=\"candidate\"/>\n<controller name=\"b\"><match param=\"P\" metric=\"t\" "
                  "low=\"1\" high=\"2\" to=\"zz\"/></controller>\n<metric name=\"e\"/>\n"),
              HasSubstr("bad.xml:3: error: <match>: to: no controller named 'zz'"));
  EXPECT_THAT(err(two + "<factor param=\"m\" values=\"1 2\"/>\n<set param=\"m\" value=\"3\"/>\n"),
              HasSubstr("bad.xml:6: error: <set>: parameter 'm' is already given by a <factor>"));
  EXPECT_THAT(err(two + "<factor param=\"m\" values=\"1 2\"/>\n<replicates count=\"0\"/>\n"), HasSubstr("bad.xml:6"));
  EXPECT_THAT(err("<controller name=\"a\" role=\"candidate\"/>\n<controller name=\"b\"><match param=\"P\" metric=\"t\" "
                  "low=\"0\" high=\"2\"/></controller>\n<metric name=\"e\"/>\n"),
              HasSubstr("a log-scale search needs low > 0"));
  EXPECT_THAT(err("<controller name=\"a\" role=\"candidate\"/>\n<metric name=\"e\"/>\n"), HasSubstr("at least two"));
  EXPECT_THAT(err(two + "<metric name=\"e\"/>\n"), HasSubstr("bad.xml:5: error: <metric>: metric 'e' is listed twice"));
  // A reduced study asks for no more replicates than the study has.
  StudyOverrides ov;
  ov.replicates = 4;
  EXPECT_THROW(parse_study_string(kStudy, "/virtual/fake_study.xml", ov), InputError);
  ov.replicates = 2;
  const StudySpec r = parse_study_string(kStudy, "/virtual/fake_study.xml", ov);
  EXPECT_EQ(r.replicates(), 2);
  EXPECT_NE(r.text_hash, fake().text_hash) << "a reduced study is another study (its directory is refused)";
}

}  // namespace
}  // namespace tvsim
