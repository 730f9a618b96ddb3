#include "engine/sim/analytic_world.h"

namespace tvsim {

void AnalyticWorld::step(double dt) {
  rk4_step(*model_, t_, dt);
  // Time as k * dt, not a running sum, so long runs do not drift off the sample grid.
  if (dt != dt_) { dt_ = dt; steps_ = 0; t0_ = t_; }
  ++steps_;
  t_ = t0_ + double(steps_) * dt_;
}

void AnalyticWorld::link_poses(std::vector<LinkPose>& out) const {
  out.clear();
  out.push_back({model_->name(), -1, model_->base_pose()});
}

}  // namespace tvsim
