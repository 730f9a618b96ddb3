// The attitude controllers of seed 000 on the analytic plant and on a Bullet floating base,
// from one scene switch (plant=analytic|bullet): a scene holds both twins, the paper's plant
// with m = 0 (constant inertia H, scenes/paper_sac.xml's numbers) and a rigid Bullet
// spacecraft with the same inertia, mass and torque limit. One controller object is run on
// the analytic plant, reset, re-initialised on the Bullet plant and run again, each time
// by the run loop (Simulation); the two attitude-error and torque histories are compared
// at every control update.
//
// Both plants are integrated by tvsim's RK4 at the same dt with the same zero-order-held
// torque, and the ODE is the same (H w_dot = tau - w x H w, q_dot = 1/2 q (x) w), so the
// runs differ only by how each evaluates it: Euler's equations solved with an LDLT of H
// (analytic) against Featherstone's articulated-body algorithm on the 6-dof floating base
// (Bullet), and the quaternion handling of each integrator. Those are round-off (1e-16
// relative) per evaluation; the closed loop is stable, so they accumulate at most linearly
// over the 20 000 steps (measured 1e-14 rad for every law, SAC with its boundary layer
// included). Tolerance: 1e-9 rad on the error and 1e-8 N m on the torque for every law.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "controllers/attitude/attitude_controller.h"
#include "controllers/builtin.h"
#include "tvsim/attitude.h"
#include "tvsim/error.h"
#include "engine/scene/load.h"
#include "engine/sim/simulation.h"
#include "tests/unit/analytic_loop.h"
#include "engine/core/world.h"

namespace tvsim {
namespace {

// The paper's H and initial Gibbs vector; the Bullet base starts at the same attitude.
std::string twin_scene() {
  const Quat q0 = attitude::quat_from_gibbs(Vec3(0.3, -0.2, 0.1));
  return fmt::format(R"(<tvsim title="SAC on the analytic and the Bullet rigid spacecraft">
  <param name="plant" value="analytic"/>
  <param name="controller" value="sac"/>
  <param name="noise" value="0"/>
  <param name="attitude_sensor" value="truth"/>
  <param name="rate_sensor" value="truth"/>
  <physics dt="0.001" duration="20" plant="${{plant}}" integrator="rk4" gravity="0 0 0"/>
  <analytic model="spacecraft_paper" name="sc" H="20 1.2 0.9 17 1.4 15" m="0" eta="0.2"
            x0="0.3 -0.2 0.1" w0="0 0 0" mass="150" torque_limit="10"/>
  <multibody name="sc_bullet" base="floating">
    <base pos="0 0 0" quat="{:.17g} {:.17g} {:.17g} {:.17g}" angular_velocity="0 0 0">
      <inertial mass="150" com="0 0 0" inertia="20 1.2 0.9 17 1.4 15"/>
    </base>
    <torque_actuator name="ideal" limit="10"/>
    <sensor name="star" type="attitude" noise="${{noise}}" period="0.001"/>
    <sensor name="gyro" type="rate" noise="${{noise}}" period="0.001"/>
  </multibody>
  <controller name="ctl" type="${{controller}}" period="0.01"
              attitude_sensor="${{attitude_sensor}}" rate_sensor="${{rate_sensor}}"
              Lambda="1" P="30" Gamma="200" ahat0="10 0.6 0.45 8.5 0.7 7.5"
              law="sat" phi="0.01" representation="gibbs" transient="10"
              xd_offset="0 0 0" xd_amp="0.2 0.2 0.1" xd_omega="0.5 0.3 0.4" xd_phase="0 1 1.5707963267948966"/>
</tvsim>
)",
                     q0.w(), q0.x(), q0.y(), q0.z());
}

struct History {
  std::vector<double> err;   // [rad] attitude error angle at each update
  std::vector<Vec3> tau;     // [N m] commanded torque
  std::vector<attitude::Vec6> ahat;
  std::vector<double> s_norm;  // |s| [1/s]
  std::vector<double> kappa;   // switching gain [N m s]
  std::map<std::string, double> metrics;
};

// Drives the test's controller object from the run loop: the registry's type for it
// hands the loop this proxy, so one object can run on both twins in turn.
class Borrowed : public Controller {
 public:
  explicit Borrowed(Controller& c) : c_(c) {}
  void init(ControllerContext& ctx) override { c_.init(ctx); }
  void reset() override { c_.reset(); }
  void update(double t, Plant& plant) override { c_.update(t, plant); }
  void finish(Metrics& metrics) override { c_.finish(metrics); }

 private:
  Controller& c_;
};

// Runs `ctl` (already created) on the scene's plant for `plant` = analytic | bullet, on the
// real run loop (Simulation, no files); the history is taken right after each update.
History run(Controller& ctl, const std::string& plant, const std::string& controller,
            const std::map<std::string, std::string>& extra = {}) {
  LoadOptions o;
  o.overrides = extra;
  o.overrides["plant"] = plant;
  o.overrides["controller"] = controller;
  const SceneSpec spec = parse_scene_string(twin_scene(), "sac_twin.xml", o);
  ControllerRegistry builtins, reg;
  register_attitude_controllers(builtins);
  auto borrow = [&ctl]() -> std::unique_ptr<Controller> { return std::make_unique<Borrowed>(ctl); };
  if (auto decls = builtins.params(controller)) reg.add(controller, borrow, *decls);
  else reg.add(controller, borrow);
  RunOptions opt;
  opt.quiet = true;
  opt.frames = false;
  opt.plots = false;
  Simulation sim(spec, opt, &reg);
  // The controller has no body: it controls the first plant of the world, the analytic
  // "sc" or the Bullet "sc_bullet" (a plant="bullet" world holds only the multibodies).
  EXPECT_EQ(sim.world().plants().size(), 1u);
  EXPECT_EQ(sim.world().plants().front()->name(), plant == "analytic" ? "sc" : "sc_bullet");
  const ControllerSpec& cs = spec.controllers.at(0);
  auto& att = dynamic_cast<AttitudeController&>(ctl);
  History h;
  sim.bus().subscribe("test:history", Phase::PreStep, cs.period, [&](const StepInfo&) {
    h.err.push_back(att.error_angle());
    h.tau.push_back(att.torque());
    h.ahat.push_back(att.ahat());
    h.s_norm.push_back(att.tracking().s.norm());
    h.kappa.push_back(att.kappa());
  });
  const RunResult r = sim.run();
  EXPECT_EQ(r.status, RunStatus::Done) << r.reason;
  h.metrics = testing::summary_metrics(r.summary).values;
  return h;
}

struct Diff {
  double err = 0, tau = 0, ahat = 0, err_max = 0;
  double tau_away = 0;  // torque difference where kappa < 1e3 N m s
  double kappa_at = 0;  // kappa where the torques differ most
  double kappa_max = 0;
};

Diff compare(const History& a, const History& b) {
  EXPECT_EQ(a.err.size(), b.err.size());
  Diff d;
  for (size_t i = 0; i < std::min(a.err.size(), b.err.size()); ++i) {
    d.err = std::max(d.err, std::abs(a.err[i] - b.err[i]));
    d.ahat = std::max(d.ahat, (a.ahat[i] - b.ahat[i]).cwiseAbs().maxCoeff());
    d.err_max = std::max(d.err_max, a.err[i]);
    const double dt = (a.tau[i] - b.tau[i]).cwiseAbs().maxCoeff();
    if (dt >= d.tau) d.kappa_at = a.kappa[i];
    d.tau = std::max(d.tau, dt);
    d.kappa_max = std::max(d.kappa_max, a.kappa[i]);
    if (a.kappa[i] < 1e3) d.tau_away = std::max(d.tau_away, dt);
  }
  return d;
}

class SacBulletTwin : public ::testing::TestWithParam<const char*> {};

TEST_P(SacBulletTwin, SameControllerObjectAgreesOnAnalyticAndBulletPlants) {
  const std::string type = GetParam();
  ControllerRegistry reg;
  register_attitude_controllers(reg);
  std::unique_ptr<Controller> ctl = reg.create(type);
  const History ha = run(*ctl, "analytic", type);
  const History hb = run(*ctl, "bullet", type);  // the same object, re-initialised
  const Diff d = compare(ha, hb);
  std::printf("[ measured ] %s, 20 s, rk4 dt = 1 ms, control 10 ms: max |err_analytic - err_bullet| = %.3g rad "
              "(errors up to %.3g rad), max |dtau| = %.3g N m (kappa there %.3g N m s, largest %.3g; %.3g N m where kappa < 1e3), "
              "max |d ahat| = %.3g kg m^2; RMS error after 10 s: %.6g rad (analytic), %.6g rad (bullet)\n",
              type.c_str(), d.err, d.err_max, d.tau, d.kappa_at, d.kappa_max, d.tau_away, d.ahat, ha.metrics.at("ctl.err_rms"),
              hb.metrics.at("ctl.err_rms"));
  // The loop does something: a 0.9 rad initial error, tracked down (PD, with no model,
  // keeps a 0.1-0.3 rad tracking error).
  EXPECT_GT(d.err_max, 0.5);
  EXPECT_LT(ha.err.back(), 0.2 * d.err_max);
  EXPECT_LT(d.err, 1e-9);
  EXPECT_LT(d.ahat, 1e-8);
  // Torques agree to round-off (measured 1e-13..1.3e-12 N m), SAC's too: its boundary-layer
  // gain (sac_kappa) is continuous at s = 0, kappa s -> 0, so the loop does not amplify the
  // round-off difference between the two plants' evaluations (the seed's sat form, whose
  // kappa grew like |Y ahat| / |s|, up to 7.6e4 N m s here, did: 2e-5 N m).
  EXPECT_LT(d.tau, 1e-8);
  EXPECT_NEAR(ha.metrics.at("ctl.err_rms"), hb.metrics.at("ctl.err_rms"), 1e-9);
}

// attitude_sensor / rate_sensor: with noise-free sensors sampled every step the controller
// sees the truth (the sample taken at the end of step k is what it reads at the start of
// step k + 1), so the run equals the truth run to round-off (the measured quaternion is
// renormalised); with noise it differs, and stays on track.
TEST(SacSensors, NoiseFreeSensorsReproduceTheTruthRunAndNoiseChangesIt) {
  ControllerRegistry reg;
  register_attitude_controllers(reg);
  std::unique_ptr<Controller> ctl = reg.create("adaptive_slotine_li");
  const std::map<std::string, std::string> sensed{{"attitude_sensor", "star"}, {"rate_sensor", "gyro"}};
  const History truth = run(*ctl, "bullet", "adaptive_slotine_li");
  const History clean = run(*ctl, "bullet", "adaptive_slotine_li", sensed);
  auto noisy_set = sensed;
  noisy_set["noise"] = "1e-3";
  const History noisy = run(*ctl, "bullet", "adaptive_slotine_li", noisy_set);
  const Diff dc = compare(truth, clean), dn = compare(truth, noisy);
  std::printf("[ measured ] sensors, noise 0: max |d err| = %.3g rad; noise 1e-3: max |d err| = %.3g rad, "
              "RMS error after 10 s %.4g rad (truth %.4g rad)\n", dc.err, dn.err,
              noisy.metrics.at("ctl.err_rms"), truth.metrics.at("ctl.err_rms"));
  EXPECT_LT(dc.err, 1e-9);
  EXPECT_GT(dn.err, 1e-5);
  EXPECT_LT(noisy.metrics.at("ctl.err_rms"), 2.0 * truth.metrics.at("ctl.err_rms"));
  // A sensor the plant does not have is an input error naming the parameter.
  auto bad = sensed;
  bad["attitude_sensor"] = "nope";
  try {
    run(*ctl, "bullet", "adaptive_slotine_li", bad);
    ADD_FAILURE() << "no error for an unknown sensor";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no attitude sensor named 'nope'"), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(Controllers, SacBulletTwin,
                         ::testing::Values("sac", "adaptive_slotine_li", "pd_attitude", "computed_torque_attitude"));

}  // namespace
}  // namespace tvsim
