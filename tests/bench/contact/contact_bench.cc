// tvsim contact benchmark: the pour of scenes/pouring_particles.xml (a two-link arm
// tilting an open box of 200 spheres of 8 mm, 10 s at dt = 1 ms) run, in one process,
//   - by tvsim from the scene file (Simulation::run: step bus, the computed-torque
//     controller every 2 ms, logging every 10th step to a CSV, as `tvsim run` does);
//   - by raw Bullet (the same btMultiBodyDynamicsWorld with the scene's <physics> solver
//     settings, and at Bullet's defaults: the same arm,
//     container, ground and spheres built by hand, the same computed-torque law on the
//     dry arm's closed-form dynamics, no outputs);
//   - by MuJoCo 2.2.2 (the same model written in MJCF, the same law, its defaults:
//     Euler, Newton solver, pyramidal cones; and with its CG solver), when libmujoco-dev
//     is installed.
// It prints the cost per step of each, tvsim's ratio to each, and the spilled mass over
// time (the particles counted outside the box's inner region every second).
// The spheres' contact parameters: Bullet multiplies the two friction coefficients
// (sphere 0.3 x wall or ground 0.5 = 0.15, sphere-sphere 0.09); MuJoCo takes the larger,
// so its geoms all get 0.15 (sphere-sphere is then 0.15 there, not 0.09).
//
// Usage: tvsim_contact_bench [--duration S] [--scene FILE]
//            all three engines; --scene runs another scene for tvsim (a variant of the
//            pour with other solver or sleeping settings), the baselines stay at defaults
//        tvsim_contact_bench --spread N [--duration S] [--scene FILE]
//            the spill of N tvsim runs whose initial joint-1 angle differs by k * 1e-9 rad
//            (k = 0..N-1): the spread that the smallest perturbations give
//        tvsim_contact_bench --only tvsim|raw|raw-defaults|mujoco|mujoco-cg|mujoco-pgs [--duration S] [--scene FILE]
//            one engine only (raw: with the scene's solver settings; raw-defaults: Bullet's;
//            mujoco-cg, mujoco-pgs: MuJoCo with its CG or PGS solver instead of Newton),
//            for profilers: under valgrind --tool=callgrind --instr-atstart=no only the
//            stepping loop is counted (Ir / steps is the cost of a step)
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <time.h>
#include <valgrind/callgrind.h>

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <BulletCollision/NarrowPhaseCollision/btPersistentManifold.h>
#include <btBulletDynamicsCommon.h>

#ifdef TVSIM_HAVE_MUJOCO
#include <mujoco/mujoco.h>
#endif

#include "controllers/builtin.h"
#include "engine/scene/load.h"
#include "engine/sim/simulation.h"
#include "engine/spec/spec.h"

using namespace tvsim;
// The machine is shared: costs are this thread's CPU time, which other processes' load
// changes much less than the wall time.
struct Clock {
  using duration = std::chrono::nanoseconds;
  using time_point = std::chrono::time_point<Clock, duration>;
  static time_point now() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return time_point(duration(std::int64_t(ts.tv_sec) * 1000000000 + ts.tv_nsec));
  }
};

namespace {

const std::filesystem::path kRoot = TVSIM_SOURCE_DIR;  // the repository (set by CMake)

// ------------------------------------------------------------ the pour (the scene's numbers)
constexpr double kDt = 1e-3, kCtlPeriod = 2e-3, kG = 9.81;
constexpr double kM1 = 4, kLc1 = 0.3, kI1 = 0.12, kL1 = 0.6;  // link 1: mass, COM, inertia about the joint axis
constexpr double kM2 = 2, kLc2 = 0.25, kI2 = 0.04;            // link 2
constexpr double kVisc = 0.05;                                  // both joints [N m s/rad]
constexpr double kKp = 400, kKd = 40;
const double kQ0[2] = {M_PI / 4, -M_PI / 4};
constexpr double kRadius = 0.008, kDensity = 1000, kCount = 200;
constexpr double kFriction = 0.15;  // the combined sphere-wall coefficient (see the header)
// The box's inner region, link-2 frame: bottom centre, inner size.
constexpr double kBoxX = 0.5, kInnerX = 0.1, kInnerY = 0.1, kInnerZ = 0.12;
// The box's walls: centre (link-2 frame) and full size.
struct Wall { double p[3], s[3]; };
const Wall kWalls[5] = {{{0.5, 0, -0.005}, {0.12, 0.12, 0.01}},
                        {{0.555, 0, 0.06}, {0.01, 0.12, 0.13}},
                        {{0.445, 0, 0.06}, {0.01, 0.12, 0.13}},
                        {{0.5, 0.055, 0.06}, {0.1, 0.01, 0.13}},
                        {{0.5, -0.055, 0.06}, {0.1, 0.01, 0.13}}};

double sphere_mass() { return kDensity * 4.0 / 3.0 * M_PI * kRadius * kRadius * kRadius; }

// The reference of the scene's controller: q_d = offset + amplitude sin(2 pi f t + phase).
void reference(double t, double q[2], double qd[2], double qdd[2]) {
  const double w = 2 * M_PI * 0.1, a = w * t + M_PI / 2;
  q[0] = M_PI / 4, qd[0] = 0, qdd[0] = 0;
  q[1] = -1.5353981633974483 + 0.75 * std::sin(a);
  qd[1] = 0.75 * w * std::cos(a);
  qdd[1] = -0.75 * w * w * std::sin(a);
}

// Computed torque on the dry arm's closed-form dynamics (planar, joint axes along -y, so
// q = 0 is horizontal and positive q lifts): tau = M (qdd_d - Kd e_dot - Kp e) + C qd + G + b qd.
void computed_torque(double t, const double q[2], const double qd[2], double tau[2]) {
  double qr[2], qdr[2], qddr[2];
  reference(t, qr, qdr, qddr);
  double a[2];
  for (int i = 0; i < 2; ++i) a[i] = qddr[i] - kKd * (qd[i] - qdr[i]) - kKp * (q[i] - qr[i]);
  const double c2 = std::cos(q[1]), s2 = std::sin(q[1]), h = kM2 * kL1 * kLc2;
  const double m11 = kI1 + kM1 * kLc1 * kLc1 + kI2 + kM2 * (kL1 * kL1 + kLc2 * kLc2 + 2 * kL1 * kLc2 * c2);
  const double m12 = kI2 + kM2 * (kLc2 * kLc2 + kL1 * kLc2 * c2), m22 = kI2 + kM2 * kLc2 * kLc2;
  const double b1 = -h * s2 * (2 * qd[0] * qd[1] + qd[1] * qd[1]), b2 = h * s2 * qd[0] * qd[0];
  const double g1 = kG * (kM1 * kLc1 * std::cos(q[0]) + kM2 * (kL1 * std::cos(q[0]) + kLc2 * std::cos(q[0] + q[1])));
  const double g2 = kG * kM2 * kLc2 * std::cos(q[0] + q[1]);
  tau[0] = m11 * a[0] + m12 * a[1] + b1 + g1 + kVisc * qd[0];
  tau[1] = m12 * a[0] + m22 * a[1] + b2 + g2 + kVisc * qd[1];
}

// Link 2's frame (origin at joint 2, x along the link) in the world at q.
void link2_frame(const double q[2], double origin[3], double& theta) {
  origin[0] = kL1 * std::cos(q[0]);
  origin[1] = 0;
  origin[2] = 1.0 + kL1 * std::sin(q[0]);
  theta = q[0] + q[1];
}

bool inside_box(const double q[2], const double p[3]) {
  double o[3], th;
  link2_frame(q, o, th);
  const double d[3] = {p[0] - o[0], p[1] - o[1], p[2] - o[2]};
  const double lx = d[0] * std::cos(th) + d[2] * std::sin(th) - kBoxX, ly = d[1];
  const double lz = -d[0] * std::sin(th) + d[2] * std::cos(th);
  return std::abs(lx) <= 0.5 * kInnerX && std::abs(ly) <= 0.5 * kInnerY && lz >= 0 && lz <= kInnerZ;
}

// The particle effector's lattice (engine/physics/effectors/particles.cc), in world
// coordinates at the initial pose (link 2 is then level: q1 + q2 = 0).
std::vector<std::array<double, 3>> lattice() {
  const double a = 2.05 * kRadius;
  const int nx = int(std::floor((kInnerX - 2 * kRadius) / a)) + 1, ny = int(std::floor((kInnerY - 2 * kRadius) / a)) + 1;
  const double x0 = -0.5 * (nx - 1) * a, y0 = -0.5 * (ny - 1) * a;
  double o[3], th;
  link2_frame(kQ0, o, th);
  std::vector<std::array<double, 3>> out;
  for (int i = 0; i < int(kCount); ++i) {
    const int iz = i / (nx * ny), r = i % (nx * ny);
    out.push_back({o[0] + kBoxX + x0 + (r % nx) * a, o[1] + y0 + (r / nx) * a, o[2] + kRadius * 1.01 + iz * a});
  }
  return out;
}

// The spill: particles outside the box at t = 1, 2, ... s, as mass [g].
struct Result {
  std::string what;
  double seconds = 0;  // CPU time of the stepping loop
  long steps = 0;
  std::vector<double> spilled_g;
  double us_per_step() const { return steps > 0 ? 1e6 * seconds / double(steps) : 0.0; }
};

// ------------------------------------------------------------------ raw Bullet
// The scene's broadphase (<physics broadphase>), or Bullet's default tree.
std::unique_ptr<btBroadphaseInterface> make_broadphase(const PhysicsSpec& ph, bool defaults) {
  if (defaults || ph.broadphase == Broadphase::Tree) return std::make_unique<btDbvtBroadphase>();
  const btScalar e = ph.broadphase_extent;
  return std::make_unique<bt32BitAxisSweep3>(btVector3(-e, -e, -e), btVector3(e, e, e), (unsigned int)(kCount) + 16, nullptr, true);
}

struct RawPour {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  std::unique_ptr<btBroadphaseInterface> broadphase;
  btMultiBodyConstraintSolver solver;
  btMultiBodyDynamicsWorld world{&dispatcher, broadphase.get(), &solver, &config};
  std::unique_ptr<btMultiBody> mb;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::unique_ptr<btCompoundShape> box;
  std::unique_ptr<btMultiBodyLinkCollider> collider;
  std::unique_ptr<btCollisionObject> ground;
  std::unique_ptr<btSphereShape> sphere;
  std::vector<std::unique_ptr<btRigidBody>> bodies;

  // Bullet's own knobs for the scene's settings: the broadphase margin is the global
  // gContactBreakingThreshold (restored afterwards), the iterations the solver info's.
  RawPour(const SceneSpec& spec, bool defaults)
      : broadphase(make_broadphase(spec.physics, defaults)), saved_threshold(gContactBreakingThreshold) {
    const PhysicsSpec& ph = spec.physics;
    bool sleep = false;
    double sleep_speed = 0.01, sleep_rate = 1.0;
    for (const auto& el : spec.elements)
      if (el.kind == "particles" && !defaults) {
        sleep = el.params.boolean("sleep", false);
        sleep_speed = el.params.positive("sleep_speed", sleep_speed);
        sleep_rate = el.params.positive("sleep_rate", sleep_rate);
      }
    if (!defaults) {
      gContactBreakingThreshold = ph.broadphase_margin;
      world.getSolverInfo().m_numIterations = ph.solver_iterations;
    }
    world.setGravity(btVector3(0, 0, -kG));
    mb = std::make_unique<btMultiBody>(2, 1.0, btVector3(1, 1, 1), true, false);
    const btVector3 axis(0, -1, 0);
    mb->setupRevolute(0, kM1, btVector3(0.01, kI1, kI1), -1, btQuaternion::getIdentity(), axis, btVector3(0, 0, 0),
                      btVector3(kLc1, 0, 0), true);
    mb->setupRevolute(1, kM2, btVector3(0.005, kI2, kI2), 0, btQuaternion::getIdentity(), axis,
                      btVector3(kL1 - kLc1, 0, 0), btVector3(kLc2, 0, 0), true);
    mb->finalizeMultiDof();
    mb->setBasePos(btVector3(0, 0, 1));
    mb->setLinearDamping(0);
    mb->setAngularDamping(0);
    mb->setCanSleep(false);
    mb->setMaxCoordinateVelocity(1e4);
    mb->setMaxAppliedImpulse(1e30);
    mb->setHasSelfCollision(false);
    mb->setJointPos(0, kQ0[0]);
    mb->setJointPos(1, kQ0[1]);
    world.addMultiBody(mb.get());
    btAlignedObjectArray<btQuaternion> wq;
    btAlignedObjectArray<btVector3> wp;
    mb->forwardKinematics(wq, wp);
    // The box on link 2, in its COM frame (kLc2 along x from the joint).
    box = std::make_unique<btCompoundShape>();
    for (const Wall& w : kWalls) {
      shapes.push_back(std::make_unique<btBoxShape>(btVector3(0.5 * w.s[0], 0.5 * w.s[1], 0.5 * w.s[2])));
      btTransform tr;
      tr.setIdentity();
      tr.setOrigin(btVector3(w.p[0] - kLc2, w.p[1], w.p[2]));
      box->addChildShape(tr, shapes.back().get());
    }
    collider = std::make_unique<btMultiBodyLinkCollider>(mb.get(), 1);
    collider->setCollisionShape(box.get());
    double o[3], th;
    link2_frame(kQ0, o, th);
    btTransform X;
    X.setIdentity();
    X.setOrigin(btVector3(o[0] + kLc2, o[1], o[2]));  // link 2 is level at q0
    collider->setWorldTransform(X);
    collider->setFriction(0.5);
    world.addCollisionObject(collider.get(), int(btBroadphaseProxy::DefaultFilter), int(btBroadphaseProxy::AllFilter));
    mb->getLink(1).m_collider = collider.get();
    shapes.push_back(std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), 0.0));
    ground = std::make_unique<btCollisionObject>();
    ground->setCollisionShape(shapes.back().get());
    ground->setFriction(0.5);
    world.addCollisionObject(ground.get(), int(btBroadphaseProxy::StaticFilter),
                             int(btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter));
    sphere = std::make_unique<btSphereShape>(kRadius);
    const double m = sphere_mass();
    btVector3 inertia;
    sphere->calculateLocalInertia(m, inertia);
    for (const auto& p : lattice()) {
      btRigidBody::btRigidBodyConstructionInfo info(m, nullptr, sphere.get(), inertia);
      info.m_startWorldTransform.setIdentity();
      info.m_startWorldTransform.setOrigin(btVector3(p[0], p[1], p[2]));
      info.m_friction = 0.3;
      info.m_restitution = 0;
      bodies.push_back(std::make_unique<btRigidBody>(info));
      if (sleep) bodies.back()->setSleepingThresholds(sleep_speed, sleep_rate);
      else bodies.back()->setActivationState(DISABLE_DEACTIVATION);
      world.addRigidBody(bodies.back().get());
    }
  }
  btScalar saved_threshold;
  ~RawPour() {
    gContactBreakingThreshold = saved_threshold;
    for (auto& b : bodies) world.removeRigidBody(b.get());
    world.removeCollisionObject(ground.get());
    world.removeCollisionObject(collider.get());
    world.removeMultiBody(mb.get());
  }
  long spilled() const {
    const double q[2] = {mb->getJointPos(0), mb->getJointPos(1)};
    long n = 0;
    for (const auto& b : bodies) {
      const btVector3& o = b->getWorldTransform().getOrigin();
      const double p[3] = {o.x(), o.y(), o.z()};
      n += !inside_box(q, p);
    }
    return n;
  }
};

Result run_raw(const SceneSpec& ph, bool defaults, double duration, bool instrument) {
  RawPour r(ph, defaults);
  Result out{defaults ? "raw Bullet 3.24, its defaults" : "raw Bullet 3.24, the scene's settings", 0,
             std::lround(duration / kDt), {}};
  const long every = std::lround(kCtlPeriod / kDt), per_s = std::lround(1.0 / kDt);
  double tau[2] = {0, 0};
  if (instrument) CALLGRIND_START_INSTRUMENTATION;
  const auto t0 = Clock::now();
  double busy = 0;
  for (long k = 0; k < out.steps; ++k) {
    const double q[2] = {r.mb->getJointPos(0), r.mb->getJointPos(1)}, qd[2] = {r.mb->getJointVel(0), r.mb->getJointVel(1)};
    if (k % every == 0) computed_torque(double(k) * kDt, q, qd, tau);
    for (int j = 0; j < 2; ++j) r.mb->addJointTorque(j, tau[j] - kVisc * qd[j]);
    r.world.stepSimulation(kDt, 0, kDt);
    if ((k + 1) % per_s == 0) {
      const auto c0 = Clock::now();
      out.spilled_g.push_back(1e3 * sphere_mass() * double(r.spilled()));
      busy += std::chrono::duration<double>(Clock::now() - c0).count();
    }
  }
  out.seconds = std::chrono::duration<double>(Clock::now() - t0).count() - busy;
  if (instrument) CALLGRIND_STOP_INSTRUMENTATION;
  return out;
}

// ------------------------------------------------------------------ MuJoCo
#ifdef TVSIM_HAVE_MUJOCO
std::string mjcf(const std::string& solver) {
  std::ostringstream x;
  x.precision(17);
  x << "<mujoco model='pour'><option timestep='" << kDt << "' gravity='0 0 " << -kG << "' solver='" << solver << "'/>\n"
    << "<size nconmax='1000' njmax='4000'/>\n<default><geom friction='" << kFriction << " 0.005 0.0001'/></default>\n<worldbody>\n"
    << "<geom name='ground' type='plane' size='5 5 0.1'/>\n"
    << "<body name='l1' pos='0 0 1'><joint name='joint1' type='hinge' axis='0 -1 0' damping='" << kVisc << "'/>\n"
    << "<inertial pos='" << kLc1 << " 0 0' mass='" << kM1 << "' diaginertia='0.01 " << kI1 << " " << kI1 << "'/>\n"
    << "<body name='l2' pos='" << kL1 << " 0 0'><joint name='joint2' type='hinge' axis='0 -1 0' damping='" << kVisc
    << "'/>\n<inertial pos='" << kLc2 << " 0 0' mass='" << kM2 << "' diaginertia='0.005 " << kI2 << " " << kI2 << "'/>\n";
  for (const Wall& w : kWalls)
    x << "<geom type='box' pos='" << w.p[0] << " " << w.p[1] << " " << w.p[2] << "' size='" << 0.5 * w.s[0] << " "
      << 0.5 * w.s[1] << " " << 0.5 * w.s[2] << "'/>\n";
  x << "</body></body>\n";
  int i = 0;
  for (const auto& p : lattice())
    x << "<body name='p" << i++ << "' pos='" << p[0] << " " << p[1] << " " << p[2] << "'><freejoint/><geom type='sphere' size='"
      << kRadius << "' mass='" << sphere_mass() << "'/></body>\n";
  x << "</worldbody></mujoco>\n";
  return x.str();
}

// solver: MuJoCo's constraint solver, Newton (its default), CG or PGS.
Result run_mujoco(double duration, bool instrument, const std::string& solver = "Newton") {
  Result out{"MuJoCo 2.2.2 mj_step (Euler, " + solver + ")", 0, std::lround(duration / kDt), {}};
  const auto path = std::filesystem::temp_directory_path() / "tvsim_contact_bench.xml";
  std::ofstream(path) << mjcf(solver);
  char err[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof err);
  if (!m) {
    std::fprintf(stderr, "mujoco: %s\n", err);
    out.steps = 0;
    return out;
  }
  mjData* d = mj_makeData(m);
  d->qpos[0] = kQ0[0], d->qpos[1] = kQ0[1];
  mj_forward(m, d);
  const long every = std::lround(kCtlPeriod / kDt), per_s = std::lround(1.0 / kDt);
  double tau[2] = {0, 0}, busy = 0;
  if (instrument) CALLGRIND_START_INSTRUMENTATION;
  const auto t0 = Clock::now();
  for (long k = 0; k < out.steps; ++k) {
    if (k % every == 0) computed_torque(double(k) * kDt, d->qpos, d->qvel, tau);
    d->qfrc_applied[0] = tau[0] - kVisc * d->qvel[0];  // the joint damping is MuJoCo's own
    d->qfrc_applied[1] = tau[1] - kVisc * d->qvel[1];
    mj_step(m, d);
    if ((k + 1) % per_s == 0) {
      const auto c0 = Clock::now();
      long n = 0;
      for (int b = 0; b < int(kCount); ++b) n += !inside_box(d->qpos, d->qpos + 2 + 7 * b);
      out.spilled_g.push_back(1e3 * sphere_mass() * double(n));
      busy += std::chrono::duration<double>(Clock::now() - c0).count();
    }
  }
  out.seconds = std::chrono::duration<double>(Clock::now() - t0).count() - busy;
  if (instrument) CALLGRIND_STOP_INSTRUMENTATION;
  mj_deleteData(d);
  mj_deleteModel(m);
  return out;
}
#endif

// ------------------------------------------------------------------ tvsim
Result run_tvsim(const std::string& scene, double duration, double dq0, bool instrument) {
  SceneSpec spec = load_scene(scene);
  spec.physics.duration = duration;
  spec.bodies.at(0).links.at(0).joint.q0 += dq0;
  ControllerRegistry reg;
  register_builtin_controllers(reg);
  RunOptions o;
  o.quiet = true;
  o.frames = false;
  o.out_dir = (std::filesystem::temp_directory_path() / "tvsim_contact_bench").string();
  o.overwrite = true;  // the previous figure's run (this benchmark's own directory)
  Result out{"tvsim (scene, controller, log)", 0, 0, {}};
  Simulation sim(spec, o, &reg);
  const Channel* inside = sim.channels().find(spec.bodies[0].name + ".water.inside");
  if (!inside) throw std::runtime_error("the scene has no <particles name=\"water\">");
  const double total = inside->get();
  double busy = 0;
  sim.bus().subscribe("bench", Phase::PostStep, 1.0, [&](const StepInfo&) {
    const auto c0 = Clock::now();
    out.spilled_g.push_back(1e3 * sphere_mass() * (total - inside->get()));
    busy += std::chrono::duration<double>(Clock::now() - c0).count();
  });
  if (instrument) CALLGRIND_START_INSTRUMENTATION;
  const auto t0 = Clock::now();
  RunResult r = sim.run();
  out.seconds = std::chrono::duration<double>(Clock::now() - t0).count() - busy;
  if (instrument) CALLGRIND_STOP_INSTRUMENTATION;
  if (r.status != RunStatus::Done) std::fprintf(stderr, "tvsim: %s\n", r.reason.c_str());
  out.steps = r.steps;
  return out;
}

std::string spill_text(const Result& r) {
  std::string s;
  char b[32];
  for (double g : r.spilled_g) std::snprintf(b, sizeof b, " %5.1f", g), s += b;
  return s;
}

void print(const Result& r, const Result* tv) {
  std::printf("  %-40s %8.3f ms/step %6.2fx realtime", r.what.c_str(), 1e-3 * r.us_per_step(),
              r.us_per_step() > 0 ? 1e6 * kDt / r.us_per_step() : 0.0);
  if (tv && tv != &r && r.us_per_step() > 0) std::printf("   tvsim / this: %.3f", tv->us_per_step() / r.us_per_step());
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // each figure as soon as it is measured
  double duration = 10.0;
  std::string scene = (kRoot / "scenes/pouring_particles.xml").string(), only;
  int spread = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--duration" && i + 1 < argc) duration = std::atof(argv[++i]);
    else if (a == "--scene" && i + 1 < argc) scene = argv[++i];
    else if (a == "--only" && i + 1 < argc) only = argv[++i];
    else if (a == "--spread" && i + 1 < argc) spread = std::atoi(argv[++i]);
    else {
      std::fprintf(stderr, "usage: tvsim_contact_bench [--duration S] [--scene FILE] [--spread N | --only "
                           "tvsim|raw|raw-defaults|mujoco|mujoco-cg|mujoco-pgs]\n");
      return 2;
    }
  }
  try {
    if (!only.empty()) {
      Result r;
      if (only == "tvsim") r = run_tvsim(scene, duration, 0.0, true);
      else if (only == "raw") r = run_raw(load_scene(scene), false, duration, true);
      else if (only == "raw-defaults") r = run_raw(load_scene(scene), true, duration, true);
#ifdef TVSIM_HAVE_MUJOCO
      else if (only == "mujoco") r = run_mujoco(duration, true);
      else if (only == "mujoco-cg") r = run_mujoco(duration, true, "CG");
      else if (only == "mujoco-pgs") r = run_mujoco(duration, true, "PGS");
#endif
      else {
        std::fprintf(stderr, "--only: expected tvsim, raw, raw-defaults, mujoco, mujoco-cg or mujoco-pgs, got '%s'\n",
                     only.c_str());
        return 2;
      }
      print(r, nullptr);
      std::printf("  spilled [g] at 1, 2, ... s:%s\n", spill_text(r).c_str());
      return 0;
    }
    if (spread > 0) {
      std::printf("spill spread: %s, %g s, joint-1 q0 + k * 1e-9 rad; spilled [g] at 1, 2, ... s\n", scene.c_str(), duration);
      for (int k = 0; k < spread; ++k) {
        Result r = run_tvsim(scene, duration, 1e-9 * k, false);
        std::printf("  k = %d  %7.3f ms/step  %s\n", k, 1e-3 * r.us_per_step(), spill_text(r).c_str());
        std::fflush(stdout);
      }
      return 0;
    }
    std::printf("contact benchmark: the pour of %s, %g s at dt = %g s, %d spheres\n", scene.c_str(), duration, kDt,
                int(kCount));
    std::vector<Result> rs;
    rs.push_back(run_tvsim(scene, duration, 0.0, false));
    print(rs.back(), nullptr);
    const SceneSpec sc = load_scene(scene);
    std::printf("  the scene's settings: broadphase %s, broadphase_margin %g m, solver_iterations %d\n",
                sc.physics.broadphase == Broadphase::Sweep ? "sweep" : "tree", sc.physics.broadphase_margin,
                sc.physics.solver_iterations);
    rs.push_back(run_raw(sc, false, duration, false));
    rs.push_back(run_raw(sc, true, duration, false));
#ifdef TVSIM_HAVE_MUJOCO
    rs.push_back(run_mujoco(duration, false));
    rs.push_back(run_mujoco(duration, false, "CG"));  // the fastest of its solvers on this model (PGS: 3x slower)
#endif
    for (const auto& r : rs) print(r, &rs[0]);
    std::printf("  spilled [g] at 1, 2, ... s:\n");
    for (const auto& r : rs) std::printf("  %-40s%s\n", r.what.c_str(), spill_text(r).c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
