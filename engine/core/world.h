// What the run loop steps: a Bullet world or an analytic plant. Built from a SceneSpec
// (engine/sim/build_world.h),
// advanced one physics step at a time with the commands that controllers left on its
// plants (held constant over the step), and asked for channels, poses and checks.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "tvsim/types.h"
#include "tvsim/controller.h"
#include "tvsim/plant.h"

namespace tvsim {

// World pose of one link of one body, for rendering and overlays.
struct LinkPose {
  std::string body;
  int link = -1;      // -1 = the base
  Pose world_T_link;  // the link frame of the scene (not Bullet's principal-axes frame)
};

class World {
 public:
  virtual ~World() = default;

  // Advance by dt [s] with the held commands; loads given as functions of time are
  // evaluated inside the step (at every integrator stage).
  virtual void step(double dt) = 0;
  virtual double time() const = 0;  // [s]

  virtual std::vector<Plant*> plants() = 0;
  Plant* plant(const std::string& name) {
    for (Plant* p : plants()) if (p->name() == name) return p;
    return nullptr;
  }

  // Log channels of the physics: joint q/qd/tau, base pose and twist, composite mass
  // properties, momentum and energy, effector states.
  virtual void declare_channels(Channels& channels) = 0;

  // Empty when every state is finite, else e.g. "body 'arm' link 'l2': joint rate qd is nan".
  virtual std::string check_finite() const = 0;

  virtual void link_poses(std::vector<LinkPose>& out) const = 0;

  // Messages the world wants in the log of events (a tank ran dry at t = ...).
  virtual std::vector<std::string> take_events() { return {}; }

  // Summary metrics of the physics (effectors' fits and totals), at the end of the run.
  virtual void finish(Metrics& metrics) { (void)metrics; }

  // One-line description of the stepping used, for the manifest ("rk4 over Bullet ...").
  virtual std::string stepper_description() const = 0;
};

}  // namespace tvsim
