// Joint stops and Coulomb joint friction under tvsim's integrators (rk4, dopri5): modes
// and the events that switch them, located inside a step.
//
// Modes. A limited 1-dof joint or one with Coulomb friction is free (a slipping joint's
// friction is -coulomb * dir, dir its slip's sign), stuck (qd = 0, friction the force
// that keeps it there, within [-coulomb, coulomb]), or held at a stop (qd = 0 on the
// stop, the stop's force pushing, friction able to pull up to coulomb). The derivative
// holds every constrained joint exactly (BulletPlant::correct_accelerations: the
// generalized forces that keep qdd = 0 there, with the other joints free).
//
// Events. Each mode has guards that stay >= 0 while it holds (BulletPlant::guards): a
// free joint's distance to its stops and its slip's dir * qd; a constrained joint's force
// inside its bounds. After each step the world evaluates them; when one went negative
// it finds the first crossing inside the step by regula falsi (Illinois) on the smallest
// of the crossed guards, each trial re-integrating from the step's start with the same
// integrator (the root bracketed to 1e-12 of the step, so the time has the integrator's
// accuracy), handles the event there (BulletPlant::joint_event) and integrates the rest.
//
// An event. (1) A force that reached its bound releases its joint (it slips, or lifts
// off its stop); a slip that reached qd = 0 stops there. (2) Every limited joint at its
// stop, or within 1e-6 of the step in time of it (|q - stop| <= |qd| 1e-6 h: impacts
// that near-simultaneous are one impact), is a contact, the held ones too, and if one
// approaches, all contacts take one impact: the impact map (BulletPlant::impact) solves
// for the generalized impulses p along the contact joints, none pulling, with the
// joint-space inverse inertia W = (M + A)^-1 (armature A included) restricted to them,
//   compression: qd+ = qd- + W p, each contact's qd+ not into its stop, p_i = 0 where it
//                separates (a complementarity problem, engine/physics/box_lcp.h: the
//                plastic impact, e = 0, which removes 1/2 p' W p of kinetic energy);
//   restitution: each contact's share e_i p_i (Poisson), scaled down where the joints'
//                coupling would make it give back more than compression took; then a
//                second plastic impact if that pushed a contact back into its stop.
// So an impact never adds energy, and one joint alone rebounds with qd+ = -e qd-
// (Newton's law). (3) A contact whose rebound would come back within one step (pressed
// into its stop with acceleration a, rebound rate s, 2 s < |a| h) or that is at rest is
// held: bouncing sequences (Zeno) end. (4) The constrained joints' modes are settled by
// the acceleration complementarity problem: forces within their bounds keep their joints
// (stuck, held), a force at a bound lets its joint go. The same settling runs at the
// start of every step, where a controller's new torques may unstick a joint.
//
// A step whose events do not end (more than 1000 in one step) fails the run with the
// joints, the time and the count.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace tvsim {

class BulletPlant;

// One plant's part of the world's state vector.
struct EventPlant {
  BulletPlant* plant;
  int offset;
};

class JointEventStepper {
 public:
  using Integrate = std::function<void(double t, double h, double* y)>;
  JointEventStepper(std::vector<EventPlant> plants, int n);
  bool active() const { return !plants_.empty(); }
  // Advances y (the world's state, n numbers) from t by h with `integrate(t, h, y)` (one
  // fixed step, or an adaptive advance over h), handling the joints' events inside it.
  // Returns true when an event or a mode change changed the dynamics inside the step (an
  // adaptive integrator must then drop what it carried over, e.g. Dopri5's FSAL derivative).
  bool step(double t, double h, double* y, const Integrate& integrate);
  long events() const { return events_; }

 private:
  void eval(double t, const double* y, std::vector<double>& g);
  double smallest(const std::vector<double>& g) const;  // over the watched guards
  std::string describe(const std::vector<long>& counts) const;

  std::vector<EventPlant> plants_;
  std::vector<int> goff_;  // each plant's first guard
  int n_ = 0, ng_ = 0;
  std::vector<int> watch_;
  std::vector<double> y0_, ylo_, ytry_, g_, gtry_, ghi_;
  long events_ = 0;
};

}  // namespace tvsim
