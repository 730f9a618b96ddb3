// URDF import: what lands in the MultibodySpec, the warnings with their lines, package://
// resolution, and scenes that hold a URDF. (The dynamics are checked against MuJoCo in
// mujoco_reference_test.cc.)
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "tvsim/error.h"
#include "engine/import/import.h"
#include "engine/scene/load.h"

namespace tvsim {
namespace {

namespace fs = std::filesystem;
const std::string kModels = std::string(TVSIM_TEST_DIR) + "/import/models";

ModelImportResult import_file(const std::string& path, std::optional<bool> fixed = std::nullopt) {
  ModelImportRequest rq;
  rq.file = path;
  rq.format = "urdf";
  rq.name = "m";
  rq.fixed_base = fixed;
  return import_urdf(rq);
}

const LinkSpec& link(const MultibodySpec& mb, const std::string& name) {
  const int i = mb.link_index(name);
  EXPECT_GE(i, 0) << name;
  return mb.links.at(size_t(std::max(i, 0)));
}

TEST(UrdfImport, ArmTreeJointsLimitsAndMaterials) {
  const ModelImportResult r = import_file(kModels + "/arm.urdf");
  const MultibodySpec& mb = r.body;
  // The massless "world" root with a fixed joint is the world: the pedestal is the base.
  EXPECT_TRUE(mb.fixed_base);
  ASSERT_EQ(r.record.base_links.size(), 1u);
  EXPECT_EQ(r.record.base_links[0], "pedestal");
  EXPECT_NEAR(mb.base_pose.p.x(), 0.1, 1e-15);
  EXPECT_NEAR(mb.base_pose.p.z(), 0.5, 1e-15);
  EXPECT_DOUBLE_EQ(mb.base_inertial.mass, 4.0);
  ASSERT_EQ(mb.links.size(), 5u);
  EXPECT_EQ(mb.links[0].name, "upper");
  EXPECT_EQ(mb.links[0].parent, -1);
  const JointSpec& yaw = link(mb, "upper").joint;
  EXPECT_EQ(yaw.type, JointType::Revolute);
  EXPECT_FALSE(yaw.limited);  // continuous
  EXPECT_DOUBLE_EQ(yaw.effort_limit, 80.0);
  EXPECT_DOUBLE_EQ(yaw.velocity_limit, 3.0);
  EXPECT_DOUBLE_EQ(yaw.viscous, 0.2);
  EXPECT_NEAR(yaw.axis.norm(), 1.0, 1e-15);
  EXPECT_NEAR(yaw.axis.y() / yaw.axis.x(), -2.0, 1e-12);
  const JointSpec& pitch = link(mb, "fore").joint;
  EXPECT_TRUE(pitch.limited);
  EXPECT_DOUBLE_EQ(pitch.lower, -2.5);
  EXPECT_DOUBLE_EQ(pitch.upper, 2.5);
  EXPECT_EQ(link(mb, "ram").joint.type, JointType::Prismatic);
  EXPECT_DOUBLE_EQ(link(mb, "ram").joint.viscous, 1.5);
  EXPECT_EQ(link(mb, "tool").joint.type, JointType::Fixed);
  EXPECT_EQ(link(mb, "tool").parent, mb.link_index("hand"));
  // A rotated inertial keeps its principal moments (the eigenvalues of the file's tensor).
  const InertialSpec& in = link(mb, "upper").inertial;
  Mat3 file_I;
  file_I << 0.031, 0.0021, -0.0013, 0.0021, 0.027, 0.0017, -0.0013, 0.0017, 0.009;
  Eigen::SelfAdjointEigenSolver<Mat3> a(file_I), b(in.inertia);
  EXPECT_LT((a.eigenvalues() - b.eigenvalues()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_GT(std::fabs(in.inertia(0, 1) - 0.0021), 1e-3);  // it was rotated
  EXPECT_NEAR(in.com.z(), 0.15, 1e-15);
  // Materials by name.
  ASSERT_EQ(link(mb, "upper").visuals.size(), 1u);
  EXPECT_TRUE(link(mb, "upper").visuals[0].rgba_set);
  EXPECT_NEAR(link(mb, "upper").visuals[0].rgba[0], 0.95, 1e-6);
  EXPECT_EQ(link(mb, "upper").visuals[0].kind, GeometrySpec::Kind::Box);
  EXPECT_EQ(link(mb, "hand").visuals[0].kind, GeometrySpec::Kind::Sphere);
  // Lines: the joint's, the link's.
  EXPECT_EQ(yaw.loc.file, kModels + "/arm.urdf");
  EXPECT_GT(yaw.loc.line, 1);
  EXPECT_TRUE(r.record.warnings.empty()) << format_warning(r.record.warnings.front());
}

// Every <!--warn:CODE--> marker in warnings.urdf has a warning of that code on its line,
// and there is no other warning.
TEST(UrdfImport, EveryUnrepresentedElementIsReportedOnItsLine) {
  const std::string path = kModels + "/warnings.urdf";
  std::multiset<std::pair<int, std::string>> want, got;
  std::ifstream in(path);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n)
    for (size_t p = line.find("<!--warn:"); p != std::string::npos; p = line.find("<!--warn:", p + 1))
      want.insert({n, line.substr(p + 9, line.find("-->", p) - p - 9)});
  const ModelImportResult r = import_file(path);
  for (const auto& w : r.record.warnings) {
    EXPECT_EQ(w.loc.file, path);
    got.insert({w.loc.line, w.code});
  }
  EXPECT_EQ(want, got);
  std::string all;
  for (const auto& w : r.record.warnings) all += format_warning(w) + "\n";
  EXPECT_NE(all.find(path + ":30: warning: <link>: [name] link 'finger/tip' is called 'finger_tip'"), std::string::npos) << all;
}

TEST(UrdfImport, CollisionsWhenAsked) {
  ModelImportRequest rq;
  rq.file = kModels + "/warnings.urdf";
  rq.format = "urdf";
  rq.name = "m";
  rq.collisions = true;
  const ModelImportResult r = import_urdf(rq);
  ASSERT_EQ(r.body.base_collisions.size(), 1u);
  EXPECT_EQ(r.body.base_collisions[0].kind, GeometrySpec::Kind::Box);
  for (const auto& w : r.record.warnings) EXPECT_NE(w.code, "collision");
}

TEST(UrdfImport, PackageUrisResolveThroughThePackagePath) {
  const fs::path root = fs::path(testing::TempDir()) / "tvsim_pkg_path";
  fs::create_directories(root / "ws" / "src" / "my_robot" / "meshes");
  std::ofstream(root / "ws" / "src" / "my_robot" / "package.xml") << "<package><name>my_robot</name></package>\n";
  std::ofstream(root / "ws" / "src" / "my_robot" / "meshes" / "part.obj")
      << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  const fs::path urdf = root / "robot.urdf";
  std::ofstream(urdf) << "<robot name=\"r\">\n  <link name=\"a\">\n    <visual>\n      <geometry>\n"
                         "        <mesh filename=\"package://my_robot/meshes/part.obj\" scale=\"2 2 2\"/>\n"
                         "      </geometry>\n    </visual>\n  </link>\n</robot>\n";
  ModelImportRequest rq;
  rq.file = urdf.string();
  rq.format = "urdf";
  rq.name = "r";
  rq.package_path = {(root / "ws").string()};
  const ModelImportResult r = import_urdf(rq);
  ASSERT_EQ(r.body.base_visuals.size(), 1u);
  EXPECT_EQ(r.body.base_visuals[0].mesh, fs::canonical(root / "ws/src/my_robot/meshes/part.obj").string());
  EXPECT_DOUBLE_EQ(r.body.base_visuals[0].scale.x(), 2.0);
  // the mesh is one of the files the import read (hashed into the manifest)
  EXPECT_EQ(r.record.files.size(), 2u);
  // without the package path: an error at the mesh's line
  rq.package_path.clear();
  try {
    import_urdf(rq);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(urdf.string() + ":5: error: <mesh>: ", 0), 0u) << e.what();
  }
}

TEST(UrdfImport, SceneHoldsAUrdfAsAMultibody) {
  const std::string scene = kModels + "/../arm_scene.xml";
  LoadOptions opt;
  opt.import_model = import_model;
  const SceneSpec s = parse_scene_string(
      "<tvsim>\n"
      "  <physics dt=\"0.001\" duration=\"0.1\"/>\n"
      "  <multibody name=\"arm\" urdf=\"models/arm.urdf\" pos=\"1 2 0\"/>\n"
      "</tvsim>\n", scene, opt);
  ASSERT_EQ(s.bodies.size(), 1u);
  EXPECT_EQ(s.bodies[0].name, "arm");
  EXPECT_EQ(s.bodies[0].links.size(), 5u);
  // placed: the scene's pose composed with the model's own base pose
  EXPECT_NEAR(s.bodies[0].base_pose.p.x(), 1.1, 1e-12);
  EXPECT_NEAR(s.bodies[0].base_pose.p.y(), 1.8, 1e-12);
  ASSERT_EQ(s.imports.size(), 1u);
  EXPECT_EQ(s.imports[0].format, "urdf");
  EXPECT_EQ(s.files.size(), 2u);  // the scene and the URDF, both hashed
  EXPECT_EQ(s.file_hashes.size(), 2u);
  // without an importer the scene is refused at the attribute's line
  try {
    parse_scene_string("<tvsim>\n  <multibody name=\"arm\" urdf=\"models/arm.urdf\"/>\n</tvsim>\n", scene);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(scene + ":2: error: <multibody>: ", 0), 0u) << e.what();
  }
}

TEST(UrdfImport, FormatSniffing) {
  EXPECT_EQ(model_format(kModels + "/arm.urdf"), "urdf");
  EXPECT_EQ(model_format(std::string(TVSIM_SOURCE_DIR) + "/scenes/twolink_experiment.xml"), "");
  EXPECT_EQ(model_format("/nonexistent/file.urdf"), "");
}

}  // namespace
}  // namespace tvsim
