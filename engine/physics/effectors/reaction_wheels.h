// <reaction_wheels name="rwa" link="base" gyro_compensation="true"> with <wheel> children:
// a set of reaction wheels on one link of a floating multibody, and the attitude actuator
// that allocates a controller's base torque to them.
//
// Each wheel (Basilisk's ReactionWheelStateEffector, balanced and simple-jitter modes):
//   axis g (unit, link frame), pos r (link frame), mass m [kg], spin inertia Js [kg m^2]
//   (about g), transverse inertia Jt [kg m^2] (about any axis through its centre across g),
//   max_torque [N m], max_speed [rad/s], viscous friction c [N m s/rad], Coulomb friction
//   fc [N m] (linear below omega_lc [rad/s], so the sign does not chatter), optional static
//   imbalance Us [kg m] and dynamic imbalance Ud [kg m^2] (simple jitter), initial speed
//   speed0 [rad/s] relative to the link.
//
// The model. The link carries the wheel's mass at r and its transverse inertia
// Jt (1 - g g^T) (a mass part of the link, PlantBuild::mass_part); the wheel's own state is
// its spin momentum about its axis, h = Js (Omega + g.w) (Omega the wheel's speed relative
// to the link, w the link's angular velocity). For an axisymmetric wheel about a fixed axis
// this obeys exactly
//     dh/dt = u - f(Omega)                     (g.(dH_wheel/dt) = motor and friction torque;
//                                               the bearing's torques are normal to g)
// with u the motor torque and f the friction, and the link feels the reaction and the
// gyroscopic torque of the spin
//     tau_link = -(u - f) g - w x (h g)        (world axes, g = R_link g_link)
// (Basilisk's balanced wheel: [I_sc] - Js g g^T on the hub and the same torques). The
// plant's books add the wheel's spin: angular momentum h g, kinetic energy h^2 / (2 Js)
// (Effector::momentum, kinetic_energy), so the total angular momentum of hub, wheels and
// slosh is conserved under the motor and friction torques, which are internal. The wheel
// speed is then Omega = h / Js - g.w, and h(t) - h(0) is the integral of u - f.
//
// Limits, decided at each step boundary and held over the step (as the controller's
// command is): |u| <= max_torque; a wheel at |Omega| >= max_speed takes no torque that
// would spin it faster (Basilisk's one-boundary speed saturation). Each time a wheel
// reaches max_speed the run's events say so (once until it falls below 0.99 max_speed).
//
// Simple jitter (Basilisk's JitterSimple): the imbalances act on the link as an external
// force Us Omega^2 w2 at r and a torque Ud Omega^2 w2 + r x F, with w2 = cos(theta) m2 +
// sin(theta) m3 turning with the wheel (m2, m3 unit, normal to g; theta the wheel angle,
// an ODE state, dtheta/dt = Omega). This is an approximation (the forces are internal in
// reality): with imbalances the momentum is not conserved.
//
// Allocation (the attitude actuator, Effector::map_base_torque): the base torque a
// controller commands, tau_c (body axes), less what earlier actuators took, is produced by
// the motors: the link feels -G u (G = [g_1 .. g_n] in base axes), so
//     u = -G^+ (tau_c + w x h_w)        (G^+ the pseudo-inverse: minimum-norm motor torques
//                                        for 4 wheels, the exact inverse for 3 independent)
// where the gyroscopic term w x h_w (h_w = sum h_i g_i, base axes, at the command time)
// is compensated when gyro_compensation is true (the default), so that the hub sees the
// commanded torque as a rigid body would. Torque limits then clip each wheel; what the
// wheels cannot deliver stays in the command for the next actuator. The wheels deliver
// their torque internally (Plant::applied_base_torque reports it; no external torque).
//
// State per wheel: h [N m s], and theta [rad] when the wheel has an imbalance. Discrete
// state per wheel: the commanded motor torque after the torque limit, the torque applied
// over the current step, the saturation flag; and the time spent at each limit.
// Channels per wheel: <body>.<set>.<wheel>.speed [rad/s] (Omega), .h [N m s],
// .torque [N m] (applied motor torque), .friction [N m] (at the last stage evaluated);
// per set: .h.x, .h.y, .h.z [N m s] (sum h_i g_i, base axes). Truth: "<set>.h" (3, base
// axes), "<set>.speeds" (n, Omega [rad/s]), "<set>.torques" (n, the motor torques of the
// current step [N m]), "<set>.momenta" (n, h [N m s]). Metrics: <set>.<wheel>.peak_speed [rad/s],
// .speed_limited_time [s], .torque_limited_time [s].
#pragma once

#include <memory>

#include "engine/physics/effector.h"
#include "engine/spec/spec.h"

namespace tvsim {

std::unique_ptr<Effector> make_reaction_wheels(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant);

}  // namespace tvsim
