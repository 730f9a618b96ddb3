// Joint stops (limited revolute and prismatic joints), on both kinds of stepping.
//
// tvsim's integrators (rk4, dopri5): event-located rigid stops, resolved together at
// each impact (engine/physics/joint_events.h).
//
// Bullet's stepping (integrator="bullet"): one unilateral joint-limit constraint per
// limited joint in the multibody constraint solver (a btMultiBodyJointLimitConstraint
// whose rows also carry the restitution): the row acts when the step would carry the
// joint beyond the stop; its target rate is -e qd- (for e = 0, the rate that ends the
// step at the stop), with Bullet's ERP correcting penetration. The impact happens at the
// step boundary, so times and rebound positions are first order in dt (errors of order
// qd dt), as everything else in Bullet's stepping.
#pragma once

#include <memory>

class btMultiBody;
class btMultiBodyConstraint;

namespace tvsim {

std::unique_ptr<btMultiBodyConstraint> make_joint_stop_constraint(btMultiBody* mb, int link, double lower,
                                                                   double upper, double restitution);

}  // namespace tvsim
