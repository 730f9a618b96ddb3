// `tvsim describe` and `tvsim list` as a user runs them: every controller type, analytic
// model and scene element a shipped scene uses (scenes/*.xml) is documented, with every
// parameter's meaning and every channel's meaning, and `describe NAME --markdown` prints
// NAME's section only.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>

#include "engine/scene/load.h"
#include "engine/spec/spec.h"
#include "tests/e2e/cli_helpers.h"

namespace tvsim {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using tvsim::testing::lines;
using tvsim::testing::run_tvsim;

void collect(const ElementSpec& e, std::set<std::string>& out) {
  out.insert(e.kind);
  for (const auto& c : e.children) collect(c, out);
}

// Every type name a shipped scene uses: controller types, the analytic model, element kinds.
std::set<std::string> kinds_in_shipped_scenes() {
  std::set<std::string> out;
  for (const auto& f : std::filesystem::directory_iterator(std::string(TVSIM_SOURCE_DIR) + "/scenes")) {
    if (f.path().extension() != ".xml") continue;
    const SceneSpec s = load_scene(f.path().string(), LoadOptions{});
    for (const auto& c : s.controllers) out.insert(c.type);
    if (s.analytic) out.insert(s.analytic->model);
    for (const auto& e : s.elements) collect(e, out);
  }
  return out;
}

// The cells of a markdown table row "| a | b |" (no escaped '|' handling needed: cells
// escape theirs as "\|", which is kept inside a cell).
std::vector<std::string> cells(const std::string& row) {
  std::vector<std::string> out;
  std::string cur;
  for (size_t i = 1; i < row.size(); ++i) {
    if (row[i] == '|' && row[i - 1] != '\\') {
      while (!cur.empty() && cur.front() == ' ') cur.erase(cur.begin());
      while (!cur.empty() && cur.back() == ' ') cur.pop_back();
      out.push_back(cur);
      cur.clear();
    } else {
      cur += row[i];
    }
  }
  return out;
}

TEST(Describe, EveryKindAShippedSceneUsesHasItsParametersAndChannelsWithMeanings) {
  const std::set<std::string> kinds = kinds_in_shipped_scenes();
  ASSERT_GT(kinds.size(), 10u);
  for (const char* k : {"tank", "slosh", "sensor", "outflow", "joint_dynamics", "particles", "prescribed_motion"})
    EXPECT_TRUE(kinds.count(k)) << k << " is used by no shipped scene any more";
  for (const std::string& k : kinds) {
    SCOPED_TRACE(k);
    const auto r = run_tvsim("describe " + k + " --markdown", "describe_" + k);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // NAME's section only.
    EXPECT_EQ(r.out.rfind("### `" + k + "`\n", 0), 0u) << r.out;
    EXPECT_EQ(r.out.find("\n### "), std::string::npos) << r.out;
    EXPECT_THAT(r.out, Not(HasSubstr("not declared")));
    EXPECT_THAT(r.out, Not(HasSubstr("see scenes/README.md")));
    int params = 0, channels = 0;
    std::string header;
    for (const auto& line : lines(r.out)) {
      if (line.rfind("| parameter |", 0) == 0 || line.rfind("| channel |", 0) == 0) {
        header = line;
        continue;
      }
      if (line.rfind("|---", 0) == 0) continue;
      if (line.rfind("| ", 0) != 0) {
        header.clear();
        continue;
      }
      const auto c = cells(line);
      const bool param = header.rfind("| parameter |", 0) == 0;
      ASSERT_EQ(c.size(), param ? 5u : 4u) << line;
      EXPECT_FALSE(c[0].empty()) << line;
      EXPECT_GT(c.back().size(), 3u) << "no meaning: " << line;
      (param ? params : channels)++;
    }
    EXPECT_TRUE(params > 0 || r.out.find("No parameters.") != std::string::npos) << r.out;
    if (k == "tank" || k == "sensor" || k == "outflow" || k == "joint_dynamics" || k == "particles") {
      EXPECT_GT(channels, 0) << r.out;
    }
  }
}

TEST(Describe, ListNamesEveryElementKindAndDescribeAcceptsEach) {
  const auto list = run_tvsim("list", "list");
  ASSERT_EQ(list.exit_code, 0) << list.err;
  for (const char* k : {"particles", "slosh", "tank", "sensor", "outflow", "joint_dynamics", "prescribed_motion"}) {
    EXPECT_THAT(list.out, HasSubstr("  " + std::string(k) + " ")) << list.out;
    const auto r = run_tvsim(std::string("describe ") + k, std::string("text_") + k);
    EXPECT_EQ(r.exit_code, 0) << k << ": " << r.err;
    EXPECT_THAT(r.out, HasSubstr("element " + std::string(k) + ": "));
  }
  // The kinds the reader used to accept and the world refused.
  EXPECT_THAT(list.out, Not(HasSubstr("\n  payload ")));
  EXPECT_THAT(list.out, Not(HasSubstr("\n  container ")));
}

TEST(Describe, UnknownNameIsAnErrorThatListsTheKnownOnes) {
  const auto r = run_tvsim("describe payload", "payload");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("no controller, analytic model or scene element named 'payload'"));
  EXPECT_THAT(r.err, HasSubstr("particles"));
}

}  // namespace
}  // namespace tvsim
