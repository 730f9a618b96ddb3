#include "engine/io/channel_table.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace tvsim {
namespace {

TEST(Glob, MatchesLikeAShell) {
  EXPECT_TRUE(glob_match("*", "arm.q1"));
  EXPECT_TRUE(glob_match("arm.*", "arm.q1"));
  EXPECT_TRUE(glob_match("arm.q?", "arm.q1"));
  EXPECT_FALSE(glob_match("arm.q?", "arm.q12"));
  EXPECT_TRUE(glob_match("*.tau*", "ctl.tau1"));
  EXPECT_FALSE(glob_match("ctl.*", "arm.q1"));
  EXPECT_TRUE(glob_match("a*b*c", "aXbYbZc"));
}

TEST(ChannelTable, SelectsInDeclarationOrderAndRefusesDuplicates) {
  ChannelTable t;
  double x = 1;
  t.add("arm.q1", "rad", [&] { return x; });
  t.add("ctl.tau1", "N m", [&] { return 2 * x; });
  t.add("arm.q2", "rad", [&] { return 3 * x; });
  auto s = t.select({"arm.*"});
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0]->name, "arm.q1");
  EXPECT_EQ(s[1]->name, "arm.q2");
  EXPECT_THROW(t.add("arm.q1", "rad", [] { return 0.0; }), std::invalid_argument);
  EXPECT_THROW(t.add("bad,name", "", [] { return 0.0; }), std::invalid_argument);
  EXPECT_EQ(channel_header("arm.q1", "rad"), "arm.q1[rad]");
  EXPECT_EQ(channel_header("ctl.kappa", ""), "ctl.kappa");
}

}  // namespace
}  // namespace tvsim
