#include "engine/sim/analytic_world.h"

namespace tvsim {

void AnalyticWorld::step(double dt) {
  x_ = model_->state();
  rk4_.step(ode_, clock_.time(), dt, x_.data());
  clock_.advance(dt);
  model_->set_state(clock_.time(), x_);
}

void AnalyticWorld::link_poses(std::vector<LinkPose>& out) const {
  out.clear();
  out.push_back({model_->name(), -1, model_->base_pose()});
}

}  // namespace tvsim
