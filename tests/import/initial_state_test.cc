// Initial states of imported models: an MJCF keyframe (key=) starts tvsim where MuJoCo
// starts from the same keyframe, and both move alike for 1 s (MuJoCo 2.2.2 as the
// reference, stops, friction loss and contact off in both, RK4 at the same step); q0= and
// qd0= by joint name on <multibody> and on the command line; a start outside the stops
// is a warning that says the joint, the value and the limit (or, when given explicitly,
// an error).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <sys/wait.h>

#include "tvsim/error.h"
#include "engine/import/common.h"
#include "engine/import/import.h"
#include "engine/physics/bullet_plant.h"
#include "engine/physics/bullet_world.h"
#include "engine/scene/load.h"
#include "tests/read_file.h"

#ifdef TVSIM_HAVE_MUJOCO
#include <mujoco/mujoco.h>
#include <tinyxml2.h>
#endif

namespace tvsim {
namespace {

namespace fs = std::filesystem;
const std::string kModels = std::string(TVSIM_TEST_DIR) + "/import/models";

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("tvsim_initial_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

struct Result {
  int rc = -1;
  std::string out;
};

Result tvsim(const std::string& args) {
  Result r;
  FILE* p = popen((std::string(TVSIM_BINARY) + " " + args + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (fgets(buf, sizeof buf, p)) r.out += buf;
  const int st = pclose(p);
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

LoadOptions importing() {
  LoadOptions o;
  o.import_model = import_model;
  return o;
}

const JointSpec* joint(const MultibodySpec& mb, const std::string& name) {
  for (const auto& l : mb.links) if (l.joint.name == name) return &l.joint;
  return nullptr;
}

TEST(InitialState, Q0AndQd0ByJointNameOnAnImportedMultibody) {
  const fs::path d = fresh_dir("scene");
  fs::copy_file(kModels + "/arm.urdf", d / "arm.urdf");
  std::ofstream(d / "scene.xml") << "<tvsim>\n  <physics dt=\"0.001\" duration=\"0.01\"/>\n"
                                    "  <multibody name=\"arm\" urdf=\"arm.urdf\" q0=\"shoulder_pitch:0.3 slide:0.05\"\n"
                                    "             qd0=\"shoulder_yaw:-1.5\"/>\n</tvsim>\n";
  const SceneSpec s = load_scene((d / "scene.xml").string(), importing());
  const MultibodySpec& mb = s.bodies.front();
  EXPECT_EQ(joint(mb, "shoulder_pitch")->q0, 0.3);
  EXPECT_EQ(joint(mb, "slide")->q0, 0.05);
  EXPECT_EQ(joint(mb, "shoulder_yaw")->qd0, -1.5);
  EXPECT_EQ(joint(mb, "wrist")->q0, 0.0);
  // the plant starts there
  auto world = make_bullet_world(s);
  const Plant& p = *world->plants().front();
  const std::vector<std::string> names = p.joint_names();
  for (size_t k = 0; k < names.size(); ++k) {
    const JointSpec* j = joint(mb, names[k]);
    ASSERT_NE(j, nullptr);
    EXPECT_EQ(p.q()[long(k)], j->q0) << names[k];
    EXPECT_EQ(p.qd()[long(k)], j->qd0) << names[k];
  }
}

std::string error_of(const std::string& scene_text, const fs::path& d) {
  std::ofstream(d / "bad.xml") << scene_text;
  try {
    load_scene((d / "bad.xml").string(), importing());
  } catch (const InputError& e) {
    return e.what();
  }
  return "(loaded)";
}

TEST(InitialState, UnknownJointFixedJointAndStartOutsideTheStopsAreErrorsAtTheirLine) {
  const fs::path d = fresh_dir("errors");
  fs::copy_file(kModels + "/arm.urdf", d / "arm.urdf");
  const std::string head = "<tvsim>\n  <physics dt=\"0.001\" duration=\"0.01\"/>\n  <multibody name=\"arm\" urdf=\"arm.urdf\"\n";
  const std::string bad = (d / "bad.xml").string();
  std::string e = error_of(head + "     q0=\"elbow:0.3\"/>\n</tvsim>\n", d);
  EXPECT_EQ(e.rfind(bad + ":4: error: <multibody>: attribute 'q0': no joint named 'elbow' (joints: ", 0), 0u) << e;
  EXPECT_NE(e.find("shoulder_pitch"), std::string::npos) << e;
  e = error_of(head + "     q0=\"tool_mount:0.3\"/>\n</tvsim>\n", d);
  EXPECT_NE(e.find(":4: error: <multibody>: attribute 'q0': joint 'tool_mount' is fixed"), std::string::npos) << e;
  e = error_of(head + "     q0=\"wrist:2\"/>\n</tvsim>\n", d);
  EXPECT_NE(e.find(":4: error: <multibody>: attribute 'q0': joint 'wrist': 2 is outside its stops [-1.8, 1.8] rad"),
            std::string::npos) << e;
  e = error_of(head + "     qd0=\"wrist:nan\"/>\n</tvsim>\n", d);
  EXPECT_NE(e.find(":4: error: <multibody>: attribute 'qd0': joint 'wrist': 'nan' is not a finite number"),
            std::string::npos) << e;
  e = error_of(head + "     q0=\"wrist\"/>\n</tvsim>\n", d);
  EXPECT_NE(e.find("expected JOINT:VALUE items, got 'wrist'"), std::string::npos) << e;
  e = error_of(head + "     velocity=\"1 0 0\"/>\n</tvsim>\n", d);
  EXPECT_NE(e.find(":4: error: <multibody>: attribute 'velocity': multibody 'arm' has a fixed base"), std::string::npos)
      << e;
  e = error_of(head + "     key=\"home\"/>\n</tvsim>\n", d);
  EXPECT_NE(e.find("attribute 'key'"), std::string::npos) << e;
}

// A native multibody takes q0= too (over its joints' own q0).
TEST(InitialState, Q0OnANativeMultibody) {
  const std::string scene =
      "<tvsim>\n  <physics dt=\"0.001\" duration=\"0.01\"/>\n  <multibody name=\"p\" q0=\"hinge:-0.4\" qd0=\"hinge:2\">\n"
      "    <link name=\"l\"><joint name=\"hinge\" type=\"revolute\" axis=\"0 1 0\" q0=\"0.1\" lower=\"-1\" upper=\"1\"/>"
      "<inertial mass=\"1\" com=\"0 0 -0.5\" diag=\"0.01 0.01 0.01\"/></link>\n  </multibody>\n</tvsim>\n";
  const SceneSpec s = parse_scene_string(scene, "native.xml", importing());
  EXPECT_EQ(s.bodies.front().links.front().joint.q0, -0.4);
  EXPECT_EQ(s.bodies.front().links.front().joint.qd0, 2.0);
}

// A URDF whose q = 0 lies outside a joint's limits starts at the nearer one, and says so
// (the joint, the value, the limits and the start).
TEST(InitialState, ModelStartOutsideTheLimitsIsAWarningThatNamesJointValueAndLimit) {
  const fs::path d = fresh_dir("limits");
  std::ofstream(d / "m.urdf")
      << "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"><inertial><mass value=\"1\"/>"
         "<inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>\n"
         "<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"0 0 1\"/>\n"
         "<limit lower=\"0.2\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n</robot>\n";
  ModelImportRequest rq;
  rq.file = (d / "m.urdf").string();
  rq.format = "urdf";
  rq.name = "r";
  const ModelImportResult r = import_model(rq);
  EXPECT_EQ(r.body.links.front().joint.q0, 0.2);
  bool warned = false;
  for (const auto& w : r.record.warnings)
    if (w.code == "initial-position") {
      warned = true;
      EXPECT_EQ(w.loc.line, 5);
      EXPECT_NE(w.message.find("joint 'j': q = 0 is outside [0.2, 1]; it starts at 0.2"), std::string::npos) << w.message;
    }
  EXPECT_TRUE(warned);
}

// The command line sets a bare model's initial state; a bad option is an error (exit 2).
TEST(InitialState, CommandLineQ0Qd0AndPlacement) {
  const fs::path d = fresh_dir("cli");
  const Result r = tvsim("run '" + kModels + "/arm.urdf' --q0 'shoulder_pitch:0.3 wrist:-0.2' --qd0 'slide:0.01' "
                         "--pos '0 0 1' --max-steps 0 --quiet --no-frames --no-plots --out '" + (d / "run").string() + "'");
  ASSERT_TRUE(r.rc == 0 || r.rc == 1) << r.out;
  const std::string log = tvsim::testing::read_file(d / "run" / "log.csv");
  const std::string header = log.substr(0, log.find('\n'));
  const std::string row = log.substr(log.find('\n') + 1, log.find('\n', log.find('\n') + 1) - log.find('\n') - 1);
  auto column = [&](const std::string& name) {
    std::vector<std::string> h, v;
    std::stringstream hs(header), vs(row);
    for (std::string x; std::getline(hs, x, ',');) h.push_back(x);
    for (std::string x; std::getline(vs, x, ',');) v.push_back(x);
    for (size_t k = 0; k < h.size() && k < v.size(); ++k) if (h[k] == name) return std::stod(v[k]);
    ADD_FAILURE() << "no column " << name << " in " << header;
    return 0.0;
  };
  EXPECT_EQ(column("arm.shoulder_pitch.q"), 0.3);
  EXPECT_EQ(column("arm.wrist.q"), -0.2);
  EXPECT_EQ(column("arm.slide.qd"), 0.01);
  const Result bad = tvsim("check '" + kModels + "/arm.urdf' --q0 'elbow:1'");
  EXPECT_EQ(bad.rc, 2) << bad.out;
  EXPECT_NE(bad.out.find("option '--q0': no joint named 'elbow'"), std::string::npos) << bad.out;
  const Result velocity = tvsim("check '" + kModels + "/arm.urdf' --velocity '1 0 0'");
  EXPECT_EQ(velocity.rc, 2) << velocity.out;
  const Result scene = tvsim("check '" + std::string(TVSIM_SOURCE_DIR) + "/scenes/single_link_robust.xml' --q0 'q:1'");
  EXPECT_EQ(scene.rc, 2) << scene.out;
  EXPECT_NE(scene.out.find("apply to a bare model file"), std::string::npos) << scene.out;
}

#ifdef TVSIM_HAVE_MUJOCO
struct MjDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
  void operator()(mjData* d) const { mj_deleteData(d); }
};

// MuJoCo's humanoid with a keyframe of our own (the sample has none): a tilted, moving
// start for every joint and the free joint.
std::string humanoid_with_key(const fs::path& dir) {
  tinyxml2::XMLDocument doc;
  EXPECT_EQ(doc.LoadFile("/usr/share/mujoco/model/humanoid/humanoid.xml"), tinyxml2::XML_SUCCESS);
  tinyxml2::XMLElement* root = doc.RootElement();
  // qpos: free joint (pos, quat w x y z), then the 21 hinges in MuJoCo's order, within their ranges
  std::string qpos = "0.1 -0.2 1.6  0.9659258 0.0 0.2588190 0.0";
  std::string qvel = "0.3 -0.1 0.5  0.2 -0.4 0.1";
  const double hinges[21] = {0.2, -0.3, 0.1, -0.1, 0.2, -0.5, -0.8, 0.3, -0.2, -0.2, 0.1,
                             -0.4, -1.0, 0.2, 0.1, 0.3, -0.2, -0.5, 0.4, 0.3, -0.6};
  for (int k = 0; k < 21; ++k) {
    qpos += " " + std::to_string(hinges[k]);
    qvel += " " + std::to_string(0.5 * std::sin(1.7 * k));
  }
  auto* kf = doc.NewElement("keyframe");
  auto* other = doc.NewElement("key");
  other->SetAttribute("name", "still");
  kf->InsertEndChild(other);
  auto* key = doc.NewElement("key");
  key->SetAttribute("name", "lean");
  key->SetAttribute("qpos", qpos.c_str());
  key->SetAttribute("qvel", qvel.c_str());
  kf->InsertEndChild(key);
  root->InsertEndChild(kf);
  const std::string out = (dir / "humanoid_key.xml").string();
  doc.SaveFile(out.c_str());
  return out;
}

TEST(InitialState, MjcfKeyframeStartsAndMovesAsInMujoco) {
  const fs::path d = fresh_dir("key");
  const std::string file = humanoid_with_key(d);
  char err[1000] = "";
  std::unique_ptr<mjModel, MjDeleter> m(mj_loadXML(file.c_str(), nullptr, err, sizeof err));
  ASSERT_TRUE(m) << err;
  const double dt = 1e-3;
  m->opt.disableflags |= mjDSBL_CONTACT | mjDSBL_LIMIT | mjDSBL_FRICTIONLOSS | mjDSBL_ACTUATION;
  m->opt.integrator = mjINT_RK4;
  m->opt.timestep = dt;
  std::unique_ptr<mjData, MjDeleter> data(mj_makeData(m.get()));
  const int key = mj_name2id(m.get(), mjOBJ_KEY, "lean");
  ASSERT_GE(key, 0);
  mj_resetDataKeyframe(m.get(), data.get(), key);

  ModelImportRequest rq;
  rq.file = file;
  rq.format = "mjcf";
  rq.name = "h";
  rq.key = "lean";
  ModelImportResult res = import_model(rq);
  for (const auto& w : res.record.warnings) {
    EXPECT_NE(w.code, "initial-position") << format_warning(w);  // the key is within the ranges
    if (w.code == "keyframe") {
      EXPECT_NE(w.message.find("'still'"), std::string::npos) << w.message;  // the other key
    }
  }
  for (auto& l : res.body.links) { l.joint.limited = false; l.joint.coulomb = 0.0; }
  SceneSpec s;
  s.physics.dt = dt;
  s.physics.integrator = Integrator::Rk4;
  s.physics.gravity = Vec3(m->opt.gravity[0], m->opt.gravity[1], m->opt.gravity[2]);
  s.bodies.push_back(res.body);
  auto world = make_bullet_world(s);
  auto* plant = dynamic_cast<BulletPlant*>(world->plants().front());
  ASSERT_NE(plant, nullptr);
  std::vector<int> qadr, dadr;
  std::vector<double> qref;
  for (const auto& n : plant->joint_names()) {
    const int j = mj_name2id(m.get(), mjOBJ_JOINT, n.c_str());
    ASSERT_GE(j, 0) << n;
    qadr.push_back(m->jnt_qposadr[j]);
    dadr.push_back(m->jnt_dofadr[j]);
    qref.push_back(m->qpos0[m->jnt_qposadr[j]]);
  }
  ASSERT_EQ(qadr.size(), 21u);
  // t = 0: the same state (round-off: the pose goes through the base's principal axes)
  double q_err = 0, qd_err = 0, base_err = 0;
  const VecX q = plant->q(), qd = plant->qd();
  for (size_t k = 0; k < qadr.size(); ++k) {
    q_err = std::max(q_err, std::fabs(q[long(k)] - (data->qpos[qadr[k]] - qref[k])));
    qd_err = std::max(qd_err, std::fabs(qd[long(k)] - data->qvel[dadr[k]]));
  }
  const Pose X = plant->base_pose();
  for (int k = 0; k < 3; ++k) base_err = std::max(base_err, std::fabs(X.p[k] - data->qpos[k]));
  const Quat Q(data->qpos[3], data->qpos[4], data->qpos[5], data->qpos[6]);
  base_err = std::max(base_err, X.q.angularDistance(Q));
  EXPECT_LT(q_err, 1e-15);
  EXPECT_LT(qd_err, 1e-15);
  EXPECT_LT(base_err, 1e-14);
  // 1 s of passive motion from there, both RK4 at dt
  double traj = 0;
  for (int step = 0; step < 1000; ++step) {
    mj_step(m.get(), data.get());
    world->step(dt);
    const VecX qs = plant->q();
    for (size_t k = 0; k < qadr.size(); ++k)
      traj = std::max(traj, std::fabs(qs[long(k)] - (data->qpos[qadr[k]] - qref[k])));
    const Pose B = plant->base_pose();
    for (int k = 0; k < 3; ++k) traj = std::max(traj, std::fabs(B.p[k] - data->qpos[k]));
  }
  std::printf("[ keyframe 'lean' ] at t = 0: |q - q_mujoco| %.2e, |qd - qd_mujoco| %.2e, base %.2e; over 1 s "
              "(RK4, dt = %g s): %.2e\n", q_err, qd_err, base_err, dt, traj);
  EXPECT_LT(traj, 1e-8);
}

TEST(InitialState, MjcfKeyByIndexAndAnUnknownKey) {
  const fs::path d = fresh_dir("key_index");
  const std::string file = humanoid_with_key(d);
  ModelImportRequest rq;
  rq.file = file;
  rq.format = "mjcf";
  rq.name = "h";
  rq.key = "1";  // the second keyframe: 'lean'
  const ModelImportResult r = import_model(rq);
  EXPECT_NEAR(r.body.base_pose.p.z(), 1.6, 1e-12);
  rq.key = "crouch";
  try {
    import_model(rq);
    FAIL() << "an unknown keyframe was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("key 'crouch': the model has no such keyframe (keyframes: still, lean)"),
              std::string::npos) << e.what();
  }
  // and on the command line
  const Result c = tvsim("check '" + file + "' --key lean --collisions false");
  EXPECT_EQ(c.rc, 0) << c.out;
}
#endif

}  // namespace
}  // namespace tvsim
