// Joint stops (limited revolute and prismatic joints), on both kinds of stepping.
//
// tvsim's integrators (rk4, dopri5): an event-located rigid stop with Newton's
// restitution. After each step the world looks for limited joints that ended the step
// beyond a stop; it then finds the time of the first crossing inside the step by
// regula falsi (Illinois) on the distance to the stop, each trial re-integrating from the
// step's start with the same integrator (so the located time has the integrator's own
// accuracy; the root is bracketed to 1e-12 of the step), applies the impact there
// (BulletPlant::stop_impact: the generalized impulse along the joint that turns qd- into
// -e qd-, the other joints and a floating base taking the reaction), and integrates the
// rest of the step. A joint pressed against its stop whose rebound would come back within
// one step (the end of a bouncing sequence, or e = 0) is held there: the derivative then
// applies the constraint force that keeps its acceleration zero (exact, with the other
// joints free), and the hold is released at the start of a step where that force would
// have to pull. So a pendulum released against a stop rebounds to the angle and at the
// time that the closed form for its restitution gives, to the integrator's accuracy.
//
// Bullet's stepping (integrator="bullet"): one unilateral joint-limit constraint per
// limited joint in the multibody constraint solver (a btMultiBodyJointLimitConstraint
// whose rows also carry the restitution): the row acts when the step would carry the
// joint beyond the stop; its target rate is -e qd- (for e = 0, the rate that ends the
// step at the stop), with Bullet's ERP correcting penetration. The impact happens at the
// step boundary, so times and rebound positions are first order in dt (errors of order
// qd dt), as everything else in Bullet's stepping.
#pragma once

#include <functional>
#include <memory>
#include <vector>

class btMultiBody;
class btMultiBodyConstraint;

namespace tvsim {

class BulletPlant;

std::unique_ptr<btMultiBodyConstraint> make_joint_stop_constraint(btMultiBody* mb, int link, double lower,
                                                                   double upper, double restitution);

// One plant's part of the world's state vector.
struct StopPlant {
  BulletPlant* plant;
  int offset;
};

// Advances y (the world's state, n numbers) from t by h with `integrate(t, h, y)` (one
// fixed step, or an adaptive advance over h), locating joint-stop impacts as above.
// Returns true when an impact or a hold changed the state inside the step (an adaptive
// integrator must then drop what it carried over, e.g. Dopri5's FSAL derivative).
class StopStepper {
 public:
  using Integrate = std::function<void(double t, double h, double* y)>;
  explicit StopStepper(std::vector<StopPlant> plants, int n);
  bool active() const { return !plants_.empty(); }
  bool step(double t, double h, double* y, const Integrate& integrate);
  long impacts() const { return impacts_; }

 private:
  // Smallest distance inside the stops of the watched set (negative: beyond).
  double distance(const double* y) const;
  bool collect_violations(const double* y);

  struct Watch { int plant, stop, side; };
  std::vector<StopPlant> plants_;
  int n_;
  std::vector<Watch> watch_;
  std::vector<double> y0_, ylo_, ytry_;
  long impacts_ = 0;
};

}  // namespace tvsim
