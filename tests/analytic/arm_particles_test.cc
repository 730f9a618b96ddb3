// The particle payload (engine/physics/effectors/particles.cc): 100 spheres in an open
// box welded to a fixed base, on Bullet's own stepping. Upright, the box holds them all;
// tipped over, they spill and the mass inside only falls.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "engine/physics/bullet_plant.h"
#include "engine/core/world.h"
#include "engine/sim/build_world.h"

namespace tvsim {
namespace {

SceneSpec box_of_particles(double tilt) {
  SceneSpec s;
  s.physics.dt = 1e-3;
  s.physics.integrator = Integrator::Bullet;
  MultibodySpec b;
  b.name = "box";
  b.base_pose.p = Vec3(0, 0, 1);
  LinkSpec l;
  l.name = "cup";
  l.joint.type = JointType::Fixed;
  l.joint.origin.q = Quat(Eigen::AngleAxisd(tilt, Vec3::UnitY()));
  l.inertial.mass = 1.0;
  l.inertial.inertia = Vec3(0.01, 0.01, 0.01).asDiagonal();
  auto box = [](Vec3 size, Vec3 pos) {
    GeometrySpec g;
    g.kind = GeometrySpec::Kind::Box;
    g.size = size;
    g.origin.p = pos;
    return g;
  };
  l.collisions = {box({0.12, 0.12, 0.01}, {0, 0, -0.005}), box({0.01, 0.12, 0.13}, {0.055, 0, 0.06}),
                  box({0.01, 0.12, 0.13}, {-0.055, 0, 0.06}), box({0.1, 0.01, 0.13}, {0, 0.055, 0.06}),
                  box({0.1, 0.01, 0.13}, {0, -0.055, 0.06})};
  b.links = {l};
  s.bodies.push_back(b);
  ElementSpec e;
  e.kind = "particles";
  e.name = "water";
  e.body = "box";
  e.link = "cup";
  e.params = ParamMap("particles", SourceLoc{"test.xml", 1});
  const std::initializer_list<std::pair<const char*, const char*>> kv = {
      {"count", "100"}, {"radius", "0.008"}, {"density", "1000"}, {"size", "0.1 0.1 0.12"}};
  for (const auto& [k, v] : kv) e.params.set(k, ParamValue{v, SourceLoc{"test.xml", 2}});
  s.elements.push_back(e);
  return s;
}

// Returns the number inside after each step.
std::vector<double> run(double tilt, double seconds) {
  SceneSpec spec = box_of_particles(tilt);
  auto world = build_world(spec);
  Plant& p = *world->plants().front();
  std::vector<double> inside;
  for (long k = 0; k < std::lround(seconds / spec.physics.dt); ++k) {
    world->step(spec.physics.dt);
    VecX n;
    EXPECT_TRUE(p.truth("water.inside", n));
    inside.push_back(n[0]);
  }
  EXPECT_EQ(world->check_finite(), "");
  return inside;
}

TEST(ArmParticles, UprightContainerHoldsItsParticles) {
  const auto inside = run(0.0, 1.0);
  const double lowest = *std::min_element(inside.begin(), inside.end());
  std::printf("[ measured ] upright, 1 s: particles inside min %.0f of 100\n", lowest);
  EXPECT_EQ(lowest, 100.0);
}

TEST(ArmParticles, TippedContainerSpillsAndTheMassInsideOnlyFalls) {
  const auto inside = run(2.0, 1.5);  // 115 degrees: the open top faces down-sideways
  long rises = 0;
  for (size_t k = 1; k < inside.size(); ++k) rises += inside[k] > inside[k - 1];
  std::printf("[ measured ] tipped 2.0 rad, 1.5 s: inside %.0f -> %.0f, steps where it rose: %ld\n", inside.front(),
              inside.back(), rises);
  EXPECT_LT(inside.back(), 50.0);
  EXPECT_EQ(rises, 0);
}

}  // namespace
}  // namespace tvsim
