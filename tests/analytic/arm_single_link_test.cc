// Seed 001's single link on Bullet (scenes/single_link_*.xml, plant=bullet): a link with a
// 2 kg slider driven along r(t) by <prescribed_motion> so that I(t) = 3 + 1.5 sin(4 pi t),
// against the analytic eq. (21) (plant=analytic) of the same scene.
#include <gtest/gtest.h>

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <cmath>
#include <cstdio>

#include "engine/physics/bullet_plant.h"
#include "engine/scene/load.h"
#include "engine/sim/build_world.h"
#include "engine/core/world.h"

namespace tvsim {
namespace {

SceneSpec single_link_scene(const std::string& plant) {
  LoadOptions o;
  o.overrides["plant"] = plant;
  return load_scene(std::string(TVSIM_SOURCE_DIR) + "/scenes/single_link_taylor.xml", o);
}

double I_true(double t) { return 3.0 + 1.5 * std::sin(4.0 * M_PI * t); }
double Idot_true(double t) { return 1.5 * 4.0 * M_PI * std::cos(4.0 * M_PI * t); }
double d_true(double t) { return 120.0 * std::sin(3.0 * M_PI * t); }

// The effective inertia that Bullet's dynamics give joint 1 (probed through truth "M") and
// the disturbance it sees. The slider is a point mass on a radial line: I = I_rest + m r^2
// exactly, so the only error is the slider's path error dI = 2 m r dr (r <= 1.33 m, m = 2 kg).
TEST(ArmSingleLinkBullet, EffectiveInertiaIsThePrescribedInertia) {
  SceneSpec spec = single_link_scene("bullet");
  auto world = build_world(spec);
  auto& p = dynamic_cast<BulletPlant&>(*world->plants().front());
  ASSERT_EQ(p.dof(), 1);
  p.set_joint_torques(VecX::Constant(1, 20.0));
  const int slider = p.link_index("slider");
  const double m = 2.0, dt = spec.physics.dt;
  double worst_I = 0.0, worst_d = 0.0, worst_path = 0.0;
  for (int k = 1; k <= 10000; ++k) {  // 1 s
    world->step(dt);
    if (k % 50) continue;
    const double t = world->time();
    VecX M, I, d;
    ASSERT_TRUE(p.truth("M", M));
    ASSERT_TRUE(p.truth("link1.I", I));
    ASSERT_TRUE(p.truth("link1.d", d));
    const double r = p.multibody()->getJointPos(slider);
    const double r_des = std::sqrt((I_true(t) - 1.0) / m);
    worst_path = std::max(worst_path, std::abs(r - r_des));
    worst_I = std::max({worst_I, std::abs(M[0] - I_true(t)), std::abs(I[0] - I_true(t))});
    // I qdd = tau - f + d_eff with d_eff = d(t) - Idot qd (eq. 21).
    const double qd = p.qd()[0];
    worst_d = std::max(worst_d, std::abs(d[0] - (d_true(t) - Idot_true(t) * qd)));
  }
  std::printf("[ measured ] slider path error max %.3g m; |I_bullet - I(t)| max %.3g kg m^2; "
              "|d_bullet - (d - Idot qd)| max %.3g N m\n", worst_path, worst_I, worst_d);
  // The path error of RK4 at 0.1 ms with the exact feed-forward force is far below 1e-9 m;
  // 2 m r dr then bounds dI by 2 * 2 * 1.33 * 1e-9 ~ 5e-9, plus probing round-off (1e-12).
  EXPECT_LT(worst_path, 1e-9);
  EXPECT_LT(worst_I, 1e-8);
  // d: the same I error times qdd (|qdd| < 100 rad/s^2 here) and Idot's error times qd.
  EXPECT_LT(worst_d, 1e-6);
}

// Open loop (no controller, tau = 0): the disturbance drives both twins from rest for 2 s.
// Same ODE, same RK4 step: they differ by the slider's path error (~1e-10 m). Coulomb
// friction is off in both: the Bullet plant's sticks (at qd = 0 the joint stays at rest
// while |d| < fc, reversals located inside the step; engine/physics/joint_events.h, held to
// closed forms in joint_events_test.cc), eq. (21)'s sgn(qd) chatters there instead, so
// with it the twins part at every reversal (by 1.1e-4 rad over these 2 s).
TEST(ArmSingleLinkBullet, TrajectoryAgreesWithEquation21) {
  SceneSpec sb = single_link_scene("bullet"), sa = single_link_scene("analytic");
  sb.bodies.at(0).links.at(0).joint.coulomb = 0.0;
  sa.analytic->params.set("fc", ParamValue{"0", {}});
  auto wb = build_world(sb), wa = build_world(sa);
  Plant& pb = *wb->plants().front();
  Plant& pa = *wa->plants().front();
  pb.set_joint_torques(VecX::Zero(1));
  pa.set_joint_torques(VecX::Zero(1));
  double worst_q = 0.0, worst_qd = 0.0, q_max = 0.0;
  for (int k = 0; k < 20000; ++k) {
    wb->step(sb.physics.dt);
    wa->step(sa.physics.dt);
    worst_q = std::max(worst_q, std::abs(pb.q()[0] - pa.q()[0]));
    worst_qd = std::max(worst_qd, std::abs(pb.qd()[0] - pa.qd()[0]));
    q_max = std::max(q_max, std::abs(pa.q()[0]));
  }
  std::printf("[ measured ] open loop 2 s: |q_bullet - q_eq21| max %.3g rad, |qd| diff max %.3g rad/s "
              "(|q| up to %.3g rad)\n", worst_q, worst_qd, q_max);
  EXPECT_GT(q_max, 0.1);  // the disturbance really moves the link
  // The slider's path error (< 1e-11 m, first test) changes I by < 3e-11 kg m^2, i.e. a
  // relative 1e-11 of the inertia; over 2 s of |qdd| ~ 40 rad/s^2 that moves q by far
  // less than 1e-8 rad (measured: 4e-11).
  EXPECT_LT(worst_q, 1e-8);
  EXPECT_LT(worst_qd, 1e-7);
}

}  // namespace
}  // namespace tvsim
