// MJCF import through MuJoCo's compiler: the tree (joints at their anchors, several joints
// in one body), defaults and includes, and warnings that name the right lines. (The
// dynamics are checked against MuJoCo in mujoco_reference_test.cc.)
#ifdef TVSIM_HAVE_MUJOCO
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tvsim/error.h"
#include "engine/import/import.h"

namespace tvsim {
namespace {

namespace fs = std::filesystem;
const std::string kSamples = "/usr/share/mujoco/model";

ModelImportResult import_file(const std::string& path, const std::string& root = "") {
  ModelImportRequest rq;
  rq.file = path;
  rq.format = "mjcf";
  rq.name = "m";
  rq.root = root;
  return import_mjcf(rq);
}

std::vector<std::string> lines_of(const std::string& path) {
  std::vector<std::string> out{""};
  std::ifstream in(path);
  std::string l;
  while (std::getline(in, l)) out.push_back(l);
  return out;
}

// Each warning's line holds the element it names (the text pass agrees with MuJoCo's order).
void expect_warnings_on_their_elements(const ImportSpec& rec) {
  std::map<std::string, std::vector<std::string>> files;
  for (const auto& w : rec.warnings) {
    ASSERT_TRUE(w.loc.known()) << format_warning(w);
    auto& text = files[w.loc.file];
    if (text.empty()) text = lines_of(w.loc.file);
    ASSERT_LT(size_t(w.loc.line), text.size()) << format_warning(w);
    const std::string& line = text[size_t(w.loc.line)];
    const bool ok = line.find("<" + w.element) != std::string::npos;
    EXPECT_TRUE(ok) << format_warning(w) << "\n  line: " << line;
  }
}

int count(const ImportSpec& rec, const std::string& code) {
  int n = 0;
  for (const auto& w : rec.warnings) n += w.code == code;
  return n;
}

TEST(MjcfImport, HumanoidTree) {
  const ModelImportResult r = import_file(kSamples + "/humanoid/humanoid.xml");
  const MultibodySpec& mb = r.body;
  EXPECT_FALSE(mb.fixed_base);  // freejoint
  EXPECT_NEAR(mb.base_pose.p.z(), 1.5, 1e-12);
  int hinges = 0;
  for (const auto& l : mb.links) hinges += l.joint.type == JointType::Revolute;
  EXPECT_EQ(hinges, 21);  // 27 dof = 6 + 21
  // lower_waist has two joints at (0 0 .065): an intermediate massless link, then the body.
  const int lw = mb.link_index("lower_waist");
  ASSERT_GE(lw, 0);
  const LinkSpec& body = mb.links[size_t(lw)];
  EXPECT_EQ(body.joint.name, "abdomen_y");
  ASSERT_GE(body.parent, 0);
  const LinkSpec& mid = mb.links[size_t(body.parent)];
  EXPECT_EQ(mid.joint.name, "abdomen_z");
  EXPECT_EQ(mid.inertial.mass, 0.0);
  EXPECT_GT(body.inertial.mass, 0.0);
  // the first joint's link sits at the anchor: body pos (-.01 0 -.26) + joint pos (0 0 .065)
  EXPECT_NEAR(mid.joint.origin.p.x(), -0.01, 1e-12);
  EXPECT_NEAR(mid.joint.origin.p.z(), -0.26 + 0.065, 1e-12);
  // defaults and classes (MuJoCo's compiler): big_stiff_joint on abdomen_z, degrees -> rad
  EXPECT_DOUBLE_EQ(mid.joint.stiffness, 20.0);
  EXPECT_DOUBLE_EQ(mid.joint.viscous, 5.0);
  EXPECT_DOUBLE_EQ(mid.joint.armature, 0.01);
  EXPECT_TRUE(mid.joint.limited);
  EXPECT_NEAR(mid.joint.lower, -45.0 * M_PI / 180.0, 1e-12);
  // head has no joint: welded to the torso
  EXPECT_EQ(mb.links[size_t(mb.link_index("head"))].joint.type, JointType::Fixed);
  // geoms as visuals: capsules from fromto
  const LinkSpec& shin = mb.links[size_t(mb.link_index("right_shin"))];
  ASSERT_EQ(shin.visuals.size(), 1u);
  EXPECT_EQ(shin.visuals[0].kind, GeometrySpec::Kind::Capsule);
  EXPECT_NEAR(shin.visuals[0].radius, 0.049, 1e-12);
  EXPECT_NEAR(shin.visuals[0].length, 0.3, 1e-12);
  // motor actuators: the joints' torque inputs, limits from gear x ctrlrange
  EXPECT_EQ(count(r.record, "motor"), 21);
  EXPECT_GT(mb.links[size_t(mb.link_index("right_shin"))].joint.effort_limit, 0.0);
  EXPECT_EQ(count(r.record, "camera"), 3);
  EXPECT_EQ(count(r.record, "light"), 2);
  EXPECT_EQ(count(r.record, "world-geom"), 1);
  EXPECT_EQ(count(r.record, "collision"), 1);
  ASSERT_TRUE(r.physics);
  EXPECT_DOUBLE_EQ(r.physics->dt, 0.005);
  expect_warnings_on_their_elements(r.record);
}

TEST(MjcfImport, TendonArmWarnings) {
  const ModelImportResult r = import_file(kSamples + "/tendon_arm/arm26.xml");
  EXPECT_TRUE(r.body.fixed_base);
  EXPECT_EQ(r.record.base_links.front(), "world");
  EXPECT_EQ(count(r.record, "tendon"), 6);
  EXPECT_EQ(count(r.record, "actuator"), 6);  // muscles
  EXPECT_GT(count(r.record, "site"), 0);
  expect_warnings_on_their_elements(r.record);
}

TEST(MjcfImport, IncludedFilesAndTheirLines) {
  const fs::path dir = fs::path(testing::TempDir()) / "tvsim_mjcf_include";
  fs::create_directories(dir);
  std::ofstream(dir / "main.xml") << "<mujoco>\n  <default>\n    <joint damping=\"0.7\"/>\n  </default>\n"
                                     "  <worldbody>\n    <include file=\"part.xml\"/>\n  </worldbody>\n"
                                     "  <sensor>\n    <jointpos joint=\"j\"/>\n  </sensor>\n</mujoco>\n";
  std::ofstream(dir / "part.xml") << "<mujoco>\n  <body name=\"b\" pos=\"0 0 1\">\n    <joint name=\"j\" type=\"slide\" "
                                     "axis=\"0 0 1\" ref=\"0.2\"/>\n    <geom type=\"box\" size=\".1 .2 .3\" "
                                     "density=\"500\"/>\n    <site name=\"s\"/>\n  </body>\n</mujoco>\n";
  const ModelImportResult r = import_file((dir / "main.xml").string());
  ASSERT_EQ(r.body.links.size(), 1u);
  const JointSpec& j = r.body.links[0].joint;
  EXPECT_EQ(j.type, JointType::Prismatic);
  EXPECT_DOUBLE_EQ(j.viscous, 0.7);  // from <default>
  // the mass MuJoCo derives from the geom: density x volume
  EXPECT_NEAR(r.body.links[0].inertial.mass, 500.0 * 0.2 * 0.4 * 0.6, 1e-9);
  EXPECT_EQ(r.record.files.size(), 2u);
  std::map<std::string, SourceLoc> at;
  for (const auto& w : r.record.warnings) at[w.code] = w.loc;
  ASSERT_TRUE(at.count("site"));
  EXPECT_EQ(at["site"].file, (dir / "part.xml").string());
  EXPECT_EQ(at["site"].line, 5);
  ASSERT_TRUE(at.count("ref"));
  EXPECT_EQ(at["ref"].line, 3);
  ASSERT_TRUE(at.count("sensor"));
  EXPECT_EQ(at["sensor"].file, (dir / "main.xml").string());
  EXPECT_EQ(at["sensor"].line, 9);
}

TEST(MjcfImport, SeveralTreesNeedARoot) {
  const fs::path dir = fs::path(testing::TempDir()) / "tvsim_mjcf_trees";
  fs::create_directories(dir);
  std::ofstream(dir / "two.xml") << "<mujoco>\n  <worldbody>\n    <body name=\"a\"><joint/><geom size=\".1\"/></body>\n"
                                    "    <body name=\"b\"><freejoint/><geom size=\".1\"/></body>\n  </worldbody>\n</mujoco>\n";
  EXPECT_THROW(import_file((dir / "two.xml").string()), InputError);
  EXPECT_FALSE(import_file((dir / "two.xml").string(), "b").body.fixed_base);
  ModelImportRequest rq;
  rq.file = (dir / "two.xml").string();
  rq.format = "mjcf";
  EXPECT_EQ(mjcf_trees(rq), (std::vector<std::string>{"a", "b"}));
}

}  // namespace
}  // namespace tvsim
#endif  // TVSIM_HAVE_MUJOCO
