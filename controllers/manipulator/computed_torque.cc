// "computed_torque": the oracle that knows the plant's true model, read through
// Plant::truth() at each call (analytic plants provide the keys; a plant that does not is
// refused at init):
//   mode "full"  (default): tau = M (qdd_d - Kd e_dot - Kp e) + bias, with truth "M" (n x n,
//                column-major) and "bias" (everything else: M qdd + bias = tau). Drives all joints.
//   mode "link1": tau1 = I (qdd_d1 - Kd e_dot1 - Kp e1) - d + f1 on joint 1 only, with truth
//                "link1.I", "link1.d" (seed 001 eqs. 33-36) and "friction" (f1); the other
//                joints get zero (the two-link experiment spins link 2 with the plant's u2).
// The truth is sampled at the call and held, so between calls the cancellation is only as
// good as the zero-order hold. Parameters: mode, Kp [1/s^2], Kd [1/s], trajectory, transient.
// Channels: <ctl>.e<j> [rad], .tau<j> [N m]. Metrics: tracking.h's.
#include "controllers/basic/tracking.h"
#include "controllers/common/text.h"
#include "controllers/manipulator/manipulator.h"

namespace tvsim {

namespace {

class ComputedTorqueController : public Controller {
 public:
  void init(ControllerContext& ctx) override {
    const ParamMap& pm = *ctx.params;
    name_ = ctx.name;
    const std::string mode = pm.string("mode", "full");
    const int dof = ctx.plant->dof();
    VecX probe;
    if (mode == "full") {
      link1_ = false;
      for (int i = 0; i < dof; ++i) sel_.index.push_back(i);
      if (!ctx.plant->truth("M", probe) || !ctx.plant->truth("bias", probe))
        pm.fail("mode", text::cat("plant '", ctx.plant->name(), "' does not provide the truth 'M' and 'bias' this oracle needs"));
    } else if (mode == "link1") {
      link1_ = true;
      sel_.index.push_back(0);
      if (!ctx.plant->truth("link1.I", probe) || !ctx.plant->truth("link1.d", probe) ||
          !ctx.plant->truth("friction", probe))
        pm.fail("mode", text::cat("plant '", ctx.plant->name(), "' does not provide 'link1.I', 'link1.d' and 'friction'"));
    } else {
      pm.fail("mode", text::cat("expected 'full' or 'link1', got '", mode, "'"));
    }
    sel_.plant_dof = dof;
    const int n = sel_.size();
    kp_ = param_vector(pm, "Kp", n);
    kd_ = param_vector(pm, "Kd", n);
    traj_ = SineTrajectory::from_params(pm, n);
    stats_.configure(name_, sel_, pm.non_negative("transient", 0.5));
    pm.reject_unread();
    e_ = tau_ = VecX::Zero(n);
    for (int a = 0; a < n; ++a) {
      const int k = sel_.index[size_t(a)] + 1;
      ctx.channels->add(text::cat(name_, ".e", k), "rad", text::cat("tracking error q_d - q, joint ", k), [this, a] { return e_[a]; });
      ctx.channels->add(text::cat(name_, ".tau", k), "N m", text::cat("commanded torque, joint ", k), [this, a] { return tau_[a]; });
    }
  }

  void update(double t, Plant& plant) override {
    VecX q_des, qd_des, qdd_des;
    traj_.eval(t, q_des, qd_des, qdd_des);
    const VecX q = sel_.gather(plant.q()), qd = sel_.gather(plant.qd());
    e_ = q - q_des;
    const VecX a = qdd_des - kd_.cwiseProduct(qd - qd_des) - kp_.cwiseProduct(e_);
    VecX v1, v2, v3;
    if (link1_) {
      plant.truth("link1.I", v1), plant.truth("link1.d", v2), plant.truth("friction", v3);
      tau_ = VecX::Constant(1, v1[0] * a[0] - v2[0] + v3[0]);
    } else {
      plant.truth("M", v1), plant.truth("bias", v2);
      const Eigen::Index n = a.size();
      tau_ = Eigen::Map<const MatX>(v1.data(), n, n) * a + v2;
    }
    plant.set_joint_torques(sel_.scatter(tau_));
    stats_.add(t, e_, tau_);
  }

  void finish(Metrics& m) override { stats_.publish(m); }

 private:
  std::string name_;
  bool link1_ = false;
  JointSelection sel_;
  SineTrajectory traj_;
  VecX kp_, kd_, e_, tau_;
  TrackingStats stats_;
};

}  // namespace

std::unique_ptr<Controller> make_computed_torque_controller() { return std::make_unique<ComputedTorqueController>(); }

ParamDecls computed_torque_params() {
  using enum ParamType;
  return ParamDecls("oracle: tau = M (qdd_d - Kd e_dot - Kp e) + bias with the plant's true model (truth M, bias)")
      .choice("mode", {"full", "link1"}, "full",
              "full: all joints with truth M and bias; link1: joint 1 only with truth link1.I, link1.d, friction")
      .required("Kp", Numbers, "1/s^2", "position gain of the error dynamics (1 number, or one per joint)")
      .required("Kd", Numbers, "1/s", "rate gain of the error dynamics (1 number, or one per joint)")
      .include(trajectory_params())
      .include(transient_param());
}

}  // namespace tvsim
