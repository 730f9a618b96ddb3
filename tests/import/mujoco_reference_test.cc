// Imported models against the model's source, MuJoCo 2.2.2 (the Debian package, used here
// as the reference only): the same file loaded by MuJoCo and imported into tvsim, without
// contact, must give
//   - the same joint-space mass matrix and bias forces at random states (round-off), and
//   - the same trajectory over 2 s of passive motion under gravity, both on RK4 at the
//     same step (joint positions to 1e-8 rad or m).
// For a floating base the joint-space quantities are those of tvsim's Plant::truth keys:
// the joints' block of M^-1 inverted (the base free), and bias = -M a0 with a0 the joint
// accelerations at zero joint torque; MuJoCo's are computed the same way from its full M
// and qacc. Limits, frictionloss and contact are off in both (stops and Coulomb friction
// are modelled differently: tvsim's stops are tested against closed forms elsewhere).
#ifdef TVSIM_HAVE_MUJOCO
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <memory>
#include <random>
#include <unistd.h>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <tinyxml2.h>

#include "engine/import/common.h"
#include "engine/import/import.h"
#include "engine/physics/bullet_plant.h"
#include "engine/physics/bullet_world.h"
#include "tests/common/mujoco_urdf.h"
#include "engine/render/plot.h"

namespace tvsim {
namespace {

namespace fs = std::filesystem;

struct MjDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
  void operator()(mjData* d) const { mj_deleteData(d); }
};

// How to hand the model to MuJoCo.
struct Case {
  Case(std::string n, std::string f, std::string fmt, bool fl = false)
      : name(std::move(n)), file(std::move(f)), format(std::move(fmt)), floating(fl) {}
  std::string name;
  std::string file;                 // what tvsim imports
  std::string format;               // urdf | mjcf
  bool floating = false;            // URDF: a floating base (MuJoCo gets a free joint on the root)
  std::string root;                 // MJCF: the tree
  std::vector<std::string> package_path;
  double dt = 1e-3;                 // [s] RK4 step of both
  double q_spread = 1.0;            // random joint positions in [-q_spread, q_spread] (rad or m, times 0.1 for m)
  bool springs_and_armature = true; // false: joint stiffness and armature set to 0 in both
};

// URDF for MuJoCo (tests/common/mujoco_urdf.h), written to `dir`.
std::string mujoco_urdf(const Case& c, const fs::path& dir) {
  const std::string out = (dir / (c.name + ".urdf")).string();
  EXPECT_TRUE(test::write_mujoco_urdf(c.file, out, c.floating)) << c.file;
  return out;
}

// MuJoCo's compiler turns a full inertia tensor into principal moments and axes with an
// iterative eigensolver that stops short of round-off (on arm.urdf's upper link it is off
// by 1.3e-8 kg m^2 of 0.03). For a round-off comparison the reference gets the exact
// principal axes of each URDF link's tensor, R(rpy) I R(rpy)^T, computed here from the
// file's numbers (not from the importer), and the test reports how far MuJoCo's own were.
double set_exact_urdf_inertias(const std::string& urdf, mjModel* m) {
  tinyxml2::XMLDocument doc;
  doc.LoadFile(urdf.c_str());
  double worst = 0.0;
  for (auto* l = doc.RootElement()->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) {
    const auto* in = l->FirstChildElement("inertial");
    if (!in) continue;
    const int b = mj_name2id(m, mjOBJ_BODY, l->Attribute("name"));
    if (b < 0) continue;
    double rpy[3] = {0, 0, 0};
    if (const auto* o = in->FirstChildElement("origin"); o && o->Attribute("rpy")) {
      std::istringstream is(o->Attribute("rpy"));
      is >> rpy[0] >> rpy[1] >> rpy[2];
    }
    const auto* t = in->FirstChildElement("inertia");
    auto a = [&](const char* n) { return t->DoubleAttribute(n); };
    Mat3 I;
    I << a("ixx"), a("ixy"), a("ixz"), a("ixy"), a("iyy"), a("iyz"), a("ixz"), a("iyz"), a("izz");
    const Mat3 R = (Eigen::AngleAxisd(rpy[2], Vec3::UnitZ()) * Eigen::AngleAxisd(rpy[1], Vec3::UnitY()) *
                    Eigen::AngleAxisd(rpy[0], Vec3::UnitX())).toRotationMatrix();
    const Mat3 T = R * I * R.transpose();
    const Mat3 Rm = Quat(m->body_iquat[4 * b], m->body_iquat[4 * b + 1], m->body_iquat[4 * b + 2],
                         m->body_iquat[4 * b + 3]).normalized().toRotationMatrix();
    const Mat3 Tm = Rm * Vec3(m->body_inertia[3 * b], m->body_inertia[3 * b + 1], m->body_inertia[3 * b + 2]).asDiagonal() *
                    Rm.transpose();
    worst = std::max(worst, (Tm - T).cwiseAbs().maxCoeff() / T.cwiseAbs().maxCoeff());
    Eigen::SelfAdjointEigenSolver<Mat3> es(T);
    Mat3 P = es.eigenvectors();
    if (P.determinant() < 0) P.col(2) = -P.col(2);
    const Quat q(P);
    for (int k = 0; k < 3; ++k) m->body_inertia[3 * b + k] = es.eigenvalues()[k];
    m->body_iquat[4 * b] = q.w(); m->body_iquat[4 * b + 1] = q.x();
    m->body_iquat[4 * b + 2] = q.y(); m->body_iquat[4 * b + 3] = q.z();
  }
  return worst;
}

struct Bench {
  std::unique_ptr<mjModel, MjDeleter> m;
  std::unique_ptr<mjData, MjDeleter> d;
  SceneSpec scene;
  std::unique_ptr<World> world;
  BulletPlant* plant = nullptr;
  std::vector<int> qadr, dadr;   // per tvsim joint: MuJoCo's qpos and dof address
  std::vector<double> qref;      // MuJoCo's qpos0 of those joints
  int free_q = -1, free_d = -1;  // MuJoCo's free joint, floating bases
  ImportSpec record;
  double mujoco_inertia_error = 0.0;  // MuJoCo's own principal axes against the exact tensor
};

void build(const Case& c, Bench& b) {
  const fs::path tmp = fs::temp_directory_path() / ("tvsim_import_ref_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  const std::string mjfile = c.format == "urdf" ? mujoco_urdf(c, tmp) : c.file;
  char err[1000] = "";
  b.m.reset(mj_loadXML(mjfile.c_str(), nullptr, err, sizeof err));
  ASSERT_TRUE(b.m) << err;
  mjModel* m = b.m.get();
  m->opt.disableflags |= mjDSBL_CONTACT | mjDSBL_LIMIT | mjDSBL_FRICTIONLOSS | mjDSBL_EQUALITY | mjDSBL_ACTUATION;
  m->opt.integrator = mjINT_RK4;
  m->opt.timestep = c.dt;
  if (!c.springs_and_armature) {
    for (int j = 0; j < m->njnt; ++j) m->jnt_stiffness[j] = 0.0;
    for (int v = 0; v < m->nv; ++v) m->dof_armature[v] = 0.0;
  }
  if (c.format == "urdf") b.mujoco_inertia_error = set_exact_urdf_inertias(c.file, m);
  b.d.reset(mj_makeData(m));

  ModelImportRequest rq;
  rq.file = c.file;
  rq.format = c.format;
  rq.name = "robot";
  rq.root = c.root;
  rq.package_path = c.package_path;
  if (c.format == "urdf") rq.fixed_base = !c.floating;
  ModelImportResult res = import_model(rq);
  b.record = res.record;
  for (auto& l : res.body.links) {
    l.joint.limited = false;  // off in MuJoCo too (mjDSBL_LIMIT)
    l.joint.coulomb = 0.0;    // mjDSBL_FRICTIONLOSS
    if (!c.springs_and_armature) l.joint.stiffness = l.joint.armature = 0.0;
  }
  b.scene.physics.dt = c.dt;
  b.scene.physics.gravity = Vec3(m->opt.gravity[0], m->opt.gravity[1], m->opt.gravity[2]);
  b.scene.physics.integrator = Integrator::Rk4;
  b.scene.bodies.push_back(res.body);
  b.world = make_bullet_world(b.scene);
  b.plant = dynamic_cast<BulletPlant*>(b.world->plants().front());
  ASSERT_NE(b.plant, nullptr);
  for (const auto& n : b.plant->joint_names()) {
    int found = -1;
    for (int j = 0; j < m->njnt; ++j) {
      const char* jn = mj_id2name(m, mjOBJ_JOINT, j);
      std::string name = jn ? jn : "";
      if (import_detail::clean_name(name) == n) found = j;
    }
    ASSERT_GE(found, 0) << "joint " << n << " not in MuJoCo's model";
    b.qadr.push_back(m->jnt_qposadr[found]);
    b.dadr.push_back(m->jnt_dofadr[found]);
    b.qref.push_back(m->qpos0[m->jnt_qposadr[found]]);
  }
  for (int j = 0; j < m->njnt; ++j)
    if (m->jnt_type[j] == mjJNT_FREE) { b.free_q = m->jnt_qposadr[j]; b.free_d = m->jnt_dofadr[j]; }
  ASSERT_EQ(b.free_q >= 0, b.plant->floating_base()) << "free joint in MuJoCo and floating base in tvsim";
  const int hinge_dofs = m->nv - (b.free_d >= 0 ? 6 : 0);
  ASSERT_EQ(int(b.dadr.size()), hinge_dofs) << "every MuJoCo joint dof is a tvsim joint";
}

// A random state into both (same state: MuJoCo's qpos = q + qpos0).
void set_random_state(const Case& c, Bench& b, std::mt19937_64& rng, double rate) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  mjModel* m = b.m.get();
  mjData* d = b.d.get();
  const int n = int(b.qadr.size());
  VecX q(n), qd(n);
  for (int k = 0; k < n; ++k) {
    q[k] = c.q_spread * u(rng);
    qd[k] = rate * u(rng);
  }
  // slide joints move less
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < m->njnt; ++j)
      if (m->jnt_qposadr[j] == b.qadr[size_t(k)] && m->jnt_type[j] == mjJNT_SLIDE) { q[k] *= 0.1; qd[k] *= 0.1; }
  }
  mju_copy(d->qpos, m->qpos0, m->nq);
  mju_zero(d->qvel, m->nv);
  for (int k = 0; k < n; ++k) {
    d->qpos[b.qadr[size_t(k)]] = q[k] + b.qref[size_t(k)];
    d->qvel[b.dadr[size_t(k)]] = qd[k];
  }
  b.plant->set_joint_state(q, qd);
  if (b.free_q >= 0) {
    Pose X;
    X.p = Vec3(u(rng), u(rng), 1.0 + u(rng));
    X.q = Quat(u(rng), u(rng), u(rng), u(rng)).normalized();
    const Vec3 v(rate * u(rng), rate * u(rng), rate * u(rng));
    const Vec3 w(rate * u(rng), rate * u(rng), rate * u(rng));
    for (int k = 0; k < 3; ++k) d->qpos[b.free_q + k] = X.p[k];
    d->qpos[b.free_q + 3] = X.q.w(); d->qpos[b.free_q + 4] = X.q.x();
    d->qpos[b.free_q + 5] = X.q.y(); d->qpos[b.free_q + 6] = X.q.z();
    for (int k = 0; k < 3; ++k) { d->qvel[b.free_d + k] = v[k]; d->qvel[b.free_d + 3 + k] = w[k]; }
    b.plant->set_base_state(X, v, w);
  }
  mju_zero(d->qfrc_applied, m->nv);
  b.plant->set_joint_torques(VecX::Zero(n));
}

// MuJoCo's joint-space M and bias as tvsim defines them (see the file comment).
void mujoco_joint_space(Bench& b, MatX& M, VecX& bias) {
  mjModel* m = b.m.get();
  mjData* d = b.d.get();
  mj_forward(m, d);
  MatX full(m->nv, m->nv);
  std::vector<mjtNum> dense(size_t(m->nv * m->nv));
  mj_fullM(m, dense.data(), d->qM);
  for (int r = 0; r < m->nv; ++r) for (int s = 0; s < m->nv; ++s) full(r, s) = dense[size_t(r * m->nv + s)];
  const int n = int(b.dadr.size());
  const MatX inv = full.inverse();
  MatX block(n, n);
  VecX a0(n);
  for (int r = 0; r < n; ++r) {
    a0[r] = d->qacc[b.dadr[size_t(r)]];
    for (int s = 0; s < n; ++s) block(r, s) = inv(b.dadr[size_t(r)], b.dadr[size_t(s)]);
  }
  M = block.inverse();
  M = 0.5 * (M + M.transpose());
  bias = -M * a0;
}

struct Figures {
  double M = 0, bias = 0, traj = 0;
  double sensitivity = 0;  // MuJoCo against itself from a state 1e-12 rad away
};

Figures compare(const Case& c, int states = 10) {
  Figures f;
  Bench b;
  build(c, b);
  if (::testing::Test::HasFatalFailure()) return f;
  std::mt19937_64 rng(20261216);
  const int n = int(b.dadr.size());
  for (int s = 0; s < states; ++s) {
    set_random_state(c, b, rng, 2.0);
    MatX Mref;
    VecX bref;
    mujoco_joint_space(b, Mref, bref);
    VecX Mt, bt;
    if (!b.plant->truth("M", Mt) || !b.plant->truth("bias", bt)) {
      ADD_FAILURE() << "no joint-space truth";
      return f;
    }
    const MatX M = Eigen::Map<const MatX>(Mt.data(), n, n);
    f.M = std::max(f.M, (M - Mref).cwiseAbs().maxCoeff() / Mref.cwiseAbs().maxCoeff());
    f.bias = std::max(f.bias, (bt - bref).cwiseAbs().maxCoeff() / std::max(1.0, bref.cwiseAbs().maxCoeff()));
  }
  // 2 s of passive motion from a random state (moderate rates), both on RK4 at dt. A
  // second MuJoCo run from the same state moved by 1e-12 rad on every joint measures how
  // much this motion amplifies a difference in the last digits (round-off).
  set_random_state(c, b, rng, 0.5);
  std::unique_ptr<mjData, MjDeleter> twin(mj_copyData(nullptr, b.m.get(), b.d.get()));
  for (int j = 0; j < n; ++j) twin->qpos[b.qadr[size_t(j)]] += 1e-12;
  const long steps = std::lround(2.0 / c.dt);
  for (long k = 0; k < steps; ++k) {
    mj_step(b.m.get(), twin.get());
    mj_step(b.m.get(), b.d.get());
    for (int j = 0; j < n; ++j)
      f.sensitivity = std::max(f.sensitivity, std::fabs(twin->qpos[b.qadr[size_t(j)]] - b.d->qpos[b.qadr[size_t(j)]]));
    b.world->step(c.dt);
    const VecX q = b.plant->q();
    for (int j = 0; j < n; ++j) f.traj = std::max(f.traj, std::fabs(q[j] - (b.d->qpos[b.qadr[size_t(j)]] - b.qref[size_t(j)])));
    if (b.free_q >= 0) {
      const Pose X = b.plant->base_pose();
      for (int k3 = 0; k3 < 3; ++k3) f.traj = std::max(f.traj, std::fabs(X.p[k3] - b.d->qpos[b.free_q + k3]));
    }
  }
  std::printf("[ %s ] %d joints%s: max relative error of M %.2e, of bias %.2e; max |q - q_mujoco| over 2 s "
              "(RK4, dt = %g s) %.2e (MuJoCo against itself from 1e-12 rad away: %.2e)\n", c.name.c_str(), n,
              b.free_q >= 0 ? " + floating base" : "", f.M, f.bias, c.dt, f.traj, f.sensitivity);
  if (c.format == "urdf")
    std::printf("[ %s ] (MuJoCo's compiled inertias were off by up to %.1e relative; the reference uses the exact "
                "principal axes)\n", c.name.c_str(), b.mujoco_inertia_error);
  std::printf("[ %s ] %zu import warnings:\n", c.name.c_str(), b.record.warnings.size());
  for (const auto& w : b.record.warnings) std::printf("    %s\n", format_warning(w).c_str());
  return f;
}

// M and the bias forces agree to round-off (measured at most 2.7e-13 relative, on the
// 51-joint DRC-Hubo); trajectories over 2 s to 1e-9 rad, where the models' own
// sensitivity allows it (see each model's note).
void expect_agreement(const Figures& f) {
  EXPECT_LT(f.M, 1e-12);
  EXPECT_LT(f.bias, 1e-12);
  EXPECT_LT(f.traj, 1e-9);
}

const std::string kModels = std::string(TVSIM_TEST_DIR) + "/import/models";

TEST(MujocoReference, UrdfArmWithRotatedInertialsAndOffAxisJoints) {
  Case c{"arm.urdf", kModels + "/arm.urdf", "urdf"};
  const Figures f = compare(c);
  expect_agreement(f);
}

TEST(MujocoReference, UrdfFloatingBaseTree) {
  Case c{"tree.urdf", kModels + "/tree.urdf", "urdf", true};
  const Figures f = compare(c);
  expect_agreement(f);
}

const std::string kSamples = "/usr/share/mujoco/model";  // Debian's libmujoco-samples
const std::string kDart = "/usr/share/doc/dart/data/urdf";  // Debian's dart-doc (robot models)

TEST(MujocoReference, UrdfKukaKr5FromDartDoc) {
  Case c{"kr5.urdf", kDart + "/KR5/KR5 sixx R650.urdf", "urdf"};
  const Figures f = compare(c);
  expect_agreement(f);
}

TEST(MujocoReference, UrdfBarrettWamFromDartDoc) {
  // package://herb_description/meshes/wam/... : a package directory on the package path
  const fs::path pkgs = fs::path(testing::TempDir()) / "tvsim_wam_packages";
  fs::create_directories(pkgs);
  std::error_code ec;
  fs::create_directory_symlink(kDart + "/wam", pkgs / "herb_description", ec);
  Case c{"wam.urdf", kDart + "/wam/wam.urdf", "urdf"};
  c.package_path = {pkgs.string()};
  // Released from up to 1 rad its light wrist whips around: MuJoCo itself then amplifies a
  // 1e-12 rad difference to 1.5e-5 rad in 2 s, so differences in the last digits grow past
  // 1e-8 (measured 4e-8). From within 0.3 rad the amplification is 2e6 and the agreement
  // 1.2e-9 rad; from within 0.1 rad (amplification 3e4) it is below 1e-9.
  c.q_spread = 0.1;
  const Figures f = compare(c);
  expect_agreement(f);
}

TEST(MujocoReference, UrdfDrcHuboFloatingBaseFromDartDoc) {
  Case c{"drchubo.urdf", kDart + "/drchubo/drchubo.urdf", "urdf", true};
  c.package_path = {kDart};
  c.q_spread = 0.5;
  const Figures f = compare(c, 4);
  expect_agreement(f);
}

TEST(MujocoReference, MjcfHumanoidFromMujocoSamples) {
  Case c{"humanoid.xml", kSamples + "/humanoid/humanoid.xml", "mjcf"};
  c.q_spread = 0.5;
  // The free joint's quaternion in MuJoCo's RK4 is integrated to second order only, so the
  // floating base's gap shrinks as dt^2 (5e-9 rad at 1 ms): at 0.25 ms it is below 1e-9.
  c.dt = 2.5e-4;
  const Figures f = compare(c, 4);
  expect_agreement(f);
}

TEST(MujocoReference, MjcfHumanoidOnAFixedBaseFromMujocoSamples) {
  Case c{"humanoid.xml (fixed)", kSamples + "/humanoid/humanoid.xml", "mjcf"};
  c.q_spread = 0.5;
  // The same file without its root's free joint, for both.
  const fs::path dir = fs::temp_directory_path() / ("tvsim_import_ref_fixed_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ifstream in(c.file);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string free = "<freejoint name=\"root\"/>";
  ASSERT_NE(text.find(free), std::string::npos);
  text.replace(text.find(free), free.size(), "");
  c.file = (dir / "humanoid_fixed.xml").string();
  std::ofstream(c.file) << text;
  const Figures f = compare(c, 4);
  expect_agreement(f);
}

TEST(MujocoReference, UrdfAtlasFromDartDoc) {
  Case c{"atlas_v3_no_head.urdf", "/usr/share/doc/dart/data/sdf/atlas/atlas_v3_no_head.urdf", "urdf"};
  c.q_spread = 0.5;
  const Figures f = compare(c, 4);
  expect_agreement(f);
}

TEST(MujocoReference, MjcfTendonArmFromMujocoSamples) {
  Case c{"arm26.xml", kSamples + "/tendon_arm/arm26.xml", "mjcf"};
  const Figures f = compare(c);
  expect_agreement(f);
}


// Rigid stops against MuJoCo's soft limits (docs/joint-limits.md). The KR5 falls from its
// zero pose for 5 s, both on RK4 at 1 ms, joint limits on in both (MuJoCo's default
// solref 0.02 s, solimp 0.9 0.95: a limit is a stiff damped spring that acts once the
// joint is past it) and contact off. MuJoCo's joints pass their limits by up to a tenth
// of a radian and more, tvsim's never (their impacts are rigid, e = 0 from the URDF).
// With TVSIM_FIGURE_DIR set, both trajectories are written there as run directories for
// `tvsim plot` (the figure of docs/joint-limits.md).
void write_run(const fs::path& dir, const std::vector<std::string>& names, const std::vector<std::vector<double>>& rows) {
  fs::create_directories(dir);
  std::ofstream csv(dir / "log.csv");
  csv.precision(17);
  csv << "time";
  for (const auto& n : names) csv << "," << n;
  csv << "\n";
  for (const auto& r : rows) {
    for (size_t k = 0; k < r.size(); ++k) csv << (k ? "," : "") << r[k];
    csv << "\n";
  }
  std::ofstream cols(dir / "log_columns.json");
  cols << "{\"columns\": [{\"name\": \"time\", \"unit\": \"s\", \"description\": \"simulated time\"}";
  for (const auto& n : names) cols << ", {\"name\": \"" << n << "\", \"unit\": \"rad\", \"description\": \"joint position\"}";
  cols << "]}\n";
  std::ofstream(dir / "manifest.json") << "{\"plots\": []}\n";
}

TEST(MujocoReference, UrdfKukaKr5RigidStopsAgainstMujocoSoftLimits) {
  Case c{"kr5.urdf", kDart + "/KR5/KR5 sixx R650.urdf", "urdf"};
  const fs::path tmp = fs::temp_directory_path() / ("tvsim_import_limits_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  char err[1000] = "";
  std::unique_ptr<mjModel, MjDeleter> m(mj_loadXML(mujoco_urdf(c, tmp).c_str(), nullptr, err, sizeof err));
  ASSERT_TRUE(m) << err;
  m->opt.disableflags |= mjDSBL_CONTACT;
  m->opt.integrator = mjINT_RK4;
  m->opt.timestep = 1e-3;
  set_exact_urdf_inertias(c.file, m.get());
  std::unique_ptr<mjData, MjDeleter> d(mj_makeData(m.get()));
  ModelImportRequest rq;
  rq.file = c.file;
  rq.format = "urdf";
  rq.name = "kr5";
  rq.fixed_base = true;
  SceneSpec scene;
  scene.physics.dt = 1e-3;
  scene.physics.integrator = Integrator::Rk4;
  scene.physics.gravity = Vec3(m->opt.gravity[0], m->opt.gravity[1], m->opt.gravity[2]);
  scene.bodies.push_back(import_model(rq).body);
  auto world = make_bullet_world(scene);
  Plant& p = *world->plants().front();
  const std::vector<std::string> names = p.joint_names();
  const int n = int(names.size());
  std::vector<int> jnt(size_t(n), -1);
  for (int j = 0; j < n; ++j)
    for (int k = 0; k < m->njnt; ++k)
      if (const char* jn = mj_id2name(m.get(), mjOBJ_JOINT, k); jn && import_detail::clean_name(jn) == names[size_t(j)])
        jnt[size_t(j)] = k;
  std::vector<double> over_mj(static_cast<size_t>(n), 0.0), over_tv(static_cast<size_t>(n), 0.0), lo(static_cast<size_t>(n)), hi(static_cast<size_t>(n));
  for (int j = 0; j < n; ++j) {
    ASSERT_GE(jnt[size_t(j)], 0);
    ASSERT_TRUE(m->jnt_limited[jnt[size_t(j)]]) << names[size_t(j)];
    lo[size_t(j)] = m->jnt_range[2 * jnt[size_t(j)]];
    hi[size_t(j)] = m->jnt_range[2 * jnt[size_t(j)] + 1];
  }
  std::vector<std::vector<double>> rows_tv, rows_mj;
  for (int k = 0; k < 5000; ++k) {
    mj_step(m.get(), d.get());
    world->step(1e-3);
    const VecX q = p.q();
    std::vector<double> rt{world->time()}, rm{d->time};
    for (int j = 0; j < n; ++j) {
      const double qm = d->qpos[m->jnt_qposadr[jnt[size_t(j)]]];
      over_mj[size_t(j)] = std::max({over_mj[size_t(j)], lo[size_t(j)] - qm, qm - hi[size_t(j)]});
      over_tv[size_t(j)] = std::max({over_tv[size_t(j)], lo[size_t(j)] - q[j], q[j] - hi[size_t(j)]});
      rt.push_back(q[j]);
      rm.push_back(qm);
    }
    for (int j = 0; j < n; ++j) {  // the limits, for the figure
      rt.push_back(hi[size_t(j)]);
      rm.push_back(hi[size_t(j)]);
    }
    rows_tv.push_back(rt);
    rows_mj.push_back(rm);
  }
  std::printf("| joint | lower [rad] | upper [rad] | MuJoCo past its limit [rad] | tvsim past its stop [rad] |\n"
              "|---|---|---|---|---|\n");
  double worst_mj = 0.0, worst_tv = 0.0;
  for (int j = 0; j < n; ++j) {
    std::printf("| %s | %.4f | %.4f | %.3f | %.1g |\n", names[size_t(j)].c_str(), lo[size_t(j)], hi[size_t(j)],
                over_mj[size_t(j)], over_tv[size_t(j)]);
    worst_mj = std::max(worst_mj, over_mj[size_t(j)]);
    worst_tv = std::max(worst_tv, over_tv[size_t(j)]);
  }
  {
    // The figure of docs/joint-limits.md, as its `tvsim plot` command makes it.
    const char* env = std::getenv("TVSIM_FIGURE_DIR");
    const fs::path dir = env ? fs::path(env) : tmp / "figure";
    std::vector<std::string> cols;
    for (const auto& nm : names) cols.push_back("kr5." + nm + ".q");
    for (const auto& nm : names) cols.push_back("kr5." + nm + ".upper");
    write_run(dir / "tvsim_rigid_stops", cols, rows_tv);
    write_run(dir / "mujoco_soft_limits", cols, rows_mj);
    PlotRequest rq2;
    rq2.channels = {"kr5.wrist_pitch.*"};
    rq2.title = "KR5 wrist pitch: rigid stop (tvsim) and soft limit (MuJoCo) at 2.0944 rad";
    rq2.window = Range{0.0, 2.1};
    rq2.width = 1400;
    rq2.height = 700;
    rq2.out_dir = (dir / "plots").string();
    const auto files = plot_runs({(dir / "tvsim_rigid_stops").string(), (dir / "mujoco_soft_limits").string()}, rq2);
    ASSERT_EQ(files.size(), 1u);
    EXPECT_TRUE(fs::exists(files.front()));
  }
  EXPECT_GT(worst_mj, 0.05);   // MuJoCo's soft limits let the falling arm through
  EXPECT_LE(worst_tv, 1e-11);  // tvsim's stops hold
}

}  // namespace
}  // namespace tvsim
#endif  // TVSIM_HAVE_MUJOCO
