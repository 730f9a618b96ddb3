// <rcs name="rcs" tanks="t1" isp="220" period="0.1" min_impulse="0.002" command="true"
//      dump_gain="0.05" dump_start="0.5" dump_stop="0.05"> with <jet> children:
// commanded on/off thrusters (a reaction control system) on the base of a floating
// multibody, fired by pulse-width modulation of a torque.
//
// Each <jet name="x1" pos="0.5 0.3 0" direction="0 -1 0" thrust="1"/>: a force `thrust`
// [N] along `direction` (unit, base frame) at `pos` [m] (base frame), on or off.
//
// Every time a controller commands a base torque (Plant::set_base_torque, body axes), the
// set decides a window of `period` [s] starting then: the torque it wants is
//     tau_d = tau_c (command="true": the command that reaches it, less what earlier
//             actuators took) + tau_dump
// where tau_dump = -dump_gain h_w (dump_gain [1/s]; h_w the angular momentum the plant's
// effectors carry, in base axes: its reaction wheels') while dumping: dumping starts when
// |h_w| > dump_start [N m s] and stops when |h_w| < dump_stop. The duty cycles f_i in
// [0, 1] are the non-negative least-squares solution (Lawson and Hanson's NNLS) of
//     min | B f - tau_d |^2 + | A f |^2 / force_scale^2 + 1e-14 sum (F_i f_i)^2,   f >= 0
// (the last term only picks, among the solutions of the same torque and force, the one of
// least squared thrusts: opposed jets do not fire against each other; it is not the
// fuel-optimal linear programme)
// with B the jets' torques about the system's centre of mass (F_i r_i x d_i) and A their
// forces (F_i d_i), so that couples fire in pairs (force_scale [m], default 1: a newton of
// net force weighs as a newton metre of torque error), scaled down as a whole when the
// largest exceeds 1 (the torque keeps its direction). Jet i then fires from the window's start
// for t_i = f_i period, unless its impulse F_i t_i is below `min_impulse` [N s] (the
// minimum impulse bit): then it does not fire, or with remainder="true" its on-time is
// carried to the next window (Basilisk's thrFiringRemainder).
// The thrust is constant over each physics step: the fraction of the step the jet is on,
// so the impulse of every window is exact. Each jet draws mdot = throttle F / (Isp g0) from
// the tanks (split as for <thruster>), through the tanks' burn: the burnt mass leaves as
// exhaust and the craft's mass, centre of mass and inertia follow. With the tanks empty the
// jets do not fire (an event says so).
// What the set delivers, the window's mean torque B f, is taken out of the command (the
// next actuators make up tau_c - B f) and reported in Plant::applied_base_torque; the jets'
// forces are the set's own loads. A set with command="false" only dumps: reaction wheels
// after it then absorb -tau_dump, so the craft feels tau_c on average over each window
// and the wheels' momentum falls at dump_gain.
// Discrete state: the window's start [s], each jet's on-time [s] and carried remainder
// [s], whether it is dumping, the mean torque delivered (3), each jet's on-time and impulse
// totals. Channels: <body>.<set>.<jet>.throttle (of the current step), .<set>.tau.x .y .z
// [N m] (mean over the window), .<set>.dumping. Metrics: <set>.<jet>.on_time [s],
// .impulse [N s], .pulses, and <set>.propellant [kg].
#pragma once

#include <memory>

#include "engine/physics/effector.h"
#include "engine/spec/spec.h"

namespace tvsim {

std::unique_ptr<Effector> make_rcs(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant);

}  // namespace tvsim
