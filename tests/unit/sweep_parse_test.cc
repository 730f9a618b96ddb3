// Sweep files: parsing, errors with file:line, deterministic case expansion and the
// statistics of the random dispersions.
#include <cmath>
#include <set>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/campaign/sweep.h"
#include "tvsim/error.h"
#include "engine/core/rng.h"
#include "tvsim/params.h"

using namespace tvsim;
using ::testing::HasSubstr;

namespace {

SweepSpec parse(const std::string& body, const std::string& root_attrs = R"(scene="s.xml" seed="5")") {
  return parse_sweep_string("<sweep " + root_attrs + ">\n" + body + "</sweep>\n", "dir/t.xml");
}

// The error text of parsing `text` (as a whole file), or "" when it parses.
std::string error_of(const std::string& text) {
  try {
    parse_sweep_string(text, "bad.xml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::vector<double> numbers(const std::string& s) { return *parse_numbers(s); }

TEST(SweepParse, GridsAndSeedsExpandInMixedRadixOrderSeedsFastest) {
  SweepSpec s = parse(R"(<grid param="a" values="1 2 3"/>
<grid param="b" values="x y"/>
<seeds count="4" first="10"/>
)");
  EXPECT_EQ(s.scene, "dir/s.xml");
  EXPECT_EQ(s.name, "t");
  ASSERT_EQ(case_count(s), 3 * 2 * 4);
  // i = ((a * 2) + b) * 4 + seed
  for (long i = 0; i < case_count(s); ++i) {
    SweepCase c = expand_case(s, i);
    ASSERT_TRUE(c.seed);
    EXPECT_EQ(*c.seed, 10u + std::uint64_t(i % 4));
    EXPECT_EQ(c.params[0].second, std::to_string(1 + i / 8));
    EXPECT_EQ(c.params[1].second, (i / 4) % 2 == 0 ? "x" : "y");
  }
  EXPECT_EQ(parameter_columns(s), (std::vector<std::string>{"a", "b"}));
  EXPECT_THROW(expand_case(s, 24), InputError);
}

TEST(SweepParse, LinearAndLogGridsHitTheirEndPointsExactly) {
  SweepSpec s = parse(R"(<grid param="a" from="0" to="1" count="5"/>
<grid param="b" from="1e-3" to="10" count="5" scale="log"/>
)");
  ASSERT_EQ(s.grids[0].values, (std::vector<std::string>{"0", "0.25", "0.5", "0.75", "1"}));
  ASSERT_EQ(s.grids[1].values.size(), 5u);
  EXPECT_EQ(s.grids[1].values.front(), "0.001");
  EXPECT_EQ(s.grids[1].values.back(), "10");
  // log spacing: 1e-3, 1e-2, 1e-1, 1, 10 (each within rounding of exp/log)
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(std::log10(std::stod(s.grids[1].values[size_t(k)])), k - 3, 1e-12);
}

TEST(SweepParse, VectorGridValuesAreSeparatedBySemicolons) {
  SweepSpec s = parse(R"(<grid param="g" values="0 0 -9.81; 0 0 -1.62"/>)");
  EXPECT_EQ(s.grids[0].values, (std::vector<std::string>{"0 0 -9.81", "0 0 -1.62"}));
}

TEST(SweepParse, NoSeedsMeansOneRunPerPointWithTheScenesSeed) {
  SweepSpec s = parse(R"(<grid param="a" values="1 2"/>)");
  EXPECT_EQ(case_count(s), 2);
  EXPECT_FALSE(expand_case(s, 0).seed);
  SweepSpec v = parse(R"(<seeds values="3 9 4"/>)");
  EXPECT_EQ(*expand_case(v, 2).seed, 4u);
}

TEST(SweepParse, CaseIIsTheSameWhateverElseTheSweepDisperses) {
  // Each parameter's stream derives from (sweep seed, case index, parameter name): adding a
  // dispersion, or reordering, does not change the draws of the others.
  SweepSpec a = parse(R"(<uniform param="x" low="0" high="1"/>
<seeds count="8"/>)");
  SweepSpec b = parse(R"(<normal param="y" mean="0" sd="1"/>
<uniform param="x" low="0" high="1"/>
<seeds count="8"/>)");
  for (long i = 0; i < 8; ++i) {
    EXPECT_EQ(expand_case(a, i).params[0].second, expand_case(b, i).params[1].second);
    EXPECT_EQ(expand_case(a, i).params[0].second, expand_case(a, i).params[0].second);
  }
  // A different sweep seed gives different draws.
  SweepSpec c = parse(R"(<uniform param="x" low="0" high="1"/>
<seeds count="8"/>)", R"(scene="s.xml" seed="6")");
  EXPECT_NE(expand_case(a, 0).params[0].second, expand_case(c, 0).params[0].second);
}

// Sample moments over n cases; the tolerances are 5 standard errors of the estimate (a
// false failure has probability below 1e-6 per check, and the draws are deterministic).
struct Moments {
  double mean = 0, var = 0;
};
Moments moments(const SweepSpec& s, size_t param, size_t component, bool log = false) {
  const long n = case_count(s);
  double sum = 0, sum2 = 0;
  for (long i = 0; i < n; ++i) {
    double v = numbers(expand_case(s, i).params[param].second)[component];
    if (log) v = std::log(v);
    sum += v;
    sum2 += v * v;
  }
  Moments m;
  m.mean = sum / double(n);
  m.var = sum2 / double(n) - m.mean * m.mean;
  return m;
}

TEST(SweepDispersion, UniformNormalAndLogUniformHaveTheirMoments) {
  const long n = 20000;
  SweepSpec s = parse(R"(<uniform param="u" low="1 -2" high="3 2"/>
<normal param="g" mean="5" sd="0.5"/>
<loguniform param="l" low="1e-3" high="1e1"/>
<seeds count=")" + std::to_string(n) + R"("/>)");
  const double se = 5.0 / std::sqrt(double(n));
  // uniform on [1, 3): mean 2, variance (b - a)^2 / 12 = 1/3
  Moments u0 = moments(s, 0, 0), u1 = moments(s, 0, 1);
  EXPECT_NEAR(u0.mean, 2.0, se * std::sqrt(1.0 / 3));
  EXPECT_NEAR(u1.mean, 0.0, se * std::sqrt(16.0 / 12));
  EXPECT_NEAR(u0.var, 1.0 / 3, se * std::sqrt(4.0 / 45));  // var of (x-m)^2 for uniform: (b-a)^4/180
  Moments g = moments(s, 1, 0);
  EXPECT_NEAR(g.mean, 5.0, se * 0.5);
  EXPECT_NEAR(g.var, 0.25, se * std::sqrt(2.0) * 0.25);  // var of s^2 ~ 2 sigma^4
  // log-uniform: log x uniform on [log 1e-3, log 10)
  Moments l = moments(s, 2, 0, true);
  const double la = std::log(1e-3), lb = std::log(1e1);
  EXPECT_NEAR(l.mean, 0.5 * (la + lb), se * (lb - la) / std::sqrt(12.0));
  for (long i = 0; i < 200; ++i) {
    auto v = numbers(expand_case(s, i).params[0].second);
    ASSERT_EQ(v.size(), 2u);
    EXPECT_GE(v[0], 1.0);
    EXPECT_LT(v[0], 3.0);
    double x = numbers(expand_case(s, i).params[2].second)[0];
    EXPECT_GE(x, 1e-3);
    EXPECT_LE(x, 1e1);
  }
}

TEST(SweepDispersion, TruncatedNormalStaysInItsBounds) {
  SweepSpec s = parse(R"(<normal param="m" mean="1" sd="1" low="0.5" high="1.2"/>
<seeds count="2000"/>)");
  for (long i = 0; i < case_count(s); ++i) {
    double v = numbers(expand_case(s, i).params[0].second)[0];
    ASSERT_GE(v, 0.5);
    ASSERT_LE(v, 1.2);
  }
}

TEST(SweepDispersion, DrawnValuesReadBackExactly) {
  SweepSpec s = parse(R"(<normal param="m" mean="1" sd="1"/>)");
  std::string t = expand_case(s, 0).params[0].second;
  double v = numbers(t)[0];
  EXPECT_EQ(format_number(v), t);
}

bool physical(const Mat3& I, double tol = 1e-9) {
  if ((I - I.transpose()).cwiseAbs().maxCoeff() > 1e-15 * I.norm()) return false;
  Eigen::SelfAdjointEigenSolver<Mat3> es(I);
  Vec3 m = es.eigenvalues();  // ascending
  return m[0] > 0 && m[0] + m[1] >= m[2] * (1 - tol);
}

TEST(SweepDispersion, InertiaDrawsStayPhysicalNearTheTriangleLimit) {
  // A nearly flat plate (I1 + I2 = 1.02 I3) is the hard case: the triangle inequality
  // fails for about half of the unconstrained perturbations, which are redrawn.
  Mat3 nominal;
  nominal << 1.0, 0.1, 0.0, 0.1, 2.0, 0.05, 0.0, 0.05, 2.98;
  for (int i = 0; i < 4000; ++i) {
    Mat3 I = draw_inertia(nominal, 0.05, 0.2, stream_seed(1, std::to_string(i)));
    ASSERT_TRUE(physical(I)) << I;
  }
}

TEST(SweepDispersion, InertiaMomentsAreCentredOnTheNominalOnes) {
  // Far from the triangle limit (I1 + I2 - I3 = 0.7, 6.5 standard deviations of that
  // combination at moment_sd = 0.05) no draw is rejected, so each principal moment, read in
  // the nominal principal axes (angle_sd = 0: no sorting bias), has mean m_k and standard
  // deviation 0.05 m_k. Tolerance: 5 standard errors.
  Mat3 R = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const Vec3 m0(1.0, 1.2, 1.5);
  Mat3 nominal = R * m0.asDiagonal() * R.transpose();
  const int n = 4000;
  Vec3 sum = Vec3::Zero(), sum2 = Vec3::Zero();
  for (int i = 0; i < n; ++i) {
    Mat3 I = draw_inertia(nominal, 0.05, 0.0, stream_seed(2, std::to_string(i)));
    ASSERT_TRUE(physical(I)) << I;
    Vec3 m = (R.transpose() * I * R).diagonal();
    // The principal axes did not move: the off-diagonal part in them is rounding only.
    Mat3 off = R.transpose() * I * R;
    off.diagonal().setZero();
    ASSERT_LT(off.cwiseAbs().maxCoeff(), 1e-14);
    sum += m;
    sum2 += m.cwiseProduct(m);
  }
  Vec3 mean = sum / n;
  for (int k = 0; k < 3; ++k) {
    const double sd = 0.05 * m0[k];
    EXPECT_NEAR(mean[k], m0[k], 5 * sd / std::sqrt(n)) << k;
    EXPECT_NEAR(std::sqrt(sum2[k] / n - mean[k] * mean[k]), sd, 5 * sd / std::sqrt(2.0 * n)) << k;
  }
}

TEST(SweepDispersion, InertiaRotationAloneKeepsThePrincipalMoments) {
  Mat3 nominal = Vec3(1.0, 2.0, 2.5).asDiagonal();
  for (int i = 0; i < 50; ++i) {
    Mat3 I = draw_inertia(nominal, 0.0, 1.0, stream_seed(9, std::to_string(i)));
    Eigen::SelfAdjointEigenSolver<Mat3> es(I);
    EXPECT_NEAR(es.eigenvalues()[0], 1.0, 1e-12);
    EXPECT_NEAR(es.eigenvalues()[1], 2.0, 1e-12);
    EXPECT_NEAR(es.eigenvalues()[2], 2.5, 1e-12);
  }
  Mat3 same = draw_inertia(nominal, 0.0, 0.0, 3);
  EXPECT_LT((same - nominal).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(SweepDispersion, InertiaElementWritesSixNumbersTheSceneReads) {
  SweepSpec s = parse(R"(<inertia param="J" diag="1 2 2.5" moment_sd="0.1" angle_sd="0.3"/>
<seeds count="20"/>)");
  for (long i = 0; i < 20; ++i) {
    auto v = numbers(expand_case(s, i).params[0].second);
    ASSERT_EQ(v.size(), 6u);
    Mat3 I;
    I << v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], v[5];
    EXPECT_TRUE(physical(I, 1e-9)) << I;
  }
}

struct BadCase {
  const char* name;
  const char* text;
  const char* where;  // "bad.xml:LINE: error: <element>"
  const char* what;
};

class SweepErrors : public ::testing::TestWithParam<BadCase> {};

TEST_P(SweepErrors, NameFileLineAndElement) {
  std::string e = error_of(GetParam().text);
  EXPECT_THAT(e, HasSubstr(GetParam().where)) << e;
  EXPECT_THAT(e, HasSubstr(GetParam().what)) << e;
}

INSTANTIATE_TEST_SUITE_P(
    All, SweepErrors,
    ::testing::Values(
        BadCase{"malformed", "<sweep scene=\"a.xml\">\n<grid param=\"a\" values=\"1\">\n</sweep>", "bad.xml:", "<xml>: malformed XML"},
        BadCase{"root", "<tvsim/>", "bad.xml:1: error: <tvsim>", "must be <sweep>"},
        BadCase{"no_scene", "<sweep>\n</sweep>", "bad.xml:1: error: <sweep>", "missing attribute 'scene'"},
        BadCase{"unknown_element", "<sweep scene=\"a.xml\">\n\n<gird param=\"a\"/>\n</sweep>", "bad.xml:3: error: <gird>", "unknown element"},
        BadCase{"unknown_attribute", "<sweep scene=\"a.xml\">\n<grid param=\"a\"\n values=\"1\" vals=\"2\"/>\n</sweep>", "bad.xml:3: error: <grid>", "unknown attribute 'vals'"},
        BadCase{"root_attribute", "<sweep scene=\"a.xml\"\n seeed=\"1\">\n</sweep>", "bad.xml:2: error: <sweep>", "unknown attribute 'seeed'"},
        // One number parser: "1,,2" (an empty entry) is refused as in scene files.
        BadCase{"double_comma", "<sweep scene=\"a.xml\">\n<uniform param=\"a\"\n  low=\"1,,2\" high=\"3,4\"/>\n</sweep>", "bad.xml:3: error: <uniform>", "expected finite numbers"},
        BadCase{"nan", "<sweep scene=\"a.xml\">\n<uniform param=\"a\"\n  low=\"nan\" high=\"1\"/>\n</sweep>", "bad.xml:3: error: <uniform>", "expected finite numbers"},
        BadCase{"hex", "<sweep scene=\"a.xml\">\n<grid param=\"a\" from=\"0x1\" to=\"2\" count=\"2\"/>\n</sweep>", "bad.xml:2: error: <grid>", "expected a finite number"},
        BadCase{"twice", "<sweep scene=\"a.xml\">\n<grid param=\"a\" values=\"1\"/>\n<uniform param=\"a\" low=\"0\" high=\"1\"/>\n</sweep>", "bad.xml:3: error: <uniform>", "already set or swept"},
        BadCase{"loguniform_zero", "<sweep scene=\"a.xml\">\n<loguniform param=\"a\" low=\"0\" high=\"1\"/>\n</sweep>", "bad.xml:2: error: <loguniform>", "must be > 0"},
        BadCase{"high_below_low", "<sweep scene=\"a.xml\">\n<uniform param=\"a\" low=\"2\" high=\"1\"/>\n</sweep>", "bad.xml:2: error: <uniform>", "must be >= low"},
        BadCase{"vector_sizes", "<sweep scene=\"a.xml\">\n<uniform param=\"a\" low=\"0 0\" high=\"1\"/>\n</sweep>", "bad.xml:2: error: <uniform>", "expected 2 numbers"},
        BadCase{"negative_sd", "<sweep scene=\"a.xml\">\n<normal param=\"a\" mean=\"0\" sd=\"-1\"/>\n</sweep>", "bad.xml:2: error: <normal>", "sd: must be >= 0"},
        BadCase{"grid_both", "<sweep scene=\"a.xml\">\n<grid param=\"a\" values=\"1\" from=\"0\"/>\n</sweep>", "bad.xml:2: error: <grid>", "not both"},
        BadCase{"log_grid", "<sweep scene=\"a.xml\">\n<grid param=\"a\" from=\"0\" to=\"1\" count=\"3\" scale=\"log\"/>\n</sweep>", "bad.xml:2: error: <grid>", "from > 0"},
        BadCase{"seeds_twice", "<sweep scene=\"a.xml\">\n<seeds count=\"2\"/>\n<seeds count=\"3\"/>\n</sweep>", "bad.xml:3: error: <seeds>", "at most one"},
        BadCase{"seeds_both", "<sweep scene=\"a.xml\">\n<seeds count=\"2\" values=\"1\"/>\n</sweep>", "bad.xml:2: error: <seeds>", "exactly one"},
        BadCase{"seed_negative", "<sweep scene=\"a.xml\">\n<seeds values=\"1 -2\"/>\n</sweep>", "bad.xml:2: error: <seeds>", "non-negative whole"},
        BadCase{"seed_repeated", "<sweep scene=\"a.xml\">\n<seeds values=\"1 2 1\"/>\n</sweep>", "bad.xml:2: error: <seeds>", "listed twice"},
        BadCase{"too_many", "<sweep scene=\"a.xml\">\n<grid param=\"a\" from=\"0\" to=\"1\" count=\"10000\"/>\n<seeds count=\"10000\"/>\n</sweep>", "bad.xml:3: error: <seeds>", "more than 10000000 cases"},
        BadCase{"inertia_not_physical", "<sweep scene=\"a.xml\">\n<inertia param=\"J\" diag=\"1 1 3\"/>\n</sweep>", "bad.xml:2: error: <inertia>", "triangle inequality"},
        BadCase{"inertia_not_symmetric", "<sweep scene=\"a.xml\">\n<inertia param=\"J\" inertia=\"1 0.1 0 0 1 0 0 0 1\"/>\n</sweep>", "bad.xml:2: error: <inertia>", "symmetric"},
        BadCase{"param_name", "<sweep scene=\"a.xml\">\n<grid param=\"a b\" values=\"1\"/>\n</sweep>", "bad.xml:2: error: <grid>", "not a parameter name"},
        BadCase{"metrics_empty", "<sweep scene=\"a.xml\">\n<metrics names=\" \"/>\n</sweep>", "bad.xml:2: error: <metrics>", "expected metric names"},
        BadCase{"child", "<sweep scene=\"a.xml\">\n<grid param=\"a\" values=\"1\">\n<x/></grid>\n</sweep>", "bad.xml:3: error: <x>", "takes no child elements"},
        BadCase{"text", "<sweep scene=\"a.xml\">\nhello\n</sweep>", "bad.xml:2: error: <sweep>", "unexpected text"}),
    [](const ::testing::TestParamInfo<BadCase>& i) { return std::string(i.param.name); });

}  // namespace
