// An external controller plugin, built as a shared library the way a user would build
// one: it includes only tvsim/controller.h (and Eigen), and exports the one entry point.
#include <limits>
#include <memory>

#include "tvsim/controller.h"

namespace {

// Viscous joint damper: tau = -damping * qd (a controller whose effect has a closed form).
class JointDamper : public tvsim::Controller {
 public:
  void init(tvsim::ControllerContext& ctx) override {
    damping_ = ctx.params->positive("damping");  // [N m s/rad]
    // add() without a meaning, as plugins written for API version 3 declare channels: they
    // still compile (and this one is logged with an empty description).
    ctx.channels->add(ctx.name + ".calls", "", [this] { return double(calls_); });
  }
  void reset() override { calls_ = 0; }
  void update(double, tvsim::Plant& plant) override {
    ++calls_;
    plant.set_joint_torques(-damping_ * plant.qd());
  }
  void finish(tvsim::Metrics& m) override { m.set("example.calls", double(calls_), ""); }

 private:
  double damping_ = 0.0;
  long calls_ = 0;
};

// Writes a non-finite torque from time fail_at [s] on: the run must stop, name what
// diverged, and keep the log up to that point.
class BlowUp : public tvsim::Controller {
 public:
  void init(tvsim::ControllerContext& ctx) override { fail_at_ = ctx.params->number("fail_at"); }
  void update(double t, tvsim::Plant& plant) override {
    tvsim::VecX tau = tvsim::VecX::Zero(plant.dof());
    if (t >= fail_at_) tau.setConstant(std::numeric_limits<double>::infinity());
    plant.set_joint_torques(tau);
  }

 private:
  double fail_at_ = 0.0;
};

}  // namespace

// example_damper declares its parameter (the host checks scenes against it);
// example_blow_up does not (it is given its parameters unchecked).
TVSIM_PLUGIN(registry) {
  using enum tvsim::ParamType;
  registry->add("example_damper", [] { return std::make_unique<JointDamper>(); },
                tvsim::ParamDecls("viscous joint damper: tau = -damping qd")
                    .required("damping", Number, "N m s/rad", "damping, > 0"));
  registry->add("example_blow_up", [] { return std::make_unique<BlowUp>(); });
}
