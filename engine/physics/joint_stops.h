// Joint stops (limited revolute and prismatic joints), on both kinds of stepping.
//
// tvsim's integrators (rk4, dopri5): event-located rigid stops, resolved together at
// each impact (engine/physics/joint_events.h).
//
// Bullet's stepping (integrator="bullet"): one unilateral joint-limit constraint per
// limited joint in the multibody constraint solver (a btMultiBodyJointLimitConstraint):
// the row acts when the step would carry the joint beyond the stop, with the target rate
// that ends the step at the stop (plastic) and Bullet's ERP correcting penetration.
// Restitution is not Bullet's: at the start of the step the joints that would reach their
// stops within it take tvsim's impact map (BulletPlant::stop_impacts_for_bullet_step; the
// same complementarity solve over every joint at once as under rk4 and dopri5, which never
// adds energy) where their approach is faster than the resting speed |a| dt. (Bullet's own
// rows with a restitution target each, solved together, added up to 1.3 J at one step of
// three links falling onto their stops.) The impact happens at the step boundary, so times
// and rebound positions are first order in dt (errors of order qd dt), as everything else
// in Bullet's stepping.
#pragma once

#include <memory>

class btMultiBody;
class btMultiBodyConstraint;

namespace tvsim {

std::unique_ptr<btMultiBodyConstraint> make_joint_stop_constraint(btMultiBody* mb, int link, double lower,
                                                                   double upper, double restitution);

}  // namespace tvsim
