// The scene reader on well-formed scenes: the values land where the format says
// (scenes/README.md), with their file and line.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include "tvsim/error.h"
#include "engine/scene/load.h"

namespace tvsim {
namespace {

namespace fs = std::filesystem;
const std::string kScenes = std::string(TVSIM_TEST_DIR) + "/fixtures/scenes";
constexpr double kExact = 1e-15;  // values are parsed, not computed: round-off only

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SceneLoad, MinimalPendulum) {
  SceneSpec s = load_scene(kScenes + "/minimal.xml");
  EXPECT_EQ(s.title, "Minimal pendulum");
  ASSERT_EQ(s.bodies.size(), 1u);
  const MultibodySpec& b = s.bodies[0];
  EXPECT_EQ(b.name, "pendulum");
  EXPECT_TRUE(b.fixed_base);
  EXPECT_NEAR(b.base_pose.p.z(), 1.0, kExact);
  ASSERT_EQ(b.links.size(), 1u);
  EXPECT_EQ(b.links[0].joint.type, JointType::Revolute);
  EXPECT_NEAR(b.links[0].joint.q0, 0.5, kExact);
  EXPECT_TRUE(b.links[0].joint.axis.isApprox(Vec3(0, 1, 0)));
  EXPECT_NEAR(s.physics.duration, 2.0, kExact);
  EXPECT_EQ(s.physics.integrator, Integrator::Rk4);
  EXPECT_EQ(s.physics.seed, 1u);
  ASSERT_EQ(s.files.size(), 1u);
  EXPECT_EQ(s.file_hashes.size(), 1u);
}

class FullScene : public ::testing::Test {
 protected:
  void SetUp() override {
    LoadOptions opt;
    opt.overrides = {{"kp", "50"}};
    opt.allowed_roots = {kScenes};
    s = load_scene(kScenes + "/full.xml", opt);
  }
  SceneSpec s;
};

TEST_F(FullScene, TitleDescriptionAndParameters) {
  EXPECT_EQ(s.title, "Every element once");
  EXPECT_EQ(s.description, "A scene that uses every element of the format, for the reader's tests.");
  ASSERT_EQ(s.params.count("kp"), 1u);
  EXPECT_EQ(s.params.at("kp").value, "50");  // --set kp=50 wins over value="100"
  EXPECT_TRUE(s.params.at("kp").overridden);
  EXPECT_EQ(s.params.at("kp").unit, "N m/rad");
  EXPECT_EQ(s.params.at("kp").loc.line, 5);
  EXPECT_FALSE(s.params.at("l1_mass").overridden);
  EXPECT_EQ(s.params.at("gains").value, "50 10");  // a parameter built from an earlier one
  // declared in the included file, with that file's name and line
  ASSERT_EQ(s.params.count("l2_mass"), 1u);
  EXPECT_EQ(s.params.at("l2_mass").loc.file, kScenes + "/part_arm.xml");
  EXPECT_EQ(s.params.at("l2_mass").loc.line, 3);
  ASSERT_EQ(s.files.size(), 2u);
  EXPECT_EQ(s.files[0], kScenes + "/full.xml");
  EXPECT_EQ(s.files[1], kScenes + "/part_arm.xml");
}

TEST_F(FullScene, Physics) {
  EXPECT_NEAR(s.physics.dt, 1e-3, kExact);
  EXPECT_NEAR(s.physics.duration, 5.0, kExact);
  EXPECT_TRUE(s.physics.gravity.isApprox(Vec3(0, 0, -1.62)));
  EXPECT_EQ(s.physics.seed, 42u);
  EXPECT_EQ(s.physics.integrator, Integrator::Dopri5);
  EXPECT_NEAR(s.physics.rtol, 1e-9, 1e-24);
  EXPECT_NEAR(s.physics.atol, 1e-11, 1e-26);
  EXPECT_NEAR(s.physics.max_coordinate_velocity, 500.0, kExact);
  EXPECT_EQ(s.physics.plant, PlantKind::Bullet);
  EXPECT_EQ(s.physics.loc.line, 9);
}

TEST_F(FullScene, IncludedArm) {
  const MultibodySpec* arm = s.body("arm");
  ASSERT_NE(arm, nullptr);
  EXPECT_EQ(arm->loc.file, kScenes + "/part_arm.xml");
  EXPECT_EQ(arm->loc.line, 4);
  // rpy = (0, 0, pi/2): the base's x axis points along world y
  EXPECT_TRUE((arm->base_pose.q * Vec3::UnitX()).isApprox(Vec3::UnitY(), 1e-15));
  ASSERT_EQ(arm->links.size(), 3u);
  const LinkSpec& l1 = arm->links[0];
  EXPECT_EQ(l1.parent, -1);
  EXPECT_NEAR(l1.inertial.mass, 2.0, kExact);  // ${l1_mass}, declared in full.xml before the include
  EXPECT_TRUE(l1.joint.axis.isApprox(Vec3(0, 0, 1)));  // "0 0 2", normalised
  EXPECT_TRUE(l1.joint.limited);
  EXPECT_NEAR(l1.joint.lower, -2.0, kExact);
  EXPECT_NEAR(l1.joint.upper, 2.0, kExact);
  EXPECT_NEAR(l1.joint.viscous, 0.1, kExact);
  EXPECT_NEAR(l1.joint.coulomb, 0.01, kExact);
  EXPECT_NEAR(l1.joint.q0, 0.3, kExact);
  EXPECT_NEAR(l1.joint.qd0, -0.2, kExact);
  EXPECT_TRUE(l1.joint.origin.p.isApprox(Vec3(0, 0, 0.05)));
  ASSERT_EQ(l1.visuals.size(), 1u);
  EXPECT_EQ(l1.visuals[0].kind, GeometrySpec::Kind::Cylinder);
  EXPECT_NEAR(l1.visuals[0].radius, 0.03, kExact);
  EXPECT_TRUE(l1.visuals[0].rgba_set);
  // quat (cos 45deg, 0, sin 45deg, 0): the cylinder's z axis along the link's x axis
  EXPECT_TRUE((l1.visuals[0].origin.q * Vec3::UnitZ()).isApprox(Vec3::UnitX(), 1e-12));
  ASSERT_EQ(l1.collisions.size(), 1u);
  EXPECT_EQ(l1.collisions[0].kind, GeometrySpec::Kind::Capsule);
  const LinkSpec& l2 = arm->links[1];
  EXPECT_EQ(l2.parent, 0);
  EXPECT_EQ(l2.joint.type, JointType::Prismatic);
  EXPECT_TRUE(l2.joint.axis.isApprox(Vec3(1, 0, 0)));  // comma-separated
  EXPECT_FALSE(l2.joint.actuated);
  EXPECT_NEAR(l2.inertial.mass, 0.5, kExact);
  const LinkSpec& tip = arm->links[2];
  EXPECT_EQ(tip.joint.name, "tip");  // a joint's name defaults to its link's
  EXPECT_EQ(tip.joint.type, JointType::Fixed);
  EXPECT_EQ(tip.parent, 1);
}

TEST_F(FullScene, FloatingBaseWithOffDiagonalInertia) {
  const MultibodySpec* sat = s.body("sat");
  ASSERT_NE(sat, nullptr);
  EXPECT_FALSE(sat->fixed_base);
  Mat3 expected;
  expected << 10, -0.5, 0.2, -0.5, 15, 0.3, 0.2, 0.3, 20;
  EXPECT_TRUE(sat->base_inertial.inertia.isApprox(expected, kExact));
  EXPECT_NEAR(sat->base_inertial.mass, 100.0, kExact);
  EXPECT_TRUE(sat->base_inertial.com.isApprox(Vec3(0.01, 0, 0)));
  // quat w x y z = (0, 1, 0, 0): half a turn about x
  EXPECT_TRUE((sat->base_pose.q * Vec3::UnitY()).isApprox(-Vec3::UnitY(), 1e-15));
  EXPECT_TRUE(sat->base_pose.p.isApprox(Vec3(1, 2, 3)));
  EXPECT_TRUE(sat->base_linear_velocity.isApprox(Vec3(0.1, 0, 0)));
  EXPECT_TRUE(sat->base_angular_velocity.isApprox(Vec3(0.1, 2, 0.05)));
  ASSERT_EQ(sat->links.size(), 1u);
  EXPECT_EQ(sat->links[0].joint.type, JointType::Spherical);
  EXPECT_TRUE(sat->links[0].joint.w0_spherical.isApprox(Vec3(0, 0, 3)));
}

TEST_F(FullScene, Loads) {
  ASSERT_EQ(s.loads.size(), 3u);
  const LoadSpec& push = s.loads[0];
  EXPECT_EQ(push.kind, LoadSpec::Kind::Force);
  EXPECT_EQ(push.frame, LoadSpec::Frame::Body);
  EXPECT_EQ(push.link, "");
  EXPECT_TRUE(push.point.isApprox(Vec3(0, 0, 1)));
  EXPECT_TRUE(push.f.eval(3.0).isApprox(Vec3(0, 0, 50)));  // ${kp} after --set kp=50
  const LoadSpec& u2 = s.loads[1];
  EXPECT_EQ(u2.kind, LoadSpec::Kind::JointTorque);
  EXPECT_EQ(u2.f.size(), 1);
  double t = 0.1;
  EXPECT_NEAR(u2.f.eval(t)[0], 1.0 + 120.0 * std::sin(2.0 * M_PI * 1.5 * t + 0.25), 1e-12);
  const LoadSpec& gust = s.loads[2];
  EXPECT_EQ(gust.f.kind, TimeFunction::Kind::Table);
  ASSERT_EQ(gust.f.times.size(), 3u);
  EXPECT_TRUE(gust.f.eval(1.75).isApprox(Vec3(0.5, 0, 1)));  // halfway between rows 2 and 3
  EXPECT_EQ(gust.loc.line, 31);
}

TEST_F(FullScene, ControllersWithTypedParameters) {
  ASSERT_EQ(s.controllers.size(), 2u);
  const ControllerSpec& c = s.controllers[0];
  EXPECT_EQ(c.name, "ctl");
  EXPECT_EQ(c.type, "pd");
  EXPECT_EQ(c.body, "arm");
  EXPECT_NEAR(c.period, 0.002, kExact);
  EXPECT_NEAR(c.params.number("kp"), 50.0, kExact);  // attribute, ${kp} overridden
  EXPECT_NEAR(c.params.number("kd"), 5.0, kExact);   // <param> child
  EXPECT_EQ(c.params.loc_of("kd").line, 39);
  EXPECT_EQ(c.params.vector("gains", 2), Eigen::Vector2d(50, 10));
  EXPECT_EQ(s.controllers[1].period, 0.0);  // every step
}

TEST_F(FullScene, OutputsAndStatics) {
  EXPECT_EQ(s.log.decimation, 10);
  EXPECT_EQ(s.log.channels, (std::vector<std::string>{"arm.*", "ctl.*"}));
  ASSERT_EQ(s.cameras.size(), 2u);
  const CameraSpec& cam = s.cameras[0];
  EXPECT_EQ(cam.mode, CameraSpec::Mode::Follow);
  EXPECT_EQ(cam.width, 320);
  EXPECT_EQ(cam.link, "tip");
  EXPECT_TRUE(cam.depth);
  EXPECT_TRUE(cam.overlays.boolean("time"));
  EXPECT_EQ(s.cameras[1].name, "camera1");
  EXPECT_EQ(s.cameras[1].width, 640);
  ASSERT_EQ(s.plots.size(), 1u);
  EXPECT_EQ(s.plots[0].channels, (std::vector<std::string>{"ctl.e*", "ctl.u"}));
  EXPECT_EQ(s.plots[0].x, "time");
  ASSERT_EQ(s.statics.size(), 1u);
  EXPECT_EQ(s.statics[0].kind, GeometrySpec::Kind::Plane);
  EXPECT_NEAR(s.statics[0].origin.p.z(), -0.5, kExact);
}

TEST_F(FullScene, EffectorElements) {
  // encoder nested in link l2 of the included arm, tank nested in sat with a slosh child,
  // a tank at the top level with a slosh child
  ASSERT_EQ(s.elements.size(), 3u);
  const ElementSpec& enc = s.elements[0];
  EXPECT_EQ(enc.kind, "sensor");
  EXPECT_EQ(enc.body, "arm");
  EXPECT_EQ(enc.link, "l2");
  EXPECT_EQ(enc.params.string("type"), "encoder");
  EXPECT_EQ(enc.loc.file, kScenes + "/part_arm.xml");
  const ElementSpec& tank = s.elements[1];
  EXPECT_EQ(tank.kind, "tank");
  EXPECT_EQ(tank.body, "sat");
  EXPECT_EQ(tank.link, "wheel");
  EXPECT_NEAR(tank.params.number("radius"), 0.2, kExact);
  EXPECT_NEAR(tank.params.number("fill_fraction"), 0.8, kExact);  // a <param> child
  ASSERT_EQ(tank.children.size(), 1u);
  EXPECT_EQ(tank.children[0].kind, "slosh");
  EXPECT_EQ(tank.children[0].name, "mode1");
  EXPECT_EQ(tank.children[0].body, "sat");
  EXPECT_EQ(tank.children[0].link, "wheel");
  const ElementSpec& aux = s.elements[2];
  EXPECT_EQ(aux.kind, "tank");
  EXPECT_EQ(aux.body, "sat");
  ASSERT_EQ(aux.children.size(), 1u);
  EXPECT_TRUE(aux.children[0].params.vec3("pos").isApprox(Vec3(1, 0, 0)));
  // The reader declared every element's parameters (engine/spec/element_catalog.cc).
  EXPECT_NE(enc.params.declarations(), nullptr);
  EXPECT_NE(aux.children[0].params.declarations(), nullptr);
}

TEST(SceneLoad, SetOfUndeclaredParameterIsAnError) {
  LoadOptions opt;
  opt.overrides = {{"kp2", "5"}};
  std::string msg = message_of([&] { load_scene(kScenes + "/minimal.xml", opt); });
  EXPECT_NE(msg.find("error: <param>: --set kp2=5"), std::string::npos) << msg;
  EXPECT_NE(msg.find("no parameter 'kp2'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("declared: length, mass, q0"), std::string::npos) << msg;
}

TEST(SceneLoad, BadOverrideValueNamesTheLineThatUsesIt) {
  LoadOptions opt;
  opt.overrides = {{"q0", "half"}};
  std::string msg = message_of([&] { load_scene(kScenes + "/minimal.xml", opt); });
  EXPECT_EQ(msg.rfind(kScenes + "/minimal.xml:11: error: <joint>: attribute 'q0'", 0), 0u) << msg;
  EXPECT_NE(msg.find("from '${q0}'"), std::string::npos) << msg;
}

TEST(SceneLoad, AnalyticPlant) {
  SceneSpec s = parse_scene_string(R"(<tvsim>
  <physics dt="0.01" duration="1"/>
  <analytic model="two_link" name="arm" p1="3.4" p2="0.4">
    <param name="p3" value="0.3"/>
  </analytic>
  <controller name="c" type="pd" body="arm" period="0.03"/>
  <load type="joint_torque" body="arm" link="l2"><constant value="4"/></load>
</tvsim>)", "/virtual/analytic.xml");
  EXPECT_EQ(s.physics.plant, PlantKind::Analytic);
  ASSERT_TRUE(s.analytic.has_value());
  EXPECT_EQ(s.analytic->model, "two_link");
  EXPECT_EQ(s.analytic->name, "arm");
  EXPECT_NEAR(s.analytic->params.number("p1"), 3.4, kExact);
  EXPECT_NEAR(s.analytic->params.number("p3"), 0.3, kExact);
  EXPECT_EQ(s.analytic->params.loc_of("p3").line, 4);
  EXPECT_EQ(s.loads[0].name, "load0");
}

TEST(SceneLoad, IncludeInsideAMultibodySplicesLinks) {
  std::string path = kScenes + "/virtual_links.xml";
  SceneSpec s = parse_scene_string(R"(<tvsim>
  <param name="lower_mass" value="0.25"/>
  <multibody name="leg">
    <include file="part_links.xml"/>
    <link name="foot" parent="lower">
      <joint type="fixed" pos="0 0 -1"/>
      <inertial mass="0.1" diag="1e-3 1e-3 1e-3"/>
    </link>
  </multibody>
</tvsim>)", path);
  ASSERT_EQ(s.bodies.size(), 1u);
  const MultibodySpec& leg = s.bodies[0];
  ASSERT_EQ(leg.links.size(), 3u);
  EXPECT_EQ(leg.links[1].name, "lower");
  EXPECT_EQ(leg.links[1].parent, 0);
  EXPECT_NEAR(leg.links[1].inertial.mass, 0.25, kExact);
  EXPECT_EQ(leg.links[1].loc.file, kScenes + "/part_links.xml");
  EXPECT_EQ(leg.links[1].loc.line, 7);
  EXPECT_EQ(leg.links[2].parent, 1);  // a link of the scene whose parent came from the include
  EXPECT_EQ(s.files, (std::vector<std::string>{path, kScenes + "/part_links.xml"}));
}

TEST(SceneLoad, AnalyticAndBulletTwinsInOneScene) {
  auto twin = [](const std::string& plant) {
    return "<tvsim>\n  <physics " + plant + "/>\n"
           "  <multibody name=\"arm\"><link name=\"l1\"><joint type=\"revolute\"/>"
           "<inertial mass=\"1\" diag=\"1 1 1\"/></link></multibody>\n"
           "  <analytic model=\"single_link\" name=\"arm_model\"/>\n</tvsim>";
  };
  EXPECT_EQ(parse_scene_string(twin(""), "/v/t.xml").physics.plant, PlantKind::Analytic);
  EXPECT_EQ(parse_scene_string(twin("plant=\"analytic\""), "/v/t.xml").physics.plant, PlantKind::Analytic);
  EXPECT_EQ(parse_scene_string(twin("plant=\"bullet\""), "/v/t.xml").physics.plant, PlantKind::Bullet);
  std::string msg = message_of([] {
    parse_scene_string("<tvsim>\n  <physics plant=\"bullet\"/>\n  <analytic model=\"x\"/>\n</tvsim>", "/v/t.xml");
  });
  EXPECT_EQ(msg.rfind("/v/t.xml:2: error: <physics>: attribute 'plant'", 0), 0u) << msg;
}

// A scratch directory with a mesh, a plugin file, an include and a symbolic link that
// escapes it, to test path resolution and the allowed roots.
class ScenePaths : public ::testing::Test {
 protected:
  void SetUp() override {
    root = fs::temp_directory_path() / ("tvsim_scene_paths_" + std::to_string(::getpid()));
    fs::remove_all(root);
    fs::create_directories(root / "scene" / "meshes");
    fs::create_directories(root / "outside");
    write(root / "scene" / "meshes" / "box.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    write(root / "scene" / "libfake.so", "not really a library");
    write(root / "outside" / "secret.obj", "v 0 0 0\n");
    fs::create_symlink(root / "outside" / "secret.obj", root / "scene" / "meshes" / "link.obj");
  }
  void TearDown() override { fs::remove_all(root); }
  static void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }
  std::string scene(const std::string& mesh) {
    return R"(<tvsim>
  <plugin library="libfake.so"/>
  <multibody name="b">
    <link name="l">
      <joint type="revolute"/>
      <inertial mass="1" diag="1 1 1"/>
      <visual type="mesh" file=")" + mesh + R"(" scale="2 2 2"/>
    </link>
  </multibody>
</tvsim>)";
  }
  fs::path root;
};

TEST_F(ScenePaths, MeshAndPluginResolveAgainstTheSceneDirectory) {
  LoadOptions opt;
  opt.allowed_roots = {(root / "scene").string()};
  SceneSpec s = parse_scene_string(scene("meshes/box.obj"), (root / "scene" / "s.xml").string(), opt);
  EXPECT_EQ(s.bodies[0].links[0].visuals[0].mesh, fs::canonical(root / "scene" / "meshes" / "box.obj").string());
  EXPECT_TRUE(s.bodies[0].links[0].visuals[0].scale.isApprox(Vec3(2, 2, 2)));
  EXPECT_EQ(s.plugins[0].path, fs::canonical(root / "scene" / "libfake.so").string());
}

TEST_F(ScenePaths, SymbolicLinkOutOfTheRootsIsRefused) {
  LoadOptions opt;
  opt.allowed_roots = {(root / "scene").string()};
  std::string path = (root / "scene" / "s.xml").string();
  std::string msg = message_of([&] { parse_scene_string(scene("meshes/link.obj"), path, opt); });
  EXPECT_EQ(msg.rfind(path + ":7: error: <visual>: attribute 'file'", 0), 0u) << msg;
  EXPECT_NE(msg.find("outside the allowed roots"), std::string::npos) << msg;
  // the same scene loads when the outside directory is allowed too, or without roots
  opt.allowed_roots.push_back((root / "outside").string());
  EXPECT_NO_THROW(parse_scene_string(scene("meshes/link.obj"), path, opt));
  EXPECT_NO_THROW(parse_scene_string(scene("meshes/link.obj"), path, LoadOptions{}));
}

TEST_F(ScenePaths, DotDotOutOfTheRootsIsRefused) {
  LoadOptions opt;
  opt.allowed_roots = {(root / "scene").string()};
  std::string path = (root / "scene" / "s.xml").string();
  std::string msg = message_of([&] { parse_scene_string(scene("../outside/secret.obj"), path, opt); });
  EXPECT_NE(msg.find("outside the allowed roots"), std::string::npos) << msg;
}

TEST(SceneHash, ChangesWithTheBytesOfAnyFileAndWithOverrides) {
  LoadOptions none, set;
  set.overrides = {{"kp", "50"}};
  std::string a = scene_hash(load_scene(kScenes + "/full.xml", none));
  std::string b = scene_hash(load_scene(kScenes + "/full.xml", none));
  std::string c = scene_hash(load_scene(kScenes + "/full.xml", set));
  EXPECT_EQ(a.size(), 64u);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  std::string text = "<tvsim><physics dt=\"0.001\"/><analytic model=\"single_link\"/></tvsim>";
  std::string d = scene_hash(parse_scene_string(text, "/v/a.xml"));
  std::string e = scene_hash(parse_scene_string(text + " ", "/v/a.xml"));
  EXPECT_NE(d, e);
}

}  // namespace
}  // namespace tvsim
