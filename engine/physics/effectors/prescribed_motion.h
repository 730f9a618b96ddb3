// <prescribed_motion link="slider" path="inertia|sine" .../>: drives a prismatic joint
// (not actuated) along a path r(t) by the joint force that the slider's own equation of
// motion asks for, plus a correction for the integrator's drift:
//
//   F = m (a + e.(w x (w x rho)) - e.g) + fv rd + fc sgn(rd),
//   a = rdd_des - kd (rd - rd_des) - kp (r - r_des)
//
// m the slider's mass, e its axis (world), rho the slider's COM relative to the parent
// link's joint (the pivot), w the parent's angular velocity, g gravity, fv/fc the slider
// joint's friction (which the plant applies). This is Newton's law along the axis: the
// slider's acceleration along e is rdd + e.(alpha x rho + w x (w x rho)), and every other
// force on it (the joint's constraint) is normal to e. It is exact (rdd = a at every
// integrator stage, so r(t) = r_des(t) up to integration error) when the slider is a leaf
// link whose parent turns about a fixed pivot and the slide line lies in a plane that
// contains the rotation axis (then e.(alpha x rho) = 0): the single link of seed 001
// with a mass sliding radially. Elsewhere the PD part absorbs what the formula misses.
//
// Paths:
//   path="sine":    r = offset + amplitude sin(2 pi frequency t + phase) [m]
//   path="inertia": r = sqrt((I(t) - I_rest) / m), I(t) = I0 + I1 sin(w_I t + I_phase):
//                   a point mass m on a radial line through the axis makes the inertia about
//                   the axis I_rest + m r^2 = I(t) (I_rest: everything else, incl. the
//                   slider's own inertia about its COM) [kg m^2, rad/s, rad].
// Parameters: kp [1/s^2] (default 4e4), kd [1/s] (default 400): the drift correction's
// natural frequency 200 rad/s, critically damped.
// At build the joint is put on the path (q0 = r(0), qd0 = rdot(0)).
// Channels: <body>.<name>.r_des [m], .r_err [m], .F [N] (at the last stage evaluated). Truth: "<name>.I" (the path's
// I(t), path="inertia"). Metrics: <name>.path_err_max [m], <name>.rate_err_max [m/s].
#pragma once

#include <memory>

#include "engine/physics/effector.h"
#include "engine/spec/spec.h"

namespace tvsim {

std::unique_ptr<Effector> make_prescribed_motion(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant);

}  // namespace tvsim
