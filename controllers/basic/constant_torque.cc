// Constant joint torque ("constant_torque"): tau = value on each selected joint.
// Parameters: tau [N m] (one number or one per selected joint), joints.
// Channels: <ctl>.tau<j> [N m]; metrics <ctl>.tau<j>_peak [N m].
#include <memory>

#include "controllers/basic/basic.h"
#include "controllers/basic/tracking.h"
#include "controllers/common/text.h"

namespace tvsim {

namespace {

class ConstantTorqueController : public Controller {
 public:
  void init(ControllerContext& ctx) override {
    const ParamMap& pm = *ctx.params;
    name_ = ctx.name;
    sel_ = JointSelection::from_params(pm, ctx.plant->dof());
    tau_ = param_vector(pm, "tau", sel_.size());
    pm.reject_unread();
    for (int j = 0; j < sel_.size(); ++j)
      ctx.channels->add(text::cat(name_, ".tau", sel_.index[size_t(j)] + 1), "N m", text::cat("commanded torque, joint ", sel_.index[size_t(j)] + 1), [this, j] { return tau_[j]; });
  }
  void update(double t, Plant& plant) override {
    (void)t;
    plant.set_joint_torques(sel_.scatter(tau_));
  }
  void finish(Metrics& m) override {
    for (int j = 0; j < sel_.size(); ++j)
      m.set(text::cat(name_, ".tau", sel_.index[size_t(j)] + 1, "_peak"), std::abs(tau_[j]), "N m");
  }

 private:
  std::string name_;
  JointSelection sel_;
  VecX tau_;
};

}  // namespace

std::unique_ptr<Controller> make_constant_torque_controller() { return std::make_unique<ConstantTorqueController>(); }

ParamDecls constant_torque_params() {
  using enum ParamType;
  return ParamDecls("constant joint torque: tau = value on each driven joint")
      .required("tau", Numbers, "N m", "the torque (1 number, or one per driven joint; N for prismatic joints)")
      .include(joint_selection_params());
}

}  // namespace tvsim
