// The pouring arm's outflow (engine/physics/effectors/outflow.cc, law in
// engine/analytic/pouring_arm.h): at a fixed tilt against the closed form of Torricelli
// draining, and the Bullet arm of scenes/pouring_outflow.xml against its analytic twin.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "engine/analytic/pouring_arm.h"
#include "engine/physics/bullet_plant.h"
#include "engine/scene/load.h"
#include "engine/sim/build_world.h"
#include "engine/core/world.h"

namespace tvsim {
namespace {

ParamValue pv(const std::string& v) { return ParamValue{v, SourceLoc{"test.xml", 1}}; }

// One link welded to a fixed base at tilt theta (about y), carrying the container.
SceneSpec tilted_container(double theta) {
  SceneSpec s;
  s.physics.dt = 1e-3;
  s.physics.integrator = Integrator::Rk4;
  MultibodySpec b;
  b.name = "cup";
  LinkSpec l;
  l.name = "holder";
  l.joint.type = JointType::Fixed;
  l.joint.origin.q = Quat(Eigen::AngleAxisd(theta, Vec3::UnitY()));
  l.inertial.mass = 0.3;
  l.inertial.inertia = Vec3(1e-3, 1e-3, 1e-3).asDiagonal();
  b.links = {l};
  s.bodies.push_back(b);
  ElementSpec e;
  e.kind = "outflow";
  e.name = "pour";
  e.body = "cup";
  e.link = "holder";
  e.params = ParamMap("outflow", SourceLoc{"test.xml", 1});
  const std::initializer_list<std::pair<const char*, const char*>> kv = {
      {"R", "0.05"}, {"H", "0.2"}, {"spout_area", "4e-4"}, {"Cd", "0.6"}, {"rho", "1000"}, {"h0", "0.15"}};
  for (const auto& [k, v] : kv) e.params.set(k, pv(v));
  s.elements.push_back(e);
  return s;
}

// At fixed tilt, sqrt(h_eff) falls linearly: sqrt(h_eff(t)) = sqrt(h_eff(0)) - k t with
// k = cos(theta) Cd a sqrt(2 g) / (2 A); the mass is rho A h, h = h_eff / cos + H - R tan.
TEST(ArmPouring, OutflowAtFixedTiltMatchesTorricelliClosedForm) {
  const double theta = 1.0;  // [rad], 57 degrees: the rim dips below a 15 cm fill
  SceneSpec spec = tilted_container(theta);
  auto world = build_world(spec);
  auto& p = dynamic_cast<BulletPlant&>(*world->plants().front());
  TorricelliContainer c;
  c.R = 0.05; c.H = 0.2; c.spout_area = 4e-4; c.Cd = 0.6; c.rho = 1000;
  const double g = 9.81, ct = std::cos(theta);
  const double he0 = c.head(0.15, ct);
  ASSERT_GT(he0, 0.0);
  const double k = ct * c.Cd * c.spout_area * std::sqrt(2.0 * g) / (2.0 * c.area());
  const double t_empty_head = std::sqrt(he0) / k;
  const double dry = 0.3;
  double worst_m = 0.0, worst_total = 0.0, m_start = 0.0, m_end = 0.0;
  m_start = c.mass(0.15);
  int n = 0;
  while (world->time() < 0.9 * t_empty_head) {  // stop before h_eff -> 0 (sqrt is singular there)
    world->step(spec.physics.dt);
    const double t = world->time();
    const double s = std::sqrt(he0) - k * t;
    const double h = s * s / ct + c.H - c.R * std::tan(theta);
    VecX m;
    ASSERT_TRUE(p.truth("payload.mass", m));
    worst_m = std::max(worst_m, std::abs(m[0] - c.mass(h)));
    // The link's mass follows the payload (composite of the plant = base + link).
    worst_total = std::max(worst_total, std::abs(p.composite().mass - (1.0 + dry + m[0])));
    m_end = m[0];
    ++n;
  }
  std::printf("[ measured ] fixed tilt %.2f rad, %d steps, payload %.4f -> %.4f kg: |m - closed form| max %.3g kg, "
              "|link mass - (dry + payload)| max %.3g kg\n", theta, n, m_start, m_end, worst_m, worst_total);
  EXPECT_LT(m_end, 0.9 * m_start);  // it really drains
  // RK4 on h' = -c sqrt(h - h*) at dt = 1 ms, stopped at 10 % of the head: local errors
  // ~ dt^5 h^(5) with h^(5) ~ k^2 / h_eff^(3)...; 1e-9 kg (1e-6 relative) is generous.
  EXPECT_LT(worst_m, 1e-9);
  EXPECT_LT(worst_total, 1e-12);
}

TEST(ArmPouring, NoOutflowWhileUpright) {
  SceneSpec spec = tilted_container(0.3);  // the rim stays above a 15 cm fill (needs > 45 degrees)
  auto world = build_world(spec);
  auto& p = dynamic_cast<BulletPlant&>(*world->plants().front());
  for (int k = 0; k < 500; ++k) world->step(spec.physics.dt);
  VecX m;
  ASSERT_TRUE(p.truth("payload.mass", m));
  EXPECT_DOUBLE_EQ(m[0], 1000.0 * M_PI * 0.05 * 0.05 * 0.15);
}

SceneSpec pouring(const std::string& plant) {
  LoadOptions o;
  o.overrides["plant"] = plant;
  return load_scene(std::string(TVSIM_SOURCE_DIR) + "/scenes/pouring_outflow.xml", o);
}

// The Bullet arm and the analytic twin under the same computed-torque law (each with its
// own truth M, bias), over the whole pour of the scene (10 s). The twins differ by when the
// mass properties change: Bullet's link holds them over each step (updated after it), the
// twin's fill is continuous, an O(dt mdot) difference.
TEST(ArmPouring, BulletArmFollowsTheAnalyticTwin) {
  SceneSpec sb = pouring("bullet"), sa = pouring("analytic");
  auto wb = build_world(sb), wa = build_world(sa);
  Plant& pb = *wb->plants().front();
  Plant& pa = *wa->plants().front();
  const double dt = sb.physics.dt, T = 10.0;
  const double w = 2.0 * M_PI * 0.1, A = 0.75;
  double worst_q = 0.0, worst_m = 0.0, m0 = 0.0, m_end = 0.0, worst_M = 0.0;
  auto control = [&](Plant& p, double t) {
    Eigen::Vector2d qd_des(M_PI / 4, -M_PI / 4 - A + A * std::cos(w * t));
    Eigen::Vector2d v_des(0.0, -A * w * std::sin(w * t)), a_des(0.0, -A * w * w * std::cos(w * t));
    VecX M, b;
    p.truth("M", M);
    p.truth("bias", b);
    const Eigen::Vector2d a = a_des - 40.0 * (p.qd() - v_des) - 400.0 * (p.q() - qd_des);
    p.set_joint_torques(Eigen::Map<const Eigen::Matrix2d>(M.data()) * a + b);
    return M;
  };
  VecX m;
  pa.truth("payload.mass", m);
  m0 = m[0];
  const long steps = std::lround(T / dt), every = 4;  // control every 2 ms
  for (long k = 0; k < steps; ++k) {
    const double t = double(k) * dt;
    if (k % every == 0) {
      const VecX Mb = control(pb, t), Ma = control(pa, t);
      worst_M = std::max(worst_M, (Mb - Ma).cwiseAbs().maxCoeff());
    }
    wb->step(dt);
    wa->step(dt);
    worst_q = std::max(worst_q, (pb.q() - pa.q()).cwiseAbs().maxCoeff());
    VecX mb, ma;
    pb.truth("payload.mass", mb);
    pa.truth("payload.mass", ma);
    worst_m = std::max(worst_m, std::abs(mb[0] - ma[0]));
    m_end = ma[0];
  }
  std::printf("[ measured ] pour 10 s: payload %.4f -> %.4f kg; Bullet vs twin: |dm| max %.3g kg, |dq| max %.3g rad, "
              "|dM| max %.3g kg m^2\n", m0, m_end, worst_m, worst_q, worst_M);
  EXPECT_LT(m_end, 0.8 * m0);  // a real pour
  // mdot <= 0.25 kg/s, dt = 0.5 ms: the hold of the mass properties over a step shifts the
  // Bullet history by at most ~ mdot dt / 2 per step, not accumulating in m (the flow
  // depends on the tilt, which both track), so 1e-3 kg (0.1 % of the payload).
  EXPECT_LT(worst_m, 1e-3);
  EXPECT_LT(worst_q, 1e-3);
  EXPECT_LT(worst_M, 1e-3);
}

}  // namespace
}  // namespace tvsim
