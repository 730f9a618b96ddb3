#include "engine/sim/analytic_world.h"

#include <algorithm>

namespace tvsim {

void AnalyticWorld::step(double dt) {
  x_ = model_->state();
  rk4_.step(ode_, clock_.time(), dt, x_.data());
  clock_.advance(dt);
  model_->set_state(clock_.time(), x_);
}

void AnalyticWorld::get_state(double* y) const {
  const VecX x = model_->state();
  std::copy(x.data(), x.data() + x.size(), y);
}

void AnalyticWorld::set_state(const double* y) {
  model_->set_state(clock_.time(), Eigen::Map<const VecX>(y, model_->state_size()));
}

std::vector<std::string> AnalyticWorld::state_names() const {
  std::vector<std::string> out;
  for (int i = 0; i < model_->state_size(); ++i) out.push_back(model_->name() + ".x[" + std::to_string(i) + "]");
  return out;
}

void AnalyticWorld::link_poses(std::vector<LinkPose>& out) const {
  out.clear();
  out.push_back({model_->name(), -1, model_->base_pose()});
}

}  // namespace tvsim
