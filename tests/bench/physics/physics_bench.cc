// tvsim physics benchmark: prints, measured in one run on this machine,
//   - steps/s of the two-link arm and the tumbling body stepped by raw Bullet
//     (btMultiBodyDynamicsWorld::stepSimulation, the same forces) and through tvsim
//     (step bus, a controller, logging every 10th step to a CSV) with the same stepper,
//     the two interleaved round by round: the ratio is tvsim's overhead (the steps alone,
//     and the whole run with its start-up and files);
//   - tvsim's accurate integrators (RK4, Dopri5) per step cost and error against a
//     reference (closed-form ODE, RK4 at 1e-5 s);
//   - MuJoCo 2.2.2's RK4 on the same systems (when libmujoco-dev is installed), and on a
//     spacecraft with a pendulum and a spring slosh mode built the same in both;
//   - imported robots (MuJoCo's humanoid, fixed and floating, at 5 ms; DART's WAM and
//     DRC-Hubo at 1 ms): tvsim's own articulated-body pass, Bullet's pass and MuJoCo.
// Each figure is the best of several repetitions.
//
// Usage: tvsim_physics_bench [--quick]
//        tvsim_physics_bench --only raw-arm|tvsim-arm|tvsim-arm-rk4|raw-body|tvsim-body|tvsim-body-rk4|bullet-arm-rk4-bare|
//                                   tvsim-arm-rk4-bare|tvsim-slosh-rk4|mujoco-arm|mujoco-body|mujoco-slosh|
//                                   tvsim-robot-K|bullet-robot-K|mujoco-robot-K  (K: 0 humanoid fixed,
//                                   1 humanoid floating, 2 WAM, 3 DRC-Hubo; tvsim's own pass or Bullet's)
//            one run only, for profilers: under
//            valgrind --tool=callgrind --instr-atstart=no only the stepping loop (raw) or
//            Simulation::run (tvsim) is counted, so Ir / steps is the cost of a step (tvsim's
//            with its start-up: the run directory, manifest and log files);
//        tvsim_physics_bench --only MODE --duration S
//            the same over S seconds of simulated time (arm and body modes): the difference
//            of two durations is the cost of the steps alone;
//        tvsim_physics_bench --overhead [rounds]
//            the Bullet stepper against raw stepSimulation only (wall and thread CPU time);
//        tvsim_physics_bench --robots [repetitions]
//            the imported robots only;
//        tvsim_physics_bench --render [duration_s]
//            the cost of rendering as a fraction of a run: scenes/spacecraft_slosh.xml
//            (default 20 s of its 150 s) with its camera every 0.05 s of simulated time,
//            against the same run without frames (wall and process CPU time).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <algorithm>
#include <functional>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include <time.h>
#include <valgrind/callgrind.h>

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <btBulletDynamicsCommon.h>

#ifdef TVSIM_HAVE_MUJOCO
#include <mujoco/mujoco.h>
#include <tinyxml2.h>
#endif

#include <fmt/format.h>

#include "controllers/builtin.h"
#include "engine/render/recorder.h"
#include "engine/scene/load.h"
#include "engine/spec/spec.h"
#include "engine/import/common.h"
#include "engine/import/import.h"
#include "engine/physics/bullet_plant.h"
#include "engine/physics/bullet_world.h"
#include "engine/sim/simulation.h"

using namespace tvsim;
using Clock = std::chrono::steady_clock;

namespace {

// ------------------------------------------------------------------ the systems
// Two-link arm of seed 001: m1 = 2 kg, lc1 = 0.5 m, I1 = 1.5; l1 = 1 m; m2 = 1 kg,
// lc2 = 0.3 m, I2 = 0.31 kg m^2 give p1 = 3.4, p2 = 0.4, p3 = 0.3 kg m^2. Horizontal
// (joint axes along gravity). Joint 2: u2 = 4 N m against viscous friction 0.2 N m s.
constexpr double kU2 = 4.0, kVisc2 = 0.2, kArmTime = 5.0;
// Tumbling body: inertia diag(10, 15, 20) kg m^2, w0 = (0.1, 2, 0.05) rad/s (near the
// intermediate axis), torque-free, 100 s.
const Vec3 kBodyI(10, 15, 20), kBodyW0(0.1, 2, 0.05);
constexpr double kBodyTime = 100.0;

Eigen::Vector4d arm_rhs(const Eigen::Vector4d& x) {
  const double p1 = 3.4, p2 = 0.4, p3 = 0.3;
  const double c2 = std::cos(x[1]), s2 = std::sin(x[1]);
  Eigen::Matrix2d M, C;
  M << p1 + 2 * p3 * c2, p2 + p3 * c2, p2 + p3 * c2, p2;
  C << -p3 * x[3] * s2, -p3 * (x[2] + x[3]) * s2, p3 * x[2] * s2, 0;
  Eigen::Vector2d qd(x[2], x[3]);
  Eigen::Vector2d u(0.0, kU2 - kVisc2 * x[3]);
  Eigen::Vector2d qdd = M.ldlt().solve(u - C * qd);
  return {x[2], x[3], qdd[0], qdd[1]};
}

Eigen::Vector2d arm_reference() {
  Eigen::Vector4d x = Eigen::Vector4d::Zero();
  const double h = 1e-5;
  const long n = std::lround(kArmTime / h);
  for (long i = 0; i < n; ++i) {
    Eigen::Vector4d k1 = arm_rhs(x), k2 = arm_rhs(x + 0.5 * h * k1), k3 = arm_rhs(x + 0.5 * h * k2),
                    k4 = arm_rhs(x + h * k3);
    x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return {x[0], x[1]};
}

SceneSpec arm_scene(Integrator integ, double dt, double duration) {
  SceneSpec s;
  s.file = "<bench:two_link>";
  s.physics.dt = dt;
  s.physics.duration = duration;
  s.physics.integrator = integ;
  MultibodySpec b;
  b.name = "arm";
  b.fixed_base = true;
  b.base_inertial.mass = 10.0;
  LinkSpec l1;
  l1.name = "l1";
  l1.joint.name = "q1";
  l1.joint.axis = Vec3::UnitZ();
  l1.inertial.mass = 2.0;
  l1.inertial.com = Vec3(0.5, 0, 0);
  l1.inertial.inertia = Vec3(1.0, 1.0, 1.5).asDiagonal();
  LinkSpec l2;
  l2.name = "l2";
  l2.parent = 0;
  l2.joint.name = "q2";
  l2.joint.origin.p = Vec3(1.0, 0, 0);
  l2.joint.axis = Vec3::UnitZ();
  l2.joint.viscous = kVisc2;
  l2.inertial.mass = 1.0;
  l2.inertial.com = Vec3(0.3, 0, 0);
  l2.inertial.inertia = Vec3(0.2, 0.2, 0.31).asDiagonal();
  b.links = {l1, l2};
  s.bodies.push_back(b);
  LoadSpec u2;
  u2.name = "u2";
  u2.kind = LoadSpec::Kind::JointTorque;
  u2.body = "arm";
  u2.link = "l2";
  u2.f.offset = VecX::Constant(1, kU2);
  s.loads.push_back(u2);
  return s;
}

// A joint-1 PD that holds q1 near 0 (its torque is tiny: the trajectory error is the
// same as without it to well below the figures printed).
void add_controller(SceneSpec& s) {
  ControllerSpec c;
  c.name = "ctl";
  c.type = "pd";
  c.body = "arm";
  c.period = s.physics.dt;
  c.params = ParamMap("controller", {});
  c.params.set("Kp", {"0", {}});
  c.params.set("Kd", {"0", {}});
  c.params.set("joints", {"1", {}});
  s.controllers.push_back(c);
  s.log.decimation = 10;
}

SceneSpec body_scene(Integrator integ, double dt, double duration) {
  SceneSpec s;
  s.file = "<bench:tumbling_body>";
  s.physics.dt = dt;
  s.physics.duration = duration;
  s.physics.gravity = Vec3::Zero();
  s.physics.integrator = integ;
  MultibodySpec b;
  b.name = "body";
  b.fixed_base = false;
  b.base_inertial.mass = 1.0;
  b.base_inertial.inertia = kBodyI.asDiagonal();
  b.base_angular_velocity = kBodyW0;
  s.bodies.push_back(b);
  return s;
}

// Spacecraft with two slosh modes, torque-free, no gravity, 10 s: a 150 kg hub (I =
// diag(30, 35, 25) kg m^2) tumbling at w0 = (0.05, 0.2, 0.1) rad/s (body axes); on it a
// pendulum slosh mode (spherical joint at (0, 0.45, 0) m, a 4.5 kg bob 0.1 m along -x,
// started 0.3 rad about z) and a spring slosh mode (prismatic along x at (0, -0.45, 0) m,
// 5 kg, k = 200 N/m, started 0.02 m out). No damping: energy and momentum are conserved,
// so the state after 10 s of a run is compared with a fine-step run.
constexpr double kScTime = 10.0, kBobMass = 4.5, kBobLength = 0.1, kSpringMass = 5.0, kSpringK = 200.0,
                 kSpringQ0 = 0.02, kBobAngle0 = 0.3, kBobInertia = 4e-5;
const Vec3 kScI(30, 35, 25), kScW0(0.05, 0.2, 0.1);

SceneSpec slosh_scene(Integrator integ, double dt, double duration) {
  SceneSpec s;
  s.file = "<bench:spacecraft_slosh>";
  s.physics.dt = dt;
  s.physics.duration = duration;
  s.physics.gravity = Vec3::Zero();
  s.physics.integrator = integ;
  MultibodySpec b;
  b.name = "sc";
  b.fixed_base = false;
  b.base_inertial.mass = 150.0;
  b.base_inertial.inertia = kScI.asDiagonal();
  b.base_angular_velocity = kScW0;
  LinkSpec p;
  p.name = "p";
  p.joint.name = "p";
  p.joint.type = JointType::Spherical;
  p.joint.actuated = false;
  p.joint.origin.p = Vec3(0, 0.45, 0);
  p.joint.q0_spherical = Quat(Eigen::AngleAxisd(kBobAngle0, Vec3::UnitZ()));
  p.inertial.mass = kBobMass;
  p.inertial.com = Vec3(-kBobLength, 0, 0);
  p.inertial.inertia = Mat3::Identity() * kBobInertia;
  LinkSpec k;
  k.name = "s";
  k.joint.name = "s";
  k.joint.type = JointType::Prismatic;
  k.joint.actuated = false;
  k.joint.axis = Vec3::UnitX();
  k.joint.origin.p = Vec3(0, -0.45, 0);
  k.joint.stiffness = kSpringK;
  k.joint.q0 = kSpringQ0;
  k.inertial.mass = kSpringMass;
  k.inertial.inertia = Mat3::Identity() * kBobInertia;
  b.links = {p, k};
  s.bodies.push_back(b);
  return s;
}

// The state compared: base position [m] and attitude, the pendulum's joint rotation, the
// spring's extension [m].
struct SloshState {
  Vec3 x = Vec3::Zero();
  Quat base = Quat::Identity(), bob = Quat::Identity();
  double spring = 0.0;
};
// Largest difference: rotation angles [rad] and lengths [m] side by side.
struct SloshError { double angle = 0.0, length = 0.0; };
SloshError slosh_error(const SloshState& a, const SloshState& b) {
  return {std::max(a.base.angularDistance(b.base), a.bob.angularDistance(b.bob)),
          std::max((a.x - b.x).cwiseAbs().maxCoeff(), std::fabs(a.spring - b.spring))};
}

template <class F>
double best_seconds(int reps, F&& f) {
  double best = 1e300;
  for (int i = 0; i < reps; ++i) {
    auto t0 = Clock::now();
    f();
    best = std::min(best, std::chrono::duration<double>(Clock::now() - t0).count());
  }
  return best;
}

// ------------------------------------------------------------------ raw Bullet
struct RawBullet {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  btMultiBodyDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  std::unique_ptr<btMultiBody> mb;
  ~RawBullet() {
    if (mb) world.removeMultiBody(mb.get());
  }
  void finish_setup() {
    mb->setLinearDamping(0);
    mb->setAngularDamping(0);
    mb->setCanSleep(false);
    mb->setMaxCoordinateVelocity(1e4);
    mb->finalizeMultiDof();
    world.addMultiBody(mb.get());
  }
};

std::unique_ptr<RawBullet> raw_arm() {
  auto r = std::make_unique<RawBullet>();
  r->world.setGravity(btVector3(0, 0, -9.81));
  r->mb = std::make_unique<btMultiBody>(2, 10.0, btVector3(1, 1, 1), true, false);
  r->mb->setupRevolute(0, 2.0, btVector3(1, 1, 1.5), -1, btQuaternion::getIdentity(), btVector3(0, 0, 1),
                       btVector3(0, 0, 0), btVector3(0.5, 0, 0), true);
  r->mb->setupRevolute(1, 1.0, btVector3(0.2, 0.2, 0.31), 0, btQuaternion::getIdentity(), btVector3(0, 0, 1),
                       btVector3(0.5, 0, 0), btVector3(0.3, 0, 0), true);
  r->finish_setup();
  return r;
}

std::unique_ptr<RawBullet> raw_body() {
  auto r = std::make_unique<RawBullet>();
  r->world.setGravity(btVector3(0, 0, 0));
  r->mb = std::make_unique<btMultiBody>(0, 1.0, btVector3(kBodyI.x(), kBodyI.y(), kBodyI.z()), false, false);
  r->finish_setup();
  r->mb->setBaseOmega(btVector3(kBodyW0.x(), kBodyW0.y(), kBodyW0.z()));  // world = body at t = 0
  return r;
}

Vec3 raw_body_momentum(const btMultiBody& mb) {
  btMatrix3x3 R(mb.getWorldToBaseRot().inverse());  // base -> world
  btVector3 w = mb.getBaseOmega();                  // world
  btVector3 Ib(kBodyI.x(), kBodyI.y(), kBodyI.z());
  btVector3 wb = R.transpose() * w;
  btVector3 L = R * (Ib * wb);
  return {L.x(), L.y(), L.z()};
}

// ------------------------------------------------------------------ tvsim runs
struct TvsimRun {
  double seconds = 0;
  long steps = 0;
  VecX q;
  Vec3 L0, L1;
};

// own: tvsim's own articulated-body pass where it applies (false: Bullet's pass, as before it).
TvsimRun run_tvsim(const SceneSpec& spec, bool with_outputs, int reps, bool instrument = false, bool own = true) {
  ControllerRegistry reg;
  register_builtin_controllers(reg);
  TvsimRun out;
  std::string dir = (std::filesystem::temp_directory_path() / "tvsim_physics_bench").string();
  out.seconds = best_seconds(reps, [&] {
    RunOptions o;
    o.quiet = true;
    o.frames = false;
    if (with_outputs) o.out_dir = dir;
    o.overwrite = true;  // each repetition replaces the previous run
    Simulation sim(spec, o, &reg);
    Plant* p = sim.world().plants().front();
    if (auto* bp = dynamic_cast<BulletPlant*>(p)) bp->set_own_dynamics(own);
    out.L0 = p->angular_momentum();
    if (instrument) CALLGRIND_START_INSTRUMENTATION;
    RunResult r = sim.run();
    if (instrument) CALLGRIND_STOP_INSTRUMENTATION;
    out.steps = r.steps;
    out.q = p->q();
    out.L1 = p->angular_momentum();
  });
  return out;
}

// The Bullet stepper against raw stepSimulation, interleaved: each round runs raw Bullet,
// then tvsim (the scene's Simulation::run with its controller and a CSV log of every 10th
// step), so that both see the same load on a shared machine; the best of the rounds of
// each is kept. tvsim's time is taken twice: the whole run (building the Simulation, the
// run directory, the manifest, the log files, the steps, closing), and the steps alone
// (from the bus's call at step 0 to its call at the last step, as a subscriber due at
// exactly those two steps sees them).
// Each is timed twice: in wall time, and in the CPU time of the stepping thread
// (CLOCK_THREAD_CPUTIME_ID), which a shared machine's other processes do not inflate; the
// log's background writer runs on a thread of its own and its CPU time is given apart.
double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}
double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

struct StepperTiming {
  double raw_s = 1e300, whole_s = 1e300, steps_s = 1e300;
  double raw_cpu_s = 1e300, steps_cpu_s = 1e300, other_cpu_s = 1e300;  // other: the run's other threads
  long steps = 0;
  TvsimRun run;
};

StepperTiming stepper_timing(bool arm, int rounds, double dt, double duration) {
  ControllerRegistry reg;
  register_builtin_controllers(reg);
  SceneSpec spec = arm ? arm_scene(Integrator::Bullet, dt, duration) : body_scene(Integrator::Bullet, dt, duration);
  if (arm) add_controller(spec);
  else spec.log.decimation = 10;
  const long n = std::lround(duration / dt);
  const std::string dir = (std::filesystem::temp_directory_path() / "tvsim_physics_bench").string();
  StepperTiming out;
  out.steps = n;
  for (int i = 0; i < rounds; ++i) {
    {
      auto r = arm ? raw_arm() : raw_body();
      const auto t0 = Clock::now();
      const double c0 = thread_cpu_seconds();
      if (arm) {
        for (long k = 0; k < n; ++k) {
          double qd1 = r->mb->getJointVel(0), qd2 = r->mb->getJointVel(1);
          r->mb->addJointTorque(0, -0.0 * qd1);  // the same zero-gain PD as the tvsim run
          r->mb->addJointTorque(1, kU2 - kVisc2 * qd2);
          r->world.stepSimulation(dt, 0);
        }
      } else {
        for (long k = 0; k < n; ++k) r->world.stepSimulation(dt, 0);
      }
      out.raw_s = std::min(out.raw_s, std::chrono::duration<double>(Clock::now() - t0).count());
      out.raw_cpu_s = std::min(out.raw_cpu_s, thread_cpu_seconds() - c0);
    }
    const auto t0 = Clock::now();
    RunOptions o;
    o.quiet = true;
    o.frames = false;
    o.out_dir = dir;
    o.overwrite = true;
    Simulation sim(spec, o, &reg);
    Clock::time_point first, last;
    double cpu_first = 0, cpu_last = 0, proc_first = 0, proc_last = 0;
    sim.bus().subscribe_every("bench", Phase::PostStep, n, [&](const StepInfo& si) {
      if (si.step != n) return;
      last = Clock::now();
      cpu_last = thread_cpu_seconds();
      proc_last = process_cpu_seconds();
    });
    sim.bus().subscribe_every("bench", Phase::PreStep, n, [&](const StepInfo& si) {
      if (si.step != 0) return;
      first = Clock::now();
      cpu_first = thread_cpu_seconds();
      proc_first = process_cpu_seconds();
    });
    Plant* p = sim.world().plants().front();
    out.run.L0 = p->angular_momentum();
    const RunResult r = sim.run();
    out.whole_s = std::min(out.whole_s, std::chrono::duration<double>(Clock::now() - t0).count());
    out.steps_s = std::min(out.steps_s, std::chrono::duration<double>(last - first).count());
    out.steps_cpu_s = std::min(out.steps_cpu_s, cpu_last - cpu_first);
    out.other_cpu_s = std::min(out.other_cpu_s, (proc_last - proc_first) - (cpu_last - cpu_first));
    out.run.steps = r.steps;
    out.run.q = p->q();
    out.run.L1 = p->angular_momentum();
  }
  return out;
}

struct SloshRun {
  double seconds = 0;
  long steps = 0;
  SloshState state;
};

SloshRun run_tvsim_slosh(const SceneSpec& spec, bool with_outputs, int reps) {
  ControllerRegistry reg;
  register_builtin_controllers(reg);
  SloshRun out;
  const std::string dir = (std::filesystem::temp_directory_path() / "tvsim_physics_bench").string();
  out.seconds = best_seconds(reps, [&] {
    RunOptions o;
    o.quiet = true;
    o.frames = false;
    if (with_outputs) o.out_dir = dir;
    o.overwrite = true;
    Simulation sim(spec, o, &reg);
    const RunResult r = sim.run();
    out.steps = r.steps;
    auto ch = [&](const char* name) {
      const Channel* c = sim.channels().find(name);
      if (!c) {
        std::fprintf(stderr, "no channel %s\n", name);
        std::exit(1);
      }
      return c->get();
    };
    out.state.x = Vec3(ch("sc.base.x"), ch("sc.base.y"), ch("sc.base.z"));
    out.state.base = Quat(ch("sc.base.qw"), ch("sc.base.qx"), ch("sc.base.qy"), ch("sc.base.qz"));
    out.state.bob = Quat(ch("sc.p.qw"), ch("sc.p.qx"), ch("sc.p.qy"), ch("sc.p.qz"));
    out.state.spring = ch("sc.s.q");
  });
  return out;
}

#ifdef TVSIM_HAVE_MUJOCO
// The arm and the tumbling body in MJCF, RK4 at 1 ms.
const char* const kMujocoArm = R"(<mujoco><option timestep="0.001" integrator="RK4" gravity="0 0 0">
      <flag contact="disable"/></option><worldbody><body name="l1"><joint name="q1" type="hinge" axis="0 0 1"/>
      <inertial pos="0.5 0 0" mass="2" diaginertia="1 1 1.5"/><body name="l2" pos="1 0 0">
      <joint name="q2" type="hinge" axis="0 0 1" damping="0.2"/><inertial pos="0.3 0 0" mass="1"
      diaginertia="0.2 0.2 0.31"/></body></body></worldbody><actuator><motor joint="q2"/></actuator></mujoco>)";
const char* const kMujocoBody = R"(<mujoco><option timestep="0.001" integrator="RK4" gravity="0 0 0">
      <flag contact="disable"/></option><worldbody><body name="b"><freejoint/>
      <inertial pos="0 0 0" mass="1" diaginertia="10 15 20"/></body></worldbody></mujoco>)";

// The spacecraft with slosh modes (slosh_scene) in MJCF, RK4 at dt.
std::string slosh_mjcf(double dt) {
  return fmt::format(
        R"(<mujoco><option timestep="{}" integrator="RK4" gravity="0 0 0"><flag contact="disable"/></option>
      <worldbody><body name="hub"><freejoint/><inertial pos="0 0 0" mass="150" diaginertia="{} {} {}"/>
      <body name="p" pos="0 0.45 0"><joint name="p" type="ball"/><inertial pos="{} 0 0" mass="{}" diaginertia="{} {} {}"/></body>
      <body name="s" pos="0 -0.45 0"><joint name="s" type="slide" axis="1 0 0" stiffness="{}"/>
      <inertial pos="0 0 0" mass="{}" diaginertia="{} {} {}"/></body></body></worldbody></mujoco>)",
        dt, kScI.x(), kScI.y(), kScI.z(), -kBobLength, kBobMass, kBobInertia, kBobInertia, kBobInertia, kSpringK,
        kSpringMass, kBobInertia, kBobInertia, kBobInertia);
}

// Its initial state: qpos = hub position, hub quaternion (w x y z), the ball joint's
// quaternion, the slide; qvel[3..5] = the hub's angular velocity in body axes.
void slosh_mujoco_start(mjData* d) {
  const Quat q0(Eigen::AngleAxisd(kBobAngle0, Vec3::UnitZ()));
  d->qpos[7] = q0.w(), d->qpos[8] = q0.x(), d->qpos[9] = q0.y(), d->qpos[10] = q0.z();
  d->qpos[11] = kSpringQ0;
  d->qvel[3] = kScW0.x(), d->qvel[4] = kScW0.y(), d->qvel[5] = kScW0.z();
}

// `steps` steps of the slosh model from its initial state; the state compared.
SloshState run_mujoco_slosh(const mjModel* m, long steps) {
  mjData* d = mj_makeData(m);
  slosh_mujoco_start(d);
  for (long k = 0; k < steps; ++k) mj_step(m, d);
  SloshState out;
  out.x = Vec3(d->qpos[0], d->qpos[1], d->qpos[2]);
  out.base = Quat(d->qpos[3], d->qpos[4], d->qpos[5], d->qpos[6]);
  out.bob = Quat(d->qpos[7], d->qpos[8], d->qpos[9], d->qpos[10]);
  out.spring = d->qpos[11];
  mj_deleteData(d);
  return out;
}

mjModel* mujoco_model(const std::string& xml) {
  auto path = std::filesystem::temp_directory_path() / "tvsim_bench_model.xml";
  std::ofstream(path) << xml;
  char err[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof err);
  if (!m) std::fprintf(stderr, "mujoco: %s\n", err);
  return m;
}
#endif

void row(const char* what, double us_per_step, const std::string& extra) {
  std::printf("  %-46s %9.3f us/step %12.0f steps/s   %s\n", what, us_per_step, 1e6 / us_per_step, extra.c_str());
}

// The overhead line of a StepperTiming: wall time of the steps alone and of the whole run,
// and the stepping thread's CPU time, each against raw Bullet's of the same rounds.
std::string overhead_text(const StepperTiming& st) {
  const double n = double(st.steps);
  const double r_us = st.raw_s / n * 1e6, w_us = st.whole_s / n * 1e6, s_us = st.steps_s / n * 1e6;
  const double rc_us = st.raw_cpu_s / n * 1e6, sc_us = st.steps_cpu_s / n * 1e6, oc_us = st.other_cpu_s / n * 1e6;
  return fmt::format("overhead vs raw (interleaved): wall {:+.1f} % steps alone ({:.3f} against {:.3f} us), "
                     "{:+.1f} % whole run; stepping thread's CPU {:+.1f} % ({:.3f} against {:.3f} us); "
                     "log writer thread {:.3f} us CPU per step",
                     100 * (s_us / r_us - 1), s_us, r_us, 100 * (w_us / r_us - 1), 100 * (sc_us / rc_us - 1), sc_us,
                     rc_us, oc_us);
}


// ------------------------------------------------------------------ imported robots
// Models nobody here wrote, passive under gravity from their zero pose, RK4 in both
// engines, joint limits, friction loss and contact off in both (the state the two agree
// on to round-off; tests/import/mujoco_reference_test.cc): MuJoCo's humanoid
// (libmujoco-samples: 21 hinges with armature, on a fixed base and on its free joint) at
// 5 ms, DART's WAM (7 joints) and DRC-Hubo (51 joints, floating) at 1 ms. tvsim runs its
// own articulated-body pass (engine/physics/articulated_body.h) and, for the before/after
// ratio, Bullet's pass with the armature's correction (set_own_dynamics(false)).
struct Robot {
  std::string name, file, format;
  bool fixed;
  double dt, duration;
  std::vector<std::string> packages;
};

const std::string kDartData = "/usr/share/doc/dart/data", kMujocoSamples = "/usr/share/mujoco/model";

std::string wam_package_dir() {
  const auto dir = std::filesystem::temp_directory_path() / "tvsim_bench_packages";
  std::filesystem::create_directories(dir);
  std::error_code ec;
  std::filesystem::create_directory_symlink(kDartData + "/urdf/wam", dir / "herb_description", ec);
  return dir.string();
}

// The humanoid without its root's free joint (a fixed base), for both engines.
std::string fixed_humanoid() {
  const auto path = std::filesystem::temp_directory_path() / "tvsim_bench_humanoid_fixed.xml";
  std::ifstream in(kMujocoSamples + "/humanoid/humanoid.xml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string free = "<freejoint name=\"root\"/>";
  if (text.find(free) != std::string::npos) text.replace(text.find(free), free.size(), "");
  std::ofstream(path) << text;
  return path.string();
}

std::vector<Robot> robots() {
  return {
      {"humanoid, fixed base", fixed_humanoid(), "mjcf", true, 5e-3, 5.0, {}},
      {"humanoid, floating", kMujocoSamples + "/humanoid/humanoid.xml", "mjcf", false, 5e-3, 5.0, {}},
      {"WAM", kDartData + "/urdf/wam/wam.urdf", "urdf", true, 1e-3, 2.0, {wam_package_dir()}},
      {"DRC-Hubo, floating", kDartData + "/urdf/drchubo/drchubo.urdf", "urdf", false, 1e-3, 2.0,
       {kDartData + "/urdf"}},
  };
}

std::unique_ptr<World> robot_world(const Robot& r, std::vector<std::string>* names = nullptr) {
  ModelImportRequest rq;
  rq.file = r.file;
  rq.format = r.format;
  rq.name = "robot";
  rq.package_path = r.packages;
  if (r.format == "urdf") rq.fixed_base = r.fixed;
  ModelImportResult res = import_model(rq);
  for (auto& l : res.body.links) {
    l.joint.limited = false;
    l.joint.coulomb = 0.0;
  }
  SceneSpec s;
  s.physics.dt = r.dt;
  s.physics.integrator = Integrator::Rk4;
  s.physics.gravity = Vec3(0, 0, -9.81);
  s.bodies.push_back(res.body);
  auto w = make_bullet_world(s);
  if (names) *names = w->plants().front()->joint_names();
  return w;
}

// The best of `reps` runs of f in CPU seconds of this thread (steadier than wall time on a
// shared machine).
template <class F>
double best_cpu_seconds(int reps, F&& f) {
  double best = 1e300;
  for (int i = 0; i < reps; ++i) {
    timespec a{}, b{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &a);
    f();
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &b);
    best = std::min(best, double(b.tv_sec - a.tv_sec) + 1e-9 * double(b.tv_nsec - a.tv_nsec));
  }
  return best;
}

// CPU seconds of the robot's steps in tvsim (own pass or Bullet's, the world built
// outside the timing); its joint positions.
double run_robot_tvsim(const Robot& r, bool own, int reps, VecX& q, bool instrument = false) {
  const long steps = std::lround(r.duration / r.dt);
  double best = 1e300;
  for (int i = 0; i < reps; ++i) {
    auto w = robot_world(r);
    auto* p = dynamic_cast<BulletPlant*>(w->plants().front());
    p->set_own_dynamics(own);
    best = std::min(best, best_cpu_seconds(1, [&] {
      if (instrument) CALLGRIND_START_INSTRUMENTATION;
      for (long k = 0; k < steps; ++k) w->step(r.dt);
      if (instrument) CALLGRIND_STOP_INSTRUMENTATION;
    }));
    q = p->q();
  }
  return best;
}

#ifdef TVSIM_HAVE_MUJOCO
// The robot in MuJoCo: an MJCF as it is; a URDF without its geometry (MuJoCo wants its
// meshes elsewhere; the dynamics come from the inertials), every link its own body.
mjModel* robot_mujoco(const Robot& r) {
  std::string file = r.file;
  if (r.format == "urdf") {
    tinyxml2::XMLDocument doc;
    doc.LoadFile(r.file.c_str());
    tinyxml2::XMLElement* robot = doc.RootElement();
    for (auto* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) {
      while (auto* v = l->FirstChildElement("visual")) l->DeleteChild(v);
      while (auto* v = l->FirstChildElement("collision")) l->DeleteChild(v);
    }
    auto* mj = doc.NewElement("mujoco");
    auto* comp = doc.NewElement("compiler");
    comp->SetAttribute("fusestatic", "false");
    mj->InsertEndChild(comp);
    robot->InsertFirstChild(mj);
    if (!r.fixed) {  // a world link and a floating joint to the root
      std::string root;
      std::vector<std::string> children;
      for (auto* e = robot->FirstChildElement("joint"); e; e = e->NextSiblingElement("joint"))
        children.push_back(e->FirstChildElement("child")->Attribute("link"));
      for (auto* e = robot->FirstChildElement("link"); e; e = e->NextSiblingElement("link"))
        if (std::find(children.begin(), children.end(), e->Attribute("name")) == children.end()) root = e->Attribute("name");
      auto* w = doc.NewElement("link");
      w->SetAttribute("name", "world");
      robot->InsertFirstChild(w);
      auto* j = doc.NewElement("joint");
      j->SetAttribute("name", "mujoco_free");
      j->SetAttribute("type", "floating");
      auto* pa = doc.NewElement("parent");
      pa->SetAttribute("link", "world");
      auto* ch = doc.NewElement("child");
      ch->SetAttribute("link", root.c_str());
      j->InsertEndChild(pa);
      j->InsertEndChild(ch);
      robot->InsertAfterChild(w, j);
    }
    file = (std::filesystem::temp_directory_path() / "tvsim_bench_robot.urdf").string();
    doc.SaveFile(file.c_str());
  }
  char err[1000] = "";
  mjModel* m = mj_loadXML(file.c_str(), nullptr, err, sizeof err);
  if (!m) { std::fprintf(stderr, "mujoco: %s: %s\n", r.file.c_str(), err); return nullptr; }
  m->opt.disableflags |= mjDSBL_CONTACT | mjDSBL_LIMIT | mjDSBL_FRICTIONLOSS | mjDSBL_EQUALITY | mjDSBL_ACTUATION;
  m->opt.integrator = mjINT_RK4;
  m->opt.timestep = r.dt;
  m->opt.gravity[0] = 0; m->opt.gravity[1] = 0; m->opt.gravity[2] = -9.81;
  return m;
}

// Seconds of the robot's steps in MuJoCo; the joint positions of tvsim's joints (by name).
double run_robot_mujoco(const Robot& r, const mjModel* m, const std::vector<std::string>& names, int reps, VecX& q,
                        bool instrument = false, double perturb = 0.0) {
  const long steps = std::lround(r.duration / r.dt);
  double best = 1e300;
  for (int i = 0; i < reps; ++i) {
    mjData* d = mj_makeData(m);
    for (int k = 0; k < m->njnt; ++k)
      if (m->jnt_type[k] == mjJNT_HINGE || m->jnt_type[k] == mjJNT_SLIDE) d->qpos[m->jnt_qposadr[k]] += perturb;
    best = std::min(best, best_cpu_seconds(1, [&] {
      if (instrument) CALLGRIND_START_INSTRUMENTATION;
      for (long k = 0; k < steps; ++k) mj_step(m, d);
      if (instrument) CALLGRIND_STOP_INSTRUMENTATION;
    }));
    q = VecX::Zero(Eigen::Index(names.size()));
    for (size_t j = 0; j < names.size(); ++j)
      for (int k = 0; k < m->njnt; ++k)
        if (const char* jn = mj_id2name(m, mjOBJ_JOINT, k); jn && import_detail::clean_name(jn) == names[j])
          q[Eigen::Index(j)] = d->qpos[m->jnt_qposadr[k]] - m->qpos0[m->jnt_qposadr[k]];
    mj_deleteData(d);
  }
  return best;
}
#endif

void bench_robots(int reps) {
  std::printf("\nimported robots, passive from the zero pose, RK4 in both, limits, friction and contact off\n"
              "(CPU time of the stepping thread per step, best of %d)\n", reps);
  for (const Robot& r : robots()) {
    if (!std::filesystem::exists(r.file)) { std::printf("  %s: %s is not installed\n", r.name.c_str(), r.file.c_str()); continue; }
    const long steps = std::lround(r.duration / r.dt);
    std::vector<std::string> names;
    robot_world(r, &names);
    VecX q_own, q_bt;
    const double us_own = run_robot_tvsim(r, true, reps, q_own) / double(steps) * 1e6;
    const double us_bt = run_robot_tvsim(r, false, reps, q_bt) / double(steps) * 1e6;
    std::printf("%s, %zu joints, %g s at dt = %g s\n", r.name.c_str(), names.size(), r.duration, r.dt);
    char buf[256];
    std::snprintf(buf, sizeof buf, "own pass / Bullet's: %.3f   |q_own - q_bullet| %.1e rad", us_own / us_bt,
                  (q_own - q_bt).cwiseAbs().maxCoeff());
    row("tvsim RK4, own articulated-body pass", us_own, buf);
    row("tvsim RK4, Bullet's pass (+ armature correction)", us_bt, "");
#ifdef TVSIM_HAVE_MUJOCO
    if (mjModel* m = robot_mujoco(r)) {
      VecX q_mj;
      const double us_mj = run_robot_mujoco(r, m, names, reps, q_mj) / double(steps) * 1e6;
      VecX q_twin;
      run_robot_mujoco(r, m, names, 1, q_twin, false, 1e-12);
      std::snprintf(buf, sizeof buf, "tvsim (own) / MuJoCo: %.3f   |q_tvsim - q_mujoco| %.1e rad (MuJoCo from 1e-12 rad "
                    "away: %.1e)", us_own / us_mj, (q_own - q_mj).cwiseAbs().maxCoeff(), (q_twin - q_mj).cwiseAbs().maxCoeff());
      row("MuJoCo 2.2.2 RK4", us_mj, buf);
      mj_deleteModel(m);
    }
#endif
  }
}

// ------------------------------------------------------------------ profiling mode
void arm_raw_steps(RawBullet& r, long steps) {
  for (long k = 0; k < steps; ++k) {
    double qd1 = r.mb->getJointVel(0), qd2 = r.mb->getJointVel(1);
    r.mb->addJointTorque(0, -0.0 * qd1);  // the same zero-gain PD as the tvsim run
    r.mb->addJointTorque(1, kU2 - kVisc2 * qd2);
    r.world.stepSimulation(1e-3, 0);
  }
}

int only(const std::string& what, double duration) {
  const double dt = 1e-3;
  // --duration: the simulated time of the arm and body modes (their defaults otherwise).
  const double arm_time = duration > 0 ? duration : kArmTime, body_time = duration > 0 ? duration : kBodyTime;
  long steps = 0;
  auto t0 = Clock::now();
  if (what == "raw-arm" || what == "raw-body") {
    const bool arm = what == "raw-arm";
    auto r = arm ? raw_arm() : raw_body();
    steps = std::lround((arm ? arm_time : body_time) / dt);
    t0 = Clock::now();
    CALLGRIND_START_INSTRUMENTATION;
    if (arm) arm_raw_steps(*r, steps);
    else for (long k = 0; k < steps; ++k) r->world.stepSimulation(dt, 0);
    CALLGRIND_STOP_INSTRUMENTATION;
  } else if (what == "tvsim-arm") {
    SceneSpec s = arm_scene(Integrator::Bullet, dt, arm_time);
    add_controller(s);
    steps = run_tvsim(s, true, 1, true).steps;
  } else if (what == "tvsim-arm-rk4" || what == "tvsim-body-rk4") {
    const bool arm = what == "tvsim-arm-rk4";
    SceneSpec s = arm ? arm_scene(Integrator::Rk4, dt, arm_time) : body_scene(Integrator::Rk4, dt, body_time);
    if (arm) add_controller(s);
    s.log.decimation = 10;
    steps = run_tvsim(s, true, 1, true).steps;
  } else if (what == "tvsim-arm-rk4-bare" || what == "bullet-arm-rk4-bare") {  // as MuJoCo's: no controller, no outputs
    steps = run_tvsim(arm_scene(Integrator::Rk4, dt, arm_time), false, 1, true, what[0] == 't').steps;
  } else if (what == "tvsim-slosh-rk4") {
    steps = run_tvsim(slosh_scene(Integrator::Rk4, dt, kScTime), false, 1, true).steps;
  } else if (what == "tvsim-body") {
    SceneSpec s = body_scene(Integrator::Bullet, dt, body_time);
    s.log.decimation = 10;
    steps = run_tvsim(s, true, 1, true).steps;
#ifdef TVSIM_HAVE_MUJOCO
  } else if (what == "mujoco-arm" || what == "mujoco-body" || what == "mujoco-slosh") {
    const bool arm = what == "mujoco-arm", slosh = what == "mujoco-slosh";
    mjModel* m = mujoco_model(arm ? kMujocoArm : slosh ? slosh_mjcf(dt) : kMujocoBody);
    if (!m) return 1;
    mjData* d = mj_makeData(m);
    if (arm) d->ctrl[0] = kU2;
    else if (slosh) slosh_mujoco_start(d);
    else d->qvel[3] = kBodyW0.x(), d->qvel[4] = kBodyW0.y(), d->qvel[5] = kBodyW0.z();
    steps = std::lround((arm ? arm_time : slosh ? kScTime : body_time) / dt);
    t0 = Clock::now();
    CALLGRIND_START_INSTRUMENTATION;
    for (long k = 0; k < steps; ++k) mj_step(m, d);
    CALLGRIND_STOP_INSTRUMENTATION;
    mj_deleteData(d);
    mj_deleteModel(m);
#endif
  } else if (what.rfind("tvsim-robot-", 0) == 0 || what.rfind("bullet-robot-", 0) == 0 ||
             what.rfind("mujoco-robot-", 0) == 0) {
    // tvsim-robot-K (own pass), bullet-robot-K (Bullet's pass), mujoco-robot-K: robot K of
    // robots() (0 humanoid fixed, 1 humanoid floating, 2 WAM, 3 DRC-Hubo).
    const size_t k = size_t(std::atoi(what.substr(what.rfind('-') + 1).c_str()));
    const std::vector<Robot> rs = robots();
    if (k >= rs.size()) return 2;
    const Robot& r = rs[k];
    steps = std::lround(r.duration / r.dt);
    VecX q;
    t0 = Clock::now();
    if (what[0] == 't' || what[0] == 'b') {
      run_robot_tvsim(r, what[0] == 't', 1, q, true);
#ifdef TVSIM_HAVE_MUJOCO
    } else {
      std::vector<std::string> names;
      robot_world(r, &names);
      mjModel* m = robot_mujoco(r);
      if (!m) return 1;
      t0 = Clock::now();
      run_robot_mujoco(r, m, names, 1, q, true);
      mj_deleteModel(m);
#endif
    }
  } else {
    std::fprintf(stderr, "--only: expected raw-arm, tvsim-arm, tvsim-arm-rk4, raw-body, tvsim-body, tvsim-body-rk4, "
                 "tvsim-arm-rk4-bare, bullet-arm-rk4-bare, tvsim-slosh-rk4, mujoco-arm, mujoco-body, mujoco-slosh, tvsim-robot-K, "
                 "bullet-robot-K or mujoco-robot-K, got '%s'\n", what.c_str());
    return 2;
  }
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf("%s: %ld steps in %.3f s (%.0f steps/s; setup included for tvsim)\n", what.c_str(), steps, s,
              double(steps) / s);
  return 0;
}

// ------------------------------------------------------------------ render cost
double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// The source tree from this file's path (tests/bench/physics/physics_bench.cc).
const std::filesystem::path kRoot = std::filesystem::path(__FILE__).parent_path().parent_path().parent_path().parent_path();

int render_cost(double duration) {
  SceneSpec spec = load_scene((kRoot / "scenes/spacecraft_slosh.xml").string());
  spec.physics.duration = duration;
  for (auto& c : spec.cameras) c.period = 0.05;
  ControllerRegistry reg;
  register_builtin_controllers(reg);
  std::printf("render cost: scenes/spacecraft_slosh.xml, %g s simulated (dt = %g s), camera '%s' %dx%d every 0.05 s\n",
              duration, spec.physics.dt, spec.cameras.empty() ? "?" : spec.cameras[0].name.c_str(),
              spec.cameras.empty() ? 0 : spec.cameras[0].width, spec.cameras.empty() ? 0 : spec.cameras[0].height);
  struct Timing { double wall, cpu; long frames; };
  auto run = [&](bool frames) {
    const std::string dir = (std::filesystem::temp_directory_path() / "tvsim_render_cost").string();
    std::filesystem::remove_all(dir);
    RunOptions o;
    o.quiet = true;
    o.frames = frames;
    o.frame_sink = FrameRecorder::factory();
    o.out_dir = dir;
    const double c0 = process_cpu_s();
    const auto t0 = Clock::now();
    long n = 0;
    {
      Simulation sim(spec, o, &reg);
      RunResult r = sim.run();
      if (r.status != RunStatus::Done) std::fprintf(stderr, "run: %s\n", r.reason.c_str());
    }  // frames all written once the simulation is gone
    Timing t{std::chrono::duration<double>(Clock::now() - t0).count(), process_cpu_s() - c0, 0};
    if (std::filesystem::exists(dir + "/frames"))
      for (const auto& e : std::filesystem::recursive_directory_iterator(dir + "/frames"))
        n += e.path().extension() == ".png";
    t.frames = n;
    return t;
  };
  run(false);  // warm-up (page cache, lazy libraries)
  const Timing off = run(false), on = run(true);
  std::printf("  %-28s wall %8.3f s   CPU %8.3f s\n", "--no-frames", off.wall, off.cpu);
  std::printf("  %-28s wall %8.3f s   CPU %8.3f s   %ld PNG frames\n", "frames every 0.05 s", on.wall, on.cpu, on.frames);
  if (on.frames > 0)
    std::printf("  rendering: %.1f %% of the run's wall time, %.1f %% of its CPU time; %.2f ms wall, %.2f ms CPU per frame\n",
                100 * (on.wall - off.wall) / on.wall, 100 * (on.cpu - off.cpu) / on.cpu,
                1e3 * (on.wall - off.wall) / double(on.frames), 1e3 * (on.cpu - off.cpu) / double(on.frames));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 2 && std::strcmp(argv[1], "--only") == 0)
    return only(argv[2], argc > 4 && std::strcmp(argv[3], "--duration") == 0 ? std::atof(argv[4]) : 0.0);
  if (argc > 1 && std::strcmp(argv[1], "--render") == 0) return render_cost(argc > 2 ? std::atof(argv[2]) : 20.0);
  if (argc > 1 && std::strcmp(argv[1], "--robots") == 0) {
    bench_robots(argc > 2 ? std::atoi(argv[2]) : 5);
    return 0;
  }
  if (argc > 1 && std::strcmp(argv[1], "--overhead") == 0) {
    // The Bullet stepper's overhead alone: the arm and the tumbling body, interleaved rounds.
    const int rounds = argc > 2 ? std::atoi(argv[2]) : 9;
    for (bool arm : {true, false}) {
      const StepperTiming st = stepper_timing(arm, rounds, 1e-3, arm ? kArmTime : kBodyTime);
      std::printf("%s, best of %d rounds\n", arm ? "two-link arm, PD + log every 10th" : "tumbling body, log every 10th",
                  rounds);
      std::printf("  %s\n", overhead_text(st).c_str());
    }
    return 0;
  }
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const int reps = quick ? 1 : 5;
  const double dt = 1e-3;
  char buf[256];

  std::printf("tvsim physics benchmark (dt = %g s, best of %d)\n\n", dt, reps);

  // ---------------- two-link arm
  const Eigen::Vector2d qref = arm_reference();
  const long arm_steps = std::lround(kArmTime / dt);
  std::printf("two-link arm, 5 s, u2 = 4 N m (reference q(5 s) = %.12f, %.12f rad)\n", qref[0], qref[1]);
  double raw_s = 0;
  Eigen::Vector2d raw_q;
  raw_s = best_seconds(reps, [&] {
    auto r = raw_arm();
    for (long k = 0; k < arm_steps; ++k) {
      double qd1 = r->mb->getJointVel(0), qd2 = r->mb->getJointVel(1);
      r->mb->addJointTorque(0, -0.0 * qd1);  // the same zero-gain PD as the tvsim run
      r->mb->addJointTorque(1, kU2 - kVisc2 * qd2);
      r->world.stepSimulation(dt, 0);
    }
    raw_q = {r->mb->getJointPos(0), r->mb->getJointPos(1)};
  });
  double raw_us = raw_s / double(arm_steps) * 1e6;
  std::snprintf(buf, sizeof buf, "error %.3e rad", (raw_q - qref).cwiseAbs().maxCoeff());
  row("raw Bullet stepSimulation (semi-implicit Euler)", raw_us, buf);

  {
    const StepperTiming st = stepper_timing(true, quick ? 1 : 9, dt, kArmTime);
    row("tvsim, Bullet stepper, PD + log every 10th", st.steps_s / double(st.steps) * 1e6,
        fmt::format("error {:.3e} rad   {}", (st.run.q - qref).cwiseAbs().maxCoeff(), overhead_text(st)));
  }

  for (Integrator integ : {Integrator::Rk4, Integrator::Dopri5}) {
    SceneSpec s = arm_scene(integ, dt, kArmTime);
    add_controller(s);
    TvsimRun t = run_tvsim(s, true, reps);
    double us = t.seconds / double(t.steps) * 1e6;
    std::snprintf(buf, sizeof buf, "error %.3e rad   cost vs raw Bullet: %.2fx", (t.q - qref).cwiseAbs().maxCoeff(),
                  us / raw_us);
    row(integ == Integrator::Rk4 ? "tvsim RK4, PD + log every 10th" : "tvsim Dopri5 (rtol 1e-10), PD + log",
        us, buf);
  }
  double own_bare_us = 0.0;
  for (bool own : {true, false}) {  // as MuJoCo runs: no controller, no outputs
    TvsimRun t = run_tvsim(arm_scene(Integrator::Rk4, dt, kArmTime), false, reps, false, own);
    const double us = t.seconds / double(t.steps) * 1e6;
    if (own) own_bare_us = us;
    if (own) std::snprintf(buf, sizeof buf, "error %.3e rad", (t.q - qref).cwiseAbs().maxCoeff());
    else std::snprintf(buf, sizeof buf, "error %.3e rad   own pass / Bullet's: %.3f", (t.q - qref).cwiseAbs().maxCoeff(),
                       own_bare_us / us);
    row(own ? "tvsim RK4, no outputs (own pass)" : "tvsim RK4, no outputs (Bullet's pass)", us, buf);
  }
  {
    // RK4 at a larger step: the error/cost trade against MuJoCo's RK4 at 1 ms.
    SceneSpec s = arm_scene(Integrator::Rk4, 2 * dt, kArmTime);
    TvsimRun t = run_tvsim(s, false, reps);
    double us_sim = t.seconds / double(t.steps) * 1e6;
    std::snprintf(buf, sizeof buf, "error %.3e rad   (cost per simulated ms: %.3f us)",
                  (t.q - qref).cwiseAbs().maxCoeff(), us_sim / 2);
    row("tvsim RK4 at dt = 2 ms, no outputs", us_sim, buf);
  }
#ifdef TVSIM_HAVE_MUJOCO
  {
    mjModel* m = mujoco_model(kMujocoArm);
    if (m) {
      Eigen::Vector2d mq;
      double s = best_seconds(reps, [&] {
        mjData* d = mj_makeData(m);
        d->ctrl[0] = kU2;
        for (long k = 0; k < arm_steps; ++k) mj_step(m, d);
        mq = {d->qpos[0], d->qpos[1]};
        mj_deleteData(d);
      });
      double us = s / double(arm_steps) * 1e6;
      std::snprintf(buf, sizeof buf, "error %.3e rad   cost vs raw Bullet: %.2fx   tvsim (no outputs) / MuJoCo: %.3f",
                    (mq - qref).cwiseAbs().maxCoeff(), us / raw_us, own_bare_us / us);
      row("MuJoCo 2.2.2 RK4", us, buf);
      mj_deleteModel(m);
    }
  }
#endif

  // ---------------- tumbling body
  const long body_steps = std::lround(kBodyTime / dt);
  std::printf("\ntumbling body, 100 s, I = diag(10, 15, 20), w0 = (0.1, 2, 0.05) rad/s\n");
  Vec3 L0 = kBodyI.cwiseProduct(kBodyW0), L1;
  raw_s = best_seconds(quick ? 1 : 3, [&] {
    auto r = raw_body();
    for (long k = 0; k < body_steps; ++k) r->world.stepSimulation(dt, 0);
    L1 = raw_body_momentum(*r->mb);
  });
  raw_us = raw_s / double(body_steps) * 1e6;
  std::snprintf(buf, sizeof buf, "|L| drift %.3e relative", (L1 - L0).norm() / L0.norm());
  row("raw Bullet stepSimulation (semi-implicit Euler)", raw_us, buf);
  {
    const StepperTiming st = stepper_timing(false, quick ? 1 : 5, dt, kBodyTime);
    row("tvsim, Bullet stepper, log every 10th", st.steps_s / double(st.steps) * 1e6,
        fmt::format("|L| drift {:.3e}   {}", (st.run.L1 - st.run.L0).norm() / st.run.L0.norm(), overhead_text(st)));
  }
  {
    SceneSpec s = body_scene(Integrator::Rk4, dt, kBodyTime);
    s.log.decimation = 10;
    TvsimRun t = run_tvsim(s, true, quick ? 1 : 3);
    double us = t.seconds / double(t.steps) * 1e6;
    std::snprintf(buf, sizeof buf, "|L| drift %.3e   cost vs raw Bullet: %.2fx", (t.L1 - t.L0).norm() / t.L0.norm(),
                  us / raw_us);
    row("tvsim RK4, log every 10th", us, buf);
  }
#ifdef TVSIM_HAVE_MUJOCO
  {
    mjModel* m = mujoco_model(kMujocoBody);
    if (m) {
      Vec3 Lm;
      double s = best_seconds(quick ? 1 : 3, [&] {
        mjData* d = mj_makeData(m);
        d->qvel[3] = kBodyW0.x(), d->qvel[4] = kBodyW0.y(), d->qvel[5] = kBodyW0.z();  // body frame
        for (long k = 0; k < body_steps; ++k) mj_step(m, d);
        Quat q(d->qpos[3], d->qpos[4], d->qpos[5], d->qpos[6]);
        Vec3 wb(d->qvel[3], d->qvel[4], d->qvel[5]);
        Lm = q * kBodyI.cwiseProduct(wb);
        mj_deleteData(d);
      });
      double us = s / double(body_steps) * 1e6;
      std::snprintf(buf, sizeof buf, "|L| drift %.3e   cost vs raw Bullet: %.2fx", (Lm - L0).norm() / L0.norm(),
                    us / raw_us);
      row("MuJoCo 2.2.2 RK4", us, buf);
      mj_deleteModel(m);
    }
  }
#endif

  // ---------------- spacecraft with slosh modes
  std::printf("\nspacecraft with a pendulum and a spring slosh mode, 10 s, torque-free (the state after 10 s against\n"
              "tvsim RK4 at dt = 1e-5 s; angles: largest rotation error of the hub and of the pendulum joint)\n");
  const SloshRun ref = run_tvsim_slosh(slosh_scene(Integrator::Rk4, 1e-5, kScTime), false, 1);
  const long sc_steps = std::lround(kScTime / dt);
  for (bool outputs : {true, false}) {
    SceneSpec sc = slosh_scene(Integrator::Rk4, dt, kScTime);
    sc.log.decimation = 10;
    const SloshRun t = run_tvsim_slosh(sc, outputs, reps);
    const SloshError e = slosh_error(t.state, ref.state);
    std::snprintf(buf, sizeof buf, "error %.3e rad, %.3e m", e.angle, e.length);
    row(outputs ? "tvsim RK4, log every 10th" : "tvsim RK4, no outputs", t.seconds / double(t.steps) * 1e6, buf);
  }
#ifdef TVSIM_HAVE_MUJOCO
  {
    const std::string xml = slosh_mjcf(dt);
    mjModel* m = mujoco_model(xml);
    if (m) {
      SloshState ms;
      const double s = best_seconds(reps, [&] { ms = run_mujoco_slosh(m, sc_steps); });
      const SloshError e = slosh_error(ms, ref.state);
      std::snprintf(buf, sizeof buf, "error %.3e rad, %.3e m", e.angle, e.length);
      row("MuJoCo 2.2.2 RK4", s / double(sc_steps) * 1e6, buf);
      mj_deleteModel(m);
    }
    // The same model in both: MuJoCo at the reference's step against the reference.
    if (mjModel* mf = mujoco_model(slosh_mjcf(1e-5))) {
      const SloshError e = slosh_error(run_mujoco_slosh(mf, std::lround(kScTime / 1e-5)), ref.state);
      std::printf("  (MuJoCo RK4 at 1e-5 s against the reference: %.3e rad, %.3e m: the two models are the same)\n",
                  e.angle, e.length);
      mj_deleteModel(mf);
    }
  }
#endif
  bench_robots(reps);
  return 0;
}
