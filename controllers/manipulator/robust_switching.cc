// "robust_switching": the robust baseline of seed 001, eqs. (22)-(23), per joint a:
//   tau_a = Ihat_a qr_ddot_a + fv_a qd_a + fc_a sgn(qd_a) - Kv_a ev_a - Us_a sw(ev_a),
//   Us_a  = Us_a_qrdd |qr_ddot_a| + Us_a_qd |qd_a| + Us_a_const
// (the seed: Ihat = 3, Us > 1.5 |qr_ddot| + 18.8 |qd| + 120). e, ev, qr as in taylor_law.h.
// Parameters: Ihat [kg m^2], fv, fc, Kv, Lambda, Us_qrdd [kg m^2], Us_qd [N m s/rad],
//   Us_const [N m] (each one number or one per joint), switch "sgn" | "sat" with boundary
//   [rad/s], joints, trajectory (offset, amplitude, frequency, phase), transient.
// Channels: <ctl>.e<j>, .ev<j>, .tau<j>, .U (.U<j> for several joints). Metrics: tracking.h's.
#include <algorithm>
#include <cmath>

#include "controllers/basic/tracking.h"
#include "controllers/common/text.h"
#include "controllers/manipulator/manipulator.h"

namespace tvsim {

namespace {

class RobustSwitchingController : public Controller {
 public:
  void init(ControllerContext& ctx) override {
    const ParamMap& pm = *ctx.params;
    name_ = ctx.name;
    sel_ = JointSelection::from_params(pm, ctx.plant->dof());
    const int n = sel_.size();
    traj_ = SineTrajectory::from_params(pm, n);
    ihat_ = param_vector(pm, "Ihat", n);
    fv_ = param_vector(pm, "fv", n, 0.0);
    fc_ = param_vector(pm, "fc", n, 0.0);
    kv_ = param_vector(pm, "Kv", n);
    lambda_ = param_vector(pm, "Lambda", n);
    us_a_ = param_vector(pm, "Us_qrdd", n, 0.0);
    us_b_ = param_vector(pm, "Us_qd", n, 0.0);
    us_c_ = param_vector(pm, "Us_const", n, 0.0);
    const std::string sw = pm.string("switch", "sgn");
    if (sw == "sat") {
      boundary_ = pm.positive("boundary");
    } else if (sw != "sgn") {
      pm.fail("switch", text::cat("expected 'sgn' or 'sat', got '", sw, "'"));
    }
    stats_.configure(name_, sel_, pm.non_negative("transient", 0.5));
    pm.reject_unread();
    e_ = ev_ = tau_ = U_ = VecX::Zero(n);
    for (int a = 0; a < n; ++a) {
      const int k = sel_.index[size_t(a)] + 1;
      ctx.channels->add(text::cat(name_, ".e", k), "rad", text::cat("tracking error q_d - q, joint ", k), [this, a] { return e_[a]; });
      ctx.channels->add(text::cat(name_, ".ev", k), "rad/s", text::cat("sliding variable ev = e_dot + Lambda e, joint ", k), [this, a] { return ev_[a]; });
      ctx.channels->add(text::cat(name_, ".tau", k), "N m", text::cat("commanded torque, joint ", k), [this, a] { return tau_[a]; });
      ctx.channels->add(text::cat(name_, ".U", n > 1 ? std::to_string(k) : std::string()), "N m", text::cat("switching gain Us, joint ", k),
                        [this, a] { return U_[a]; });
    }
  }

  void update(double t, Plant& plant) override {
    VecX q_des, qd_des, qdd_des;
    traj_.eval(t, q_des, qd_des, qdd_des);
    const VecX q = sel_.gather(plant.q()), qd = sel_.gather(plant.qd());
    e_ = q - q_des;
    const VecX e_dot = qd - qd_des;
    ev_ = e_dot + lambda_.cwiseProduct(e_);
    const VecX qr_ddot = qdd_des - lambda_.cwiseProduct(e_dot);
    for (int a = 0; a < e_.size(); ++a) {
      U_[a] = us_a_[a] * std::fabs(qr_ddot[a]) + us_b_[a] * std::fabs(qd[a]) + us_c_[a];
      const double w = boundary_ > 0.0 ? std::clamp(ev_[a] / boundary_, -1.0, 1.0) : sgn(ev_[a]);
      tau_[a] = ihat_[a] * qr_ddot[a] + fv_[a] * qd[a] + fc_[a] * sgn(qd[a]) - kv_[a] * ev_[a] - U_[a] * w;
    }
    plant.set_joint_torques(sel_.scatter(tau_));
    stats_.add(t, e_, tau_);
  }

  void finish(Metrics& m) override { stats_.publish(m); }

 private:
  std::string name_;
  JointSelection sel_;
  SineTrajectory traj_;
  VecX ihat_, fv_, fc_, kv_, lambda_, us_a_, us_b_, us_c_;
  double boundary_ = 0.0;  // 0 = sgn
  VecX e_, ev_, tau_, U_;
  TrackingStats stats_;
};

}  // namespace

std::unique_ptr<Controller> make_robust_switching_controller() { return std::make_unique<RobustSwitchingController>(); }

ParamDecls robust_switching_params() {
  using enum ParamType;
  return ParamDecls("robust switching law (seed 001, eqs. 22-23): tau = Ihat qr_ddot + friction - Kv ev - Us sw(ev)")
      .required("Ihat", Numbers, "kg m^2", "constant inertia estimate (1 number, or one per driven joint)")
      .optional("fv", Numbers, "N m s/rad", "0", "viscous friction compensated (1 number, or one per joint)")
      .optional("fc", Numbers, "N m", "0", "Coulomb friction compensated, fc sgn(qd) (1 number, or one per joint)")
      .required("Kv", Numbers, "N m s/rad", "gain on ev = e_dot + Lambda e (1 number, or one per joint)")
      .required("Lambda", Numbers, "1/s", "sliding-variable slope (1 number, or one per joint)")
      .optional("Us_qrdd", Numbers, "kg m^2", "0", "switching gain Us = Us_qrdd |qr_ddot| + Us_qd |qd| + Us_const: first term")
      .optional("Us_qd", Numbers, "N m s/rad", "0", "switching gain: coefficient of |qd|")
      .optional("Us_const", Numbers, "N m", "0", "switching gain: constant term")
      .choice("switch", {"sgn", "sat"}, "sgn", "sw(ev): sgn(ev), or sat(ev / boundary)")
      .optional("boundary", Number, "rad/s", "", "boundary-layer width of sat (required with switch=sat)")
      .include(joint_selection_params())
      .include(trajectory_params())
      .include(transient_param());
}

}  // namespace tvsim
