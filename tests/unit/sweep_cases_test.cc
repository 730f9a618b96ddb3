// Sweep files with an explicit list of <case>s (what a study's rounds are written as): each
// case its own parameters and seed, in file order; the errors at their lines.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/campaign/sweep.h"
#include "tvsim/error.h"

using namespace tvsim;
using ::testing::HasSubstr;

namespace {

std::string error_of(const std::string& body) {
  try {
    (void)parse_sweep_string("<sweep scene=\"s.xml\">\n" + body + "</sweep>\n", "cases.xml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SweepCases, ExplicitCasesExpandInFileOrderWithTheirSeedsAndParameters) {
  const SweepSpec s = parse_sweep_string(R"(<sweep scene="s.xml">
  <set param="duration" value="5"/>
  <case seed="7"><set param="kp" value="1"/><set param="x0" value="0 0.5 1"/></case>
  <case><set param="kd" value="3 &amp; 4"/></case>
  <case seed="9"><set param="kp" value="2"/></case>
</sweep>)",
                                         "dir/cases.xml");
  ASSERT_EQ(case_count(s), 3);
  EXPECT_EQ(parameter_columns(s), (std::vector<std::string>{"kp", "x0", "kd"}));
  const SweepCase a = expand_case(s, 0), b = expand_case(s, 1), c = expand_case(s, 2);
  EXPECT_EQ(a.index, 0);
  ASSERT_TRUE(a.seed.has_value());
  EXPECT_EQ(*a.seed, 7u);
  EXPECT_EQ(a.params, (std::vector<std::pair<std::string, std::string>>{{"kp", "1"}, {"x0", "0 0.5 1"}}));
  EXPECT_FALSE(b.seed.has_value()) << "no seed: the scene's own";
  EXPECT_EQ(b.params, (std::vector<std::pair<std::string, std::string>>{{"kd", "3 & 4"}}));
  EXPECT_EQ(c.index, 2);
  EXPECT_EQ(*c.seed, 9u);
  EXPECT_THROW(expand_case(s, 3), InputError);
  EXPECT_EQ(s.sets.size(), 1u);
}

TEST(SweepCases, MistakesAreRefusedAtTheirLine) {
  EXPECT_THAT(error_of("<grid param=\"a\" values=\"1 2\"/>\n<case><set param=\"b\" value=\"1\"/></case>\n"),
              HasSubstr("cases.xml:3: error: <case>: <case> lists the cases one by one; it cannot be combined"));
  EXPECT_THAT(error_of("<case seed=\"-1\"/>\n"), HasSubstr("cases.xml:2: error: <case>: seed: expected a non-negative whole number"));
  EXPECT_THAT(error_of("<case bogus=\"1\"/>\n"), HasSubstr("cases.xml:2: error: <case>: unknown attribute 'bogus'"));
  EXPECT_THAT(error_of("<case>\n<set param=\"a\" value=\"1\"/>\n<set param=\"a\" value=\"2\"/>\n</case>\n"),
              HasSubstr("cases.xml:4: error: <set>: parameter 'a' is set twice in this <case>"));
  EXPECT_THAT(error_of("<case><grid param=\"a\" values=\"1\"/></case>\n"), HasSubstr("unknown element in <case>"));
  EXPECT_THAT(error_of("<set param=\"a\" value=\"1\"/>\n<case><set param=\"a\" value=\"2\"/></case>\n"),
              HasSubstr("parameter 'a' is already set by a <set> of the sweep"));
  EXPECT_THAT(error_of("<case>text</case>\n"), HasSubstr("cases.xml:2: error: <case>: unexpected text"));
}

}  // namespace
