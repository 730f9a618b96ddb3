#include "engine/io/channel_table.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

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


// Groups (Channels::add_group) against reading each channel on its own: a sampler reads
// every group once per sample, whatever part of it is selected and in whatever order,
// and gives the same values as the channels' own getters.
TEST(ChannelSampler, ReadsEachGroupOnceAndAgreesWithTheChannelsOwnValues) {
  ChannelTable t;
  int group_calls = 0, single_calls = 0;
  double x = 1.5;
  t.add("a.single", "m", "one on its own", [&] { ++single_calls; return 10 * x; });
  t.add_group({{"g.0", "rad", "zero"}, {"g.1", "rad", "one"}, {"g.2", "rad/s", "two"}}, [&](double* out) {
    ++group_calls;
    for (int i = 0; i < 3; ++i) out[i] = x + i;
  });
  t.add_group({{"h.0", "", "h zero"}, {"h.1", "", "h one"}}, [&](double* out) {
    ++group_calls;
    out[0] = -x;
    out[1] = -2 * x;
  });
  EXPECT_EQ(t.find("g.2")->unit, "rad/s");
  EXPECT_EQ(t.find("g.2")->description, "two");
  EXPECT_EQ(t.find("a.single")->description, "one on its own");
  for (const std::vector<std::string>& pattern :
       std::vector<std::vector<std::string>>{{"*"}, {"g.1", "h.*"}, {"g.2", "a.*"}, {"h.1"}}) {
    std::vector<const Channel*> sel = t.select(pattern);
    std::reverse(sel.begin(), sel.end());  // any order, also against the groups' own
    ChannelSampler s(sel);
    ASSERT_EQ(s.size(), sel.size());
    std::vector<double> got(sel.size());
    group_calls = single_calls = 0;
    x += 1.0;
    s.sample(got.data());
    int groups = 0, singles = 0;
    for (const std::string g : {"g.", "h."}) {
      bool any = false;
      for (const Channel* c : sel) any = any || c->name.rfind(g, 0) == 0;
      groups += any;
    }
    for (const Channel* c : sel) singles += c->name == "a.single";
    EXPECT_EQ(group_calls, groups);
    EXPECT_EQ(single_calls, singles);
    for (size_t i = 0; i < sel.size(); ++i) EXPECT_EQ(got[i], sel[i]->get()) << sel[i]->name;
  }
  // The whole table in declaration order: the groups write straight into the row.
  ChannelSampler all(t.select({"*"}));
  std::vector<double> row(all.size());
  all.sample(row.data());
  EXPECT_EQ(row, (std::vector<double>{10 * x, x, x + 1, x + 2, -x, -2 * x}));
  // Names stay unique across groups and single channels.
  EXPECT_THROW(t.add_group({{"g.1", "", ""}}, [](double*) {}), std::invalid_argument);
  EXPECT_THROW(t.add_group({{"n.0", "", ""}, {"n.0", "", ""}}, [](double*) {}), std::invalid_argument);
  EXPECT_THROW(t.add("a.single", "", [] { return 0.0; }), std::invalid_argument);
  EXPECT_EQ(t.find("n.0"), nullptr);  // a refused group adds nothing
}

// A Channels of another kind (a plugin's own, a test double) gets groups through the API's
// default add_group: one getter per channel, the same values.
TEST(ChannelSampler, TheApisDefaultGroupDeclaresEachChannel) {
  struct Plain : Channels {
    using Channels::add;
    void add(const std::string& name, const std::string& unit, const std::string& description,
             std::function<double()> get) override {
      names.push_back(name + "[" + unit + "] " + description);
      getters.push_back(std::move(get));
    }
    std::vector<std::string> names;
    std::vector<std::function<double()>> getters;
  } p;
  double v = 3;
  p.add_group({{"a", "m", "first"}, {"b", "s", "second"}}, [&](double* out) { out[0] = v; out[1] = 2 * v; });
  p.add("c", "kg", [&] { return 5 * v; });  // without a meaning (plugins of API version 3)
  ASSERT_EQ(p.names, (std::vector<std::string>{"a[m] first", "b[s] second", "c[kg] "}));
  v = 4;
  EXPECT_EQ(p.getters[0](), 4);
  EXPECT_EQ(p.getters[1](), 8);
  EXPECT_EQ(p.getters[2](), 20);
}

}  // namespace
}  // namespace tvsim
