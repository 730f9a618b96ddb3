// A World around one analytic model, integrated with classical RK4 at the physics step.
#pragma once

#include <memory>

#include "engine/analytic/model.h"
#include "engine/core/clock.h"
#include "engine/core/world.h"

namespace tvsim {

class AnalyticWorld : public World {
 public:
  explicit AnalyticWorld(std::unique_ptr<AnalyticModel> model)
      : model_(std::move(model)), ode_(*model_), rk4_(model_->state_size()) {
    model_->set_clock(&clock_);  // the model's time is this world's clock
  }
  void step(double dt) override;
  double time() const override { return clock_.time(); }
  long steps() const override { return clock_.steps(); }
  std::vector<Plant*> plants() override { return {model_.get()}; }
  void declare_channels(Channels& channels) override { model_->declare_channels(channels); }
  std::string check_finite() const override { return model_->check_finite(); }
  void link_poses(std::vector<LinkPose>& out) const override;
  std::string stepper_description() const override { return "rk4 on the analytic model '" + model_->name() + "'"; }
  int state_size() const override { return model_->state_size(); }
  void get_state(double* y) const override;
  void set_state(const double* y) override;
  std::vector<std::string> state_names() const override;
  std::string stepper_reason() const override {
    return "plant=\"analytic\": the <analytic> model's equations, integrated with rk4 at dt";
  }
  AnalyticModel& model() { return *model_; }

 private:
  std::unique_ptr<AnalyticModel> model_;
  AnalyticOde ode_;
  Rk4 rk4_;
  VecX x_;
  StepClock clock_;
};

}  // namespace tvsim
