// tvsim's own articulated-body pass (engine/physics/articulated_body.h) against Bullet's
// forward dynamics (with the armature's Woodbury correction), its reference: at random
// states, joint torques and base loads, the derivative of every plant the own pass runs
// must equal Bullet's to round-off, on every shipped scene's tree (both plants of the
// scenes that have a plant switch; without their effectors, which keep a scene on Bullet's
// pass), on peer models (DART's WAM, KR5, Atlas, DRC-Hubo;
// MuJoCo's humanoid with its armature, floating and fixed) and on a tree built to have
// everything the pass handles (prismatic and fixed joints, springs, viscous and Coulomb
// friction, armature, a joint-torque load, base torque and force on a floating base).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "engine/core/world.h"
#include "engine/import/import.h"
#include "engine/physics/bullet_plant.h"
#include "engine/physics/bullet_world.h"
#include "engine/scene/load.h"

namespace tvsim {
namespace {

namespace fs = std::filesystem;

struct Agreement {
  int plants = 0, states = 0;
  double worst = 0.0;  // max |dy_own - dy_bullet| / max(1, max |dy_bullet|) over the rates
};

void compare_plant(BulletPlant& p, std::mt19937_64& rng, Agreement& a, int states = 5) {
  if (!p.own_dynamics()) return;
  ++a.plants;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const PlantModel& pm = p.model();
  const int n = p.state_size();
  std::vector<double> y(p.state(), p.state() + n), dy1(static_cast<size_t>(n)), dy2(static_cast<size_t>(n));
  for (int s = 0; s < states; ++s) {
    for (const PlantLink& L : pm.links) {
      if (L.nqv != 1) continue;
      y[size_t(L.qi)] = L.type == JointType::Prismatic ? 0.1 * u(rng) : u(rng);
      y[size_t(pm.joint_rate_offset() + L.vi)] = 2.0 * u(rng);
    }
    if (pm.floating) {
      const Quat q = Quat(u(rng), u(rng), u(rng), u(rng)).normalized();
      y[3] = q.w(); y[4] = q.x(); y[5] = q.y(); y[6] = q.z();
      for (int k = 0; k < 6; ++k) y[size_t(pm.nq + k)] = u(rng);
      p.set_base_torque(Vec3(u(rng), u(rng), u(rng)));
      p.set_base_force(Vec3(u(rng), u(rng), u(rng)));
    }
    VecX tau(p.dof());
    for (int j = 0; j < p.dof(); ++j) tau[j] = u(rng);
    p.set_joint_torques(tau);
    p.set_own_dynamics(true);
    p.derivative(0.3, y.data(), dy1.data());
    p.set_own_dynamics(false);
    p.derivative(0.3, y.data(), dy2.data());
    p.set_own_dynamics(true);
    double scale = 1.0, diff = 0.0;
    for (int k = pm.nq; k < pm.nq + pm.nv; ++k) {
      scale = std::max(scale, std::abs(dy2[size_t(k)]));
      diff = std::max(diff, std::abs(dy1[size_t(k)] - dy2[size_t(k)]));
    }
    for (int k = 0; k < pm.nq; ++k) diff = std::max(diff, std::abs(dy1[size_t(k)] - dy2[size_t(k)]));
    a.worst = std::max(a.worst, diff / scale);
    ++a.states;
  }
}

TEST(OwnDynamics, AgreesWithBulletOnEveryShippedScene) {
  std::mt19937_64 rng(20261225);
  Agreement a;
  int scenes = 0;
  for (const auto& f : fs::directory_iterator(std::string(TVSIM_SOURCE_DIR) + "/scenes")) {
    if (f.path().extension() != ".xml") continue;
    for (const char* plant : {"", "bullet"}) {
      LoadOptions o;
      if (*plant) o.overrides["plant"] = plant;
      SceneSpec s;
      try {
        s = load_scene(f.path().string(), o);
      } catch (const std::exception&) {
        continue;  // the scene has no plant switch
      }
      if (s.physics.plant == PlantKind::Analytic) continue;
      // Every shipped scene's multibody has effectors or Cartesian loads, which keep it on
      // Bullet's pass (its logs are Bullet's): its tree alone, with its joint loads, on both.
      s.elements.clear();
      std::vector<LoadSpec> joint_loads;
      for (const LoadSpec& l : s.loads)
        if (l.kind == LoadSpec::Kind::JointTorque) joint_loads.push_back(l);
      s.loads = joint_loads;
      s.statics.clear();
      for (auto& b : s.bodies) {
        b.base_collisions.clear();
        for (auto& l : b.links) l.collisions.clear();
      }
      if (s.physics.integrator == Integrator::Bullet) s.physics.integrator = Integrator::Rk4;
      auto world = make_bullet_world(s);
      ++scenes;
      for (Plant* pl : world->plants()) compare_plant(*dynamic_cast<BulletPlant*>(pl), rng, a);
    }
  }
  std::printf("[ measured ] %d scene builds, %d plants on the own pass, %d states: largest difference from Bullet's "
              "derivative %.2e (relative)\n", scenes, a.plants, a.states, a.worst);
  EXPECT_GE(a.plants, 2);
  EXPECT_LT(a.worst, 1e-12);
}

SceneSpec everything_tree(bool floating) {
  SceneSpec s;
  s.physics.gravity = Vec3(0.3, -0.2, -9.81);
  MultibodySpec b;
  b.name = "tree";
  b.fixed_base = !floating;
  b.base_pose.p = Vec3(0.2, -0.1, 1.0);
  b.base_pose.q = Quat(0.9, 0.1, -0.2, 0.3).normalized();
  b.base_inertial.mass = 3.0;
  b.base_inertial.com = Vec3(0.05, 0.02, -0.01);
  b.base_inertial.inertia << 0.1, 0.01, 0.0, 0.01, 0.2, 0.02, 0.0, 0.02, 0.15;
  auto link = [&](const std::string& name, int parent, JointType t, Vec3 axis, Vec3 pos) {
    LinkSpec l;
    l.name = name;
    l.parent = parent;
    l.joint.name = name + "_j";
    l.joint.type = t;
    l.joint.axis = axis.normalized();
    l.joint.origin.p = pos;
    l.joint.origin.q = Quat(0.95, 0.1, 0.2, -0.1).normalized();
    l.inertial.mass = 0.7 + 0.1 * double(parent + 1);
    l.inertial.com = Vec3(0.1, -0.03, 0.02);
    l.inertial.inertia << 0.02, 0.001, -0.002, 0.001, 0.03, 0.0015, -0.002, 0.0015, 0.025;
    b.links.push_back(l);
    return int(b.links.size()) - 1;
  };
  const int a = link("a", -1, JointType::Revolute, Vec3(0, 0.3, 1), Vec3(0.1, 0, 0.2));
  const int sl = link("s", a, JointType::Prismatic, Vec3(1, 0.2, 0), Vec3(0.3, 0.1, 0));
  const int f = link("f", sl, JointType::Fixed, Vec3::UnitZ(), Vec3(0.05, 0.05, 0));
  link("c", f, JointType::Revolute, Vec3(1, 0, 0.2), Vec3(0.2, 0, 0.1));
  link("d", a, JointType::Revolute, Vec3(0.1, 1, 0), Vec3(-0.2, 0.1, 0.3));
  b.links[size_t(a)].joint.armature = 0.05;
  b.links[size_t(a)].joint.stiffness = 3.0;
  b.links[size_t(a)].joint.spring_ref = 0.2;
  b.links[size_t(sl)].joint.viscous = 0.4;
  b.links[size_t(sl)].joint.armature = 0.2;
  b.links[4].joint.coulomb = 0.3;
  b.links[4].joint.viscous = 0.1;
  s.bodies.push_back(b);
  LoadSpec ld;
  ld.kind = LoadSpec::Kind::JointTorque;
  ld.link = "c";
  ld.f.kind = TimeFunction::Kind::Sine;
  ld.f.offset = VecX::Constant(1, 0.2);
  ld.f.amplitude = VecX::Constant(1, 0.5);
  ld.f.frequency = 1.3;
  s.loads.push_back(ld);
  return s;
}

TEST(OwnDynamics, AgreesWithBulletOnATreeWithEveryFeature) {
  std::mt19937_64 rng(7);
  for (bool floating : {false, true}) {
    auto world = make_bullet_world(everything_tree(floating));
    Agreement a;
    compare_plant(*dynamic_cast<BulletPlant*>(world->plants().front()), rng, a, 50);
    std::printf("[ measured ] %s tree: largest difference from Bullet's derivative %.2e (relative)\n",
                floating ? "floating" : "fixed", a.worst);
    EXPECT_EQ(a.plants, 1);
    EXPECT_LT(a.worst, 1e-12);
  }
}

TEST(OwnDynamics, AgreesWithBulletOnPeerModels) {
  const std::string dart = "/usr/share/doc/dart/data", samples = "/usr/share/mujoco/model";
  const fs::path pkgs = fs::path(testing::TempDir()) / "tvsim_own_wam_packages";
  fs::create_directories(pkgs);
  std::error_code ec;
  fs::create_directory_symlink(dart + "/urdf/wam", pkgs / "herb_description", ec);
  struct M { std::string file, format; std::vector<std::string> packages; std::optional<bool> fixed; };
  const std::vector<M> models = {
      {dart + "/urdf/wam/wam.urdf", "urdf", {pkgs.string()}, true},
      {dart + "/urdf/KR5/KR5 sixx R650.urdf", "urdf", {}, true},
      {dart + "/sdf/atlas/atlas_v3_no_head.urdf", "urdf", {}, false},
      {dart + "/urdf/drchubo/drchubo.urdf", "urdf", {dart + "/urdf"}, false},
      {samples + "/humanoid/humanoid.xml", "mjcf", {}, std::nullopt},
      {samples + "/humanoid/humanoid.xml", "mjcf", {}, true},
      {samples + "/tendon_arm/arm26.xml", "mjcf", {}, std::nullopt},
  };
  std::mt19937_64 rng(11);
  Agreement a;
  for (const M& m : models) {
    ModelImportRequest rq;
    rq.file = m.file;
    rq.format = m.format;
    rq.name = "robot";
    rq.package_path = m.packages;
    rq.fixed_base = m.fixed;
    ModelImportResult res = import_model(rq);
    SceneSpec s;
    s.physics.gravity = Vec3(0, 0, -9.81);
    s.bodies.push_back(res.body);
    auto world = make_bullet_world(s);
    compare_plant(*dynamic_cast<BulletPlant*>(world->plants().front()), rng, a, 10);
  }
  std::printf("[ measured ] %d peer models, %d states: largest difference from Bullet's derivative %.2e (relative)\n",
              a.plants, a.states, a.worst);
  EXPECT_EQ(a.plants, int(models.size()));
  EXPECT_LT(a.worst, 1e-12);
}


// Joints held on their stops are rigid in the own pass, which also gives their constraint
// forces: three links falling onto their stops (impacts, holds, releases) run the same on
// both passes, and come to rest held by the same forces.
TEST(OwnDynamics, HeldJointsAgreeWithBulletThroughImpactsAndHolds) {
  auto scene = [] {
    SceneSpec s;
    s.physics.integrator = Integrator::Rk4;
    s.physics.gravity = Vec3(0, 0, -9.81);
    MultibodySpec b;
    b.name = "chain";
    for (int i = 0; i < 3; ++i) {
      LinkSpec l;
      l.name = "l" + std::to_string(i);
      l.parent = i - 1;
      l.joint.name = "j" + std::to_string(i);
      l.joint.axis = Vec3::UnitY();
      if (i > 0) l.joint.origin.p = Vec3(0.5, 0, 0);
      l.joint.limited = true;
      l.joint.lower = -0.5;
      l.joint.upper = 0.3;
      l.joint.restitution = 0.5;
      l.joint.armature = 0.01;
      l.inertial.mass = 1.0;
      l.inertial.com = Vec3(0.25, 0, 0);
      l.inertial.inertia = Vec3(0.001, 0.5 / 24.0, 0.5 / 24.0).asDiagonal();
      b.links.push_back(l);
    }
    s.bodies.push_back(b);
    return s;
  };
  auto own = make_bullet_world(scene()), ref = make_bullet_world(scene());
  BulletPlant& po = *dynamic_cast<BulletPlant*>(own->plants().front());
  BulletPlant& pr = *dynamic_cast<BulletPlant*>(ref->plants().front());
  ASSERT_TRUE(po.own_dynamics());
  pr.set_own_dynamics(false);
  double worst = 0.0;
  for (int k = 0; k < 3000; ++k) {
    own->step(1e-3);
    ref->step(1e-3);
    worst = std::max(worst, (po.q() - pr.q()).cwiseAbs().maxCoeff());
  }
  std::printf("[ measured ] falling chain, 3 s: |q_own - q_bullet| <= %.2e rad; %ld and %ld impacts\n", worst,
              po.joint_event_stats().impacts, pr.joint_event_stats().impacts);
  EXPECT_LT(worst, 1e-9);
  for (int e = 0; e < 3; ++e) {
    EXPECT_EQ(po.joint_mode(e).mode, BulletPlant::kAtUpper);
    EXPECT_EQ(pr.joint_mode(e).mode, BulletPlant::kAtUpper);
    EXPECT_NEAR(po.joint_mode(e).force, pr.joint_mode(e).force, 1e-12 * std::abs(pr.joint_mode(e).force));
  }
}

}  // namespace
}  // namespace tvsim
