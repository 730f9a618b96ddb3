// The reader on garbage: every input either loads or throws InputError (never another
// exception, never a crash). The fuzzer (tests/fuzz) explores this further.
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tvsim/error.h"
#include "engine/scene/load.h"
#include "engine/core/sha256.h"
#include "tests/read_file.h"

namespace tvsim {
namespace {

const std::string kScenes = std::string(TVSIM_TEST_DIR) + "/fixtures/scenes";

using tvsim::testing::read_file;

// Loads or throws InputError; anything else fails the test.
void survives(const std::string& xml) {
  try {
    parse_scene_string(xml, kScenes + "/garbled.xml");
  } catch (const InputError& e) {
    std::string msg = e.what();
    EXPECT_NE(msg.find("error: "), std::string::npos) << msg;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an InputError: " << e.what() << "\ninput:\n" << xml;
  }
}

TEST(SceneRobustness, EveryTruncationOfAFullScene) {
  std::string full = read_file(kScenes + "/full.xml");
  ASSERT_FALSE(full.empty());
  for (size_t n = 0; n < full.size(); n += 7) survives(full.substr(0, n));
}

TEST(SceneRobustness, GarbledInputs) {
  const std::vector<std::string> inputs{
      "",
      " ",
      "<",
      "<tvsim",
      "<tvsim>",
      "</tvsim>",
      "<tvsim/>",
      "<tvsim/><tvsim/>",
      "text<tvsim/>",
      "<?xml version=\"1.0\"?><!DOCTYPE x><tvsim/>",
      std::string("<tvsim>\0</tvsim>", 16),
      "<tvsim><param name=\"a\" value=\"${a}\"/></tvsim>",
      "<tvsim><param name=\"a\" value=\"${\"/></tvsim>",
      "<tvsim><param name=\"\" value=\"\"/></tvsim>",
      "<tvsim><physics dt=\"\"/></tvsim>",
      "<tvsim><physics dt=\"1e-400\"/></tvsim>",
      "<tvsim><physics dt=\"0x10\"/></tvsim>",
      "<tvsim><physics seed=\"-1\"/></tvsim>",
      "<tvsim><physics seed=\"99999999999999999999999\"/></tvsim>",
      "<tvsim><physics gravity=\",0 0 0\"/></tvsim>",
      "<tvsim><physics gravity=\"0,,0 0\"/></tvsim>",
      "<tvsim><include/></tvsim>",
      "<tvsim><include file=\"\"/></tvsim>",
      "<tvsim><include file=\"/\"/></tvsim>",
      "<tvsim><include file=\"garbled.xml\"/></tvsim>",
      "<tvsim><multibody/></tvsim>",
      "<tvsim><multibody name=\"a\"><link/></multibody></tvsim>",
      "<tvsim><multibody name=\"a\"><link name=\"l\"><joint/></link></multibody></tvsim>",
      "<tvsim><multibody name=\"a\"><link name=\"l\" parent=\"l\"><joint type=\"fixed\"/>"
      "<inertial mass=\"1\" diag=\"1 1 1\"/></link></multibody></tvsim>",
      "<tvsim><load type=\"force\"><table/></load></tvsim>",
      "<tvsim><load type=\"force\"><constant value=\"1 2 3\"/></load></tvsim>",
      "<tvsim><camera mode=\"look_at\"/></tvsim>",
      "<tvsim><camera width=\"1e300\"/></tvsim>",
      "<tvsim><controller name=\"c\" type=\"pd\" period=\"1e300\"/></tvsim>",
      "<tvsim><physics dt=\"1e-300\"/><controller name=\"c\" type=\"pd\" period=\"1e300\"/></tvsim>",
      "<tvsim><tank><tank><tank><tank><tank><tank><tank><tank><tank><tank><tank><tank><tank>"
      "<tank><tank><tank><tank><tank><tank></tank></tank></tank></tank></tank></tank></tank>"
      "</tank></tank></tank></tank></tank></tank></tank></tank></tank></tank></tank></tank></tvsim>",
      "<tvsim><analytic/><analytic model=\"x\"/></tvsim>",
      "<tvsim><inertial mass=\"1\" inertia=\"1e308 0 0 1e308 0 1e308\"/></tvsim>",
      "<tvsim><multibody name=\"a\"><link name=\"l\"><joint type=\"revolute\"/>"
      "<inertial mass=\"1\" inertia=\"1e308 1e308 1e308 1e308 1e308 1e308\"/></link></multibody></tvsim>",
      "<tvsim title=\"&#0;\"/>",
      "<tvsim title=\"&bogus;\"/>",
      "<tvsim><![CDATA[x]]></tvsim>",
  };
  for (const auto& in : inputs) survives(in);
}

TEST(SceneRobustness, ByteFlipsOfAFullScene) {
  std::string full = read_file(kScenes + "/full.xml");
  const char replacements[] = {'<', '>', '"', '$', '{', '}', '/', ' ', 'x', '\0', '9', '-'};
  std::uint64_t state = 12345;  // a fixed LCG: the same inputs every run
  for (int i = 0; i < 300; ++i) {
    std::string s = full;
    for (int k = 0; k < 3; ++k) {
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      size_t pos = size_t(state >> 33) % s.size();
      s[pos] = replacements[(state >> 20) % sizeof(replacements)];
    }
    survives(s);
  }
}

// A chain of n revolute links, each 0.1 m below the last.
std::string chain_scene(int n) {
  std::string xml = "<tvsim>\n<physics dt=\"0.001\" duration=\"0.002\"/>\n<multibody name=\"chain\">\n";
  for (int i = 0; i < n; ++i)
    xml += "<link name=\"l" + std::to_string(i) + "\" parent=\"" + (i == 0 ? std::string("base") : "l" + std::to_string(i - 1)) +
           "\"><joint name=\"j" + std::to_string(i) + "\" type=\"revolute\" axis=\"0 1 0\" pos=\"0 0 -0.1\"/><inertial mass=\"1\" diag=\"1e-3 1e-3 1e-3\"/></link>\n";
  return xml + "</multibody>\n</tvsim>\n";
}

// Bullet's multibody allocates 8 n^2 bytes for n joint degrees of freedom when it is
// built (a 10,000-link chain took 920 MB for two steps): the reader refuses more than
// kMaxJointDofs, at the multibody's line, saying what it would cost, and takes the limit.
TEST(SceneRobustness, AChainTooLongForBulletsDenseScratchIsRefusedAtItsLine) {
  try {
    parse_scene_string(chain_scene(10000), "chain.xml");
    ADD_FAILURE() << "a 10,000-link chain was accepted";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("chain.xml:3: error: <multibody>:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("10000 joint degrees of freedom"), std::string::npos) << msg;
    EXPECT_NE(msg.find("(800 MB)"), std::string::npos) << msg;  // 8 bytes x 10^8
  }
  EXPECT_EQ(parse_scene_string(chain_scene(int(kMaxJointDofs)), "chain.xml").bodies.at(0).links.size(),
            std::size_t(kMaxJointDofs));
}

TEST(Sha256, StandardTestVectors) {
  // FIPS 180-2 appendix B examples
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256_hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

}  // namespace
}  // namespace tvsim
