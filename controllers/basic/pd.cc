// Joint PD with feedforward ("pd"):
//   tau = -Kp (q - q_d) - Kd (qd - qd_d) + inertia .* qdd_d + feedforward
// per selected joint. Parameters: Kp [N m/rad], Kd [N m s/rad], inertia [kg m^2]
// (acceleration feedforward, default 0), feedforward [N m] (constant, default 0), the
// trajectory (offset, amplitude, frequency [Hz], phase), joints, transient [s].
// Channels: <ctl>.e<j> [rad], <ctl>.tau<j> [N m]; metrics as in tracking.h.
#include <memory>

#include "controllers/basic/basic.h"
#include "controllers/basic/tracking.h"
#include "controllers/common/text.h"

namespace tvsim {

namespace {

class PdController : public Controller {
 public:
  void init(ControllerContext& ctx) override {
    const ParamMap& pm = *ctx.params;
    name_ = ctx.name;
    sel_ = JointSelection::from_params(pm, ctx.plant->dof());
    const int n = sel_.size();
    kp_ = param_vector(pm, "Kp", n);
    kd_ = param_vector(pm, "Kd", n, 0.0);
    inertia_ = param_vector(pm, "inertia", n, 0.0);
    ff_ = param_vector(pm, "feedforward", n, 0.0);
    traj_ = SineTrajectory::from_params(pm, n);
    stats_.configure(name_, sel_, pm.non_negative("transient", 0.5));
    pm.reject_unread();
    e_ = VecX::Zero(n), tau_ = VecX::Zero(n), q_ = VecX::Zero(n), qd_ = VecX::Zero(n);
    qdes_ = VecX::Zero(n), qddes_ = VecX::Zero(n), qdddes_ = VecX::Zero(n);
    tau_full_ = VecX::Zero(sel_.plant_dof);  // unselected joints stay at zero
    // One group: a logged sample reads all of them in one call.
    std::vector<ChannelInfo> channels;
    for (int j = 0; j < n; ++j) {
      const int k = sel_.index[size_t(j)] + 1;
      channels.push_back({text::cat(name_, ".e", k), "rad", text::cat("tracking error q_d - q, joint ", k)});
      channels.push_back({text::cat(name_, ".tau", k), "N m", text::cat("commanded torque, joint ", k)});
    }
    ctx.channels->add_group(channels, [this, n](double* out) {
      for (int j = 0; j < n; ++j) {
        out[2 * j] = e_[j];
        out[2 * j + 1] = tau_[j];
      }
    });
  }

  // Works in preallocated vectors (sized in init): no allocation here but the Plant's q(), qd().
  void update(double t, Plant& plant) override {
    traj_.eval(t, qdes_, qddes_, qdddes_);
    plant.read_q(q_all_);
    plant.read_qd(qd_all_);
    for (int j = 0; j < sel_.size(); ++j) {
      const int i = sel_.index[size_t(j)];
      q_[j] = q_all_[i], qd_[j] = qd_all_[i];
    }
    e_ = q_ - qdes_;
    tau_ = -kp_.cwiseProduct(e_) - kd_.cwiseProduct(qd_ - qddes_) + inertia_.cwiseProduct(qdddes_) + ff_;
    for (int j = 0; j < sel_.size(); ++j) tau_full_[sel_.index[size_t(j)]] = tau_[j];
    plant.set_joint_torques(tau_full_);
    stats_.add(t, e_, tau_);
  }

  void finish(Metrics& m) override { stats_.publish(m); }

 private:
  std::string name_;
  JointSelection sel_;
  VecX kp_, kd_, inertia_, ff_, e_, tau_;
  VecX q_all_, qd_all_, q_, qd_, qdes_, qddes_, qdddes_, tau_full_;  // scratch of update()
  SineTrajectory traj_;
  TrackingStats stats_;
};

}  // namespace

std::unique_ptr<Controller> make_pd_controller() { return std::make_unique<PdController>(); }

ParamDecls pd_params() {
  using enum ParamType;
  return ParamDecls("joint PD with feed-forward: tau = -Kp (q - q_d) - Kd (qd - qd_d) + inertia qdd_d + feedforward")
      .required("Kp", Numbers, "N m/rad", "proportional gain (1 number, or one per driven joint)")
      .optional("Kd", Numbers, "N m s/rad", "0", "derivative gain (1 number, or one per driven joint)")
      .optional("inertia", Numbers, "kg m^2", "0", "acceleration feed-forward gain on qdd_d (1 number, or one per joint)")
      .optional("feedforward", Numbers, "N m", "0", "constant torque added (1 number, or one per driven joint)")
      .include(joint_selection_params())
      .include(trajectory_params())
      .include(transient_param());
}

}  // namespace tvsim
