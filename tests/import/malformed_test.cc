// Malformed URDF and MJCF files (tests/import/malformed): each import must fail with an
// InputError "file:line: error: <element>: ..." naming the line marked <!--here--> in the
// file, and the command line must exit 2 with that message (run and check alike).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "tvsim/error.h"
#include "engine/import/import.h"

namespace tvsim {
namespace {

const std::string kDir = std::string(TVSIM_TEST_DIR) + "/import/malformed";

struct Malformed {
  const char* file;
  const char* element;
  const char* phrase;
};

std::ostream& operator<<(std::ostream& os, const Malformed& m) { return os << m.file; }

int marked_line(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n)
    if (line.find("<!--here-->") != std::string::npos) return n;
  return -1;
}

const Malformed kCases[] = {
    {"xml_syntax.urdf", "xml", "malformed XML"},
    {"wrong_root.urdf", "robots", "must be <robot>"},
    {"planar_joint.urdf", "joint", "planar joints are not supported"},
    {"missing_limit.urdf", "joint", "needs <limit"},
    {"unknown_link.urdf", "child", "no link named 'c'"},
    {"two_roots.urdf", "link", "second root"},
    {"bad_number.urdf", "origin", "attribute 'xyz'"},
    {"inertia_triangle.urdf", "inertial", "triangle inequality"},
    {"missing_mesh.urdf", "mesh", "does not exist"},
    {"package_not_found.urdf", "mesh", "no package path"},
    {"floating_inside.urdf", "joint", "floating joint must join the root link"},
    {"massless_moving.urdf", "joint", "neither it nor the links beyond it have mass"},
    {"duplicate_link.urdf", "link", "a second link named 'a'"},
    {"lower_above_upper.urdf", "limit", "below lower"},
    {"zero_axis.urdf", "axis", "zero length"},
    {"unknown_geometry.urdf", "capsule", "unknown geometry"},
    {"unknown_joint_type.urdf", "joint", "unknown joint type 'hinge'"},
    {"cycle_off_root.urdf", "joint", "links 'a' -> 'b' -> 'a' form a loop apart from the root link 'r'"},
    {"huge_mass.urdf", "inertial", "composite mass of 'm' is not finite"},
#ifdef TVSIM_HAVE_MUJOCO
    {"mjcf_unknown_attribute.xml", "joint", "MuJoCo"},
    {"mjcf_xml_syntax.xml", "xml", "malformed XML"},
    {"mjcf_free_inside.xml", "body", "free joint can only be used on top level"},
    {"mjcf_missing_include.xml", "include", "does not exist"},
    {"mjcf_include_self.xml", "include", "include cycle"},
    {"mjcf_nan_pos.xml", "geom", "attribute 'pos': 'nan' is not a finite number"},
    {"mjcf_overflow_mass.xml", "inertial", "attribute 'mass': '1e999' is not a finite number"},
#endif
};

class MalformedModel : public ::testing::TestWithParam<Malformed> {};

TEST_P(MalformedModel, FailsWithFileLineAndElement) {
  const Malformed& c = GetParam();
  const std::string path = kDir + "/" + c.file;
  const int line = marked_line(path);
  ASSERT_GT(line, 0) << "no <!--here--> in " << path;
  ModelImportRequest rq;
  rq.file = path;
  rq.format = model_format(path).empty() ? (std::string(c.file).find(".xml") != std::string::npos ? "mjcf" : "urdf")
                                         : model_format(path);
  rq.name = "m";
  try {
    import_model(rq);
    FAIL() << c.file << " was imported";
  } catch (const InputError& e) {
    const std::string want = path + ":" + std::to_string(line) + ": error: <" + c.element + ">: ";
    EXPECT_EQ(std::string(e.what()).rfind(want, 0), 0u) << "got: " << e.what() << "\nwanted: " << want;
    EXPECT_NE(std::string(e.what()).find(c.phrase), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(Import, MalformedModel, ::testing::ValuesIn(kCases),
                         [](const auto& info) {
                           std::string n = info.param.file;
                           for (char& ch : n) if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return n;
                         });

// Every fixture is in the table (a new one without a case would never be checked).
TEST(MalformedModel, EveryFixtureHasACase) {
  for (const auto& e : std::filesystem::directory_iterator(kDir)) {
    const std::string f = e.path().filename().string();
    bool found = false;
    for (const auto& c : kCases) found |= f == c.file;
#ifndef TVSIM_HAVE_MUJOCO
    if (f.rfind("mjcf_", 0) == 0) found = true;
#endif
    EXPECT_TRUE(found) << f;
  }
}

// The command line exits 2 with the same message, for run and for check.
TEST(MalformedModel, CommandLineExitsTwo) {
  const std::string path = kDir + "/planar_joint.urdf";
  for (const char* cmd : {"check", "run"}) {
    const std::string out = testing::TempDir() + "/malformed_run";
    const std::string sh = std::string(TVSIM_BINARY) + " " + cmd + " " + path +
                           (std::string(cmd) == "run" ? " --quiet --out " + out : std::string()) + " 2>&1";
    FILE* p = popen(sh.c_str(), "r");
    ASSERT_NE(p, nullptr);
    std::string text;
    char buf[512];
    while (fgets(buf, sizeof buf, p)) text += buf;
    const int rc = pclose(p);
    EXPECT_EQ(WEXITSTATUS(rc), 2) << cmd << ": " << text;
    EXPECT_NE(text.find(path + ":" + std::to_string(marked_line(path)) + ": error: <joint>: "), std::string::npos)
        << cmd << ": " << text;
  }
}

}  // namespace
}  // namespace tvsim
