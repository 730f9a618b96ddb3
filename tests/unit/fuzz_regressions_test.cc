// Inputs the fuzzers (tests/fuzz) found crashing or hanging, fed to the same code again:
// each must now parse (and run) or fail with an InputError naming a file and line. Files
// in tests/fuzz/regressions/ named scene-* go to the scene reader, sweep-* to the sweep
// reader, world-* through a simulation of a few steps as fuzz_world runs them
// (scripts/fuzz.sh names its artifacts this way).
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "engine/campaign/sweep.h"
#include "tvsim/error.h"
#include "engine/scene/load.h"
#include "tests/fuzz/world_input.h"
#include "tests/read_file.h"

namespace fs = std::filesystem;
using namespace tvsim;

namespace {

using tvsim::testing::read_file;

// "" when the input parsed or was rejected with an InputError; else what went wrong.
std::string feed_scene(const std::string& text) {
  LoadOptions opt;
  opt.allowed_roots.push_back("/nonexistent-tvsim-fuzz-root");
  try {
    SceneSpec s = parse_scene_string(text, "/nonexistent-tvsim-fuzz-root/fuzz.xml", opt);
    (void)scene_hash(s);
  } catch (const InputError& e) {
    if (!e.where().known()) return std::string("an InputError without file:line: ") + e.what();
  } catch (const std::exception& e) {
    return std::string("not an InputError: ") + e.what();
  }
  return "";
}

// As fuzz_world runs it (tests/fuzz/world_input.h); a failed run (RunError) is a result.
std::string feed_world(const std::string& text) {
  try {
    fuzzing::run_world_input(text);
  } catch (const InputError& e) {
    if (!e.where().known()) return std::string("an InputError without file:line: ") + e.what();
  } catch (const RunError&) {
  } catch (const std::exception& e) {
    return std::string("not an InputError: ") + e.what();
  }
  return "";
}

std::string feed_sweep(const std::string& text) {
  try {
    SweepSpec s = parse_sweep_string(text, "/nonexistent-tvsim-fuzz-root/sweep.xml");
    const long n = case_count(s);
    for (long i : {0L, n / 2, n - 1})
      if (i >= 0 && i < n) (void)expand_case(s, i);
  } catch (const InputError& e) {
    if (!e.where().known()) return std::string("an InputError without file:line: ") + e.what();
  } catch (const std::exception& e) {
    return std::string("not an InputError: ") + e.what();
  }
  return "";
}

TEST(FuzzRegressions, EveryStoredInputParsesOrFailsWithFileLine) {
  const fs::path dir = fs::path(TVSIM_TEST_DIR) / "fuzz" / "regressions";
  // The folder must be there and hold inputs: a test over a folder that does not exist
  // checks nothing (it did, until the folder was made).
  ASSERT_TRUE(fs::is_directory(dir)) << dir;
  int n = 0;
  {
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      const std::string text = read_file(e.path());
      if (name.rfind("scene-", 0) == 0) {
        EXPECT_EQ(feed_scene(text), "") << name;
        ++n;
      } else if (name.rfind("world-", 0) == 0) {
        EXPECT_EQ(feed_world(text), "") << name;
        ++n;
      } else if (name.rfind("sweep-", 0) == 0) {
        EXPECT_EQ(feed_sweep(text), "") << name;
        ++n;
      } else {
        ADD_FAILURE() << name << ": regression inputs are named scene-*, sweep-* or world-*";
      }
    }
  }
  EXPECT_GE(n, 10) << "the stored regression inputs";
  RecordProperty("inputs", n);
}

// The fuzzers' seed corpus itself must go through without surprises (the world fuzzer's
// corpus is made of scenes too).
TEST(FuzzRegressions, TheSeedCorpusParsesOrFailsWithFileLine) {
  const fs::path root = fs::path(TVSIM_TEST_DIR) / "fuzz" / "corpus";
  int n = 0;
  for (const char* t : {"scene", "sweep", "world"})
    for (const auto& e : fs::directory_iterator(root / t)) {
      const std::string text = read_file(e.path());
      EXPECT_EQ(std::string(t) == "sweep" ? feed_sweep(text) : feed_scene(text), "") << e.path();
      ++n;
    }
  EXPECT_GE(n, 20);
}

}  // namespace
