// Seed 001's two-link experiment on Bullet (scenes/twolink_experiment.xml, plant=bullet):
// link 1's effective inertia and disturbance, measured from Bullet's dynamics (truth
// "link1.I", "link1.d"), equal eqs. (34)-(35) evaluated at Bullet's own state; the
// resolver quantises what a controller reads and nothing else.
#include <gtest/gtest.h>

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <cmath>
#include <cstdio>

#include "engine/analytic/two_link.h"
#include "engine/physics/bullet_plant.h"
#include "engine/scene/load.h"
#include "engine/sim/build_world.h"
#include "engine/core/world.h"

namespace tvsim {
namespace {

SceneSpec experiment(const std::string& plant) {
  LoadOptions o;
  o.overrides["plant"] = plant;
  return load_scene(std::string(TVSIM_SOURCE_DIR) + "/scenes/twolink_experiment.xml", o);
}

TEST(ArmTwoLinkBullet, Link1InertiaAndDisturbanceEqualEquations34And35) {
  SceneSpec spec = experiment("bullet");
  auto world = build_world(spec);
  auto& p = dynamic_cast<BulletPlant&>(*world->plants().front());
  ASSERT_EQ(p.dof(), 2);
  TwoLinkParams tp;  // p1 = 3.4, p2 = 0.4, p3 = 0.3
  tp.fv = Eigen::Vector2d(0.01, 0.2);
  tp.fc = Eigen::Vector2d(3.0, 0.0);
  const double dt = spec.physics.dt;
  double worst_I = 0.0, worst_d = 0.0, d_max = 0.0, I_min = 10.0, I_max = 0.0;
  // Link 1 gets a slow torque so that q1 and qd1 are not zero; link 2 spins up under 4 N m.
  for (int k = 1; k <= 30000; ++k) {  // 3 s
    const double t = world->time();
    p.set_joint_torques(Eigen::Vector2d(10.0 * std::sin(2.0 * t), 0.0));
    world->step(dt);
    if (k % 100) continue;
    const btMultiBody* mb = p.multibody();
    const Eigen::Vector2d q(mb->getJointPos(0), mb->getJointPos(1)), qd(mb->getJointVel(0), mb->getJointVel(1));
    VecX I, d;
    ASSERT_TRUE(p.truth("link1.I", I));
    ASSERT_TRUE(p.truth("link1.d", d));
    const double u2_net = 4.0 + p.joint_torques()[1] - tp.fv[1] * qd[1];
    const double I_ref = two_link_link1_inertia(tp, q), d_ref = two_link_link1_disturbance(tp, q, qd, u2_net);
    worst_I = std::max(worst_I, std::abs(I[0] - I_ref));
    worst_d = std::max(worst_d, std::abs(d[0] - d_ref));
    d_max = std::max(d_max, std::abs(d_ref));
    I_min = std::min(I_min, I_ref);
    I_max = std::max(I_max, I_ref);
  }
  const double qd2 = p.qd()[1];
  std::printf("[ measured ] link1.I - eq.34: max %.3g kg m^2 (I in [%.4f, %.4f]); link1.d - eq.35: max %.3g N m "
              "(|d| up to %.1f N m); qd2 = %.2f rad/s at 3 s\n", worst_I, I_min, I_max, worst_d, d_max, qd2);
  EXPECT_NEAR(I_min, 2.775, 0.01);
  EXPECT_NEAR(I_max, 3.0, 0.01);
  // Round-off of the probing (differences of accelerations of size ~100 rad/s^2 with unit
  // torques, then an inverse): a few 1e-13 relative; 1e-10 absolute leaves room.
  EXPECT_LT(worst_I, 1e-10);
  EXPECT_LT(worst_d, 1e-9 * std::max(1.0, d_max));
}

TEST(ArmTwoLinkBullet, ResolverQuantisesOnlyWhatTheControllerReads) {
  SceneSpec spec = experiment("bullet");
  auto world = build_world(spec);
  auto& p = dynamic_cast<BulletPlant&>(*world->plants().front());
  p.set_joint_torques(Eigen::Vector2d(1.0, 0.0));
  const double count = 2.0 * M_PI / 156400.0;
  double worst = 0.0;
  for (int k = 0; k < 2000; ++k) {
    world->step(spec.physics.dt);
    const VecX q = p.q();
    for (int j = 0; j < 2; ++j) {
      const double exact = p.multibody()->getJointPos(j);
      worst = std::max(worst, std::abs(q[j] - exact));
      EXPECT_NEAR(q[j] / count, std::round(q[j] / count), 1e-6);
    }
  }
  std::printf("[ measured ] |q_read - q| max %.3g rad (half a count: %.3g rad)\n", worst, 0.5 * count);
  EXPECT_LE(worst, 0.5 * count * (1.0 + 1e-9));
  EXPECT_GT(worst, 0.1 * count);  // quantisation really happens
}

}  // namespace
}  // namespace tvsim
