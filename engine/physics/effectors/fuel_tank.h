// FuelTank: a propellant tank on a link of a floating multibody (usually the hub), with a
// rigid fuel model and slosh modes that are genuine multibody links.
//
// State (2 numbers): x[0] = fuel mass m [kg] (rigid part + slosh masses), x[1] = mass
// burnt so far [kg] (what left the craft through thrusters). The tank is a reservoir of
// the plant (PlantBuild::add_reservoir): dm/dt is the sum of the flows that consumers
// (thrusters, thruster couples, pumps) declare at every integrator stage, whatever order
// the elements come in.
//
// Discrete state (run data, kDiscrete numbers): the fuel mass the mass properties were
// last written for, the burnt mass already declared as exhaust, the acceleration
// estimate of derived slosh modes and what it needs, whether the tank ran dry, and where
// the run is for the start's acceleration (0 not taken, 1 taken and no step yet, 2 stepped).
//
// Mass properties (between steps, through StepChanges): the rigid fuel is a mass part of
// the owning link (PlantBuild::mass_part: the plant sums the link's dry mass properties
// and every tank's rigid fuel on it); each slosh mode's mass is written into its own link.
//
// Momentum bookkeeping (done by the engine, BulletPlant::finish_step):
//   * burnt mass leaves with the local velocity of the fuel it was part of, declared
//     through StepChanges::exhaust: from every part (rigid fuel, each slosh bob) in
//     proportion to its mass (exhaust="proportional"), or first from what each slosh mode
//     loses as the fill falls, the rest from the rigid fuel (exhaust="losses");
//   * a derived mode (its mass and length follow the fill) is a StepChanges::Mode: the
//     engine re-sets its joint rate so that its momentum about the joint is what remains
//     of it (docs/math.md, section 8: mass leaving it takes its share, mass joining it
//     from the rigid fuel brings its own, the length change keeps it), and the hub's state
//     from the craft's total momentum less the exhaust's;
//   * transferred mass stays in the craft: no exhaust is declared for it, so the engine
//     keeps the total linear momentum, the angular momentum about the system COM and the
//     COM itself when the tanks take their new masses, and the rates change as
//     H_before w_before = H_after w_after.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "tvsim/types.h"
#include "engine/physics/effector.h"

namespace tvsim {

struct PhysicsSpec;

// The rigid-fuel laws (Basilisk's names). For mass m in a tank frame T:
enum class TankModel {
  ConstantVolumeSphere,    // fuel fills the sphere of radius R, density falls: I = 2/5 m R^2
  ConstantDensitySphere,   // fuel is a sphere of radius r(m) = (3 m / (4 pi rho))^(1/3): I = 2/5 m r^2
  UniformBurnCylinder,     // fuel fills the cylinder (R, L along T's z), density falls:
                           //   Ixx = Iyy = m (R^2/4 + L^2/12), Izz = m R^2 / 2
};

struct SloshMode {
  enum class Type { Pendulum, Spring };
  std::string name;
  Type type = Type::Spring;
  int link = -1;            // the mode's link in the plant (created from the scene)
  bool derived = false;     // parameters from the fill and the current acceleration
  double fraction = 0.0;    // given: slosh mass / fuel mass
  double omega2_given = 0.0;  // given spring: k0 / m0 [1/s^2] (kept while the mass drains)
  double length = 0.0;      // given pendulum length [m]
  Vec3 axis = Vec3::UnitX();  // spring: unit axis of the prismatic joint (its link frame)
  // Damping follows the mass: c = c_per_mass m [N s/m or N m s/rad] (the decay rate of
  // the mode stays what the scene gave at the initial fill), or for springs with a
  // damping ratio zeta: c = 2 zeta m omega.
  double c_per_mass = 0.0;
  double zeta = -1.0;
};

// A slosh mode's parameters at one fuel mass and acceleration (they follow the fill).
struct SloshNow {
  double mass = 0.0;        // [kg]
  double stiffness = 0.0;   // spring [N/m]
  double omega2 = 0.0;      // spring: k / m [1/s^2]; pendulum: 0
  double damping = 0.0;     // [N s/m or N m s/rad]
  double length = 0.0;      // pendulum [m]
};

class FuelTank final : public Effector {
 public:
  // The discrete state's layout.
  enum Discrete { kMassApplied, kBurntApplied, kAccel, kVPrev, kHaveVPrev = kVPrev + 3, kDryReported, kStart, kDiscrete };

  FuelTank(std::string name, const ElementSpec& el, PlantBuild& plant, const PhysicsSpec& physics);
  const std::string& name() const override { return name_; }
  int state_size() const override { return 2; }
  void initial_state(double* x) const override { x[0] = m0_; x[1] = 0.0; }
  int discrete_size() const override { return kDiscrete; }
  void initial_discrete(double* d) const override;
  void apply(StageState& s) override;
  void after_step(double t, double dt, EffectorRun& run, StepChanges& out) override;
  // At the start (the engine's first finish_step, t = 0; unless the scene gives accel0):
  // the acceleration the loads acting then give the craft's centre of mass, gravity aside
  // (PlantView::external_force: thrusters, the scene's loads), so that the derived
  // parameters of the first step and the frequency channels of t = 0 are those of the
  // thrust that acts; taken again whenever a controller changes a command before the first
  // step (commanded: a base force, an rcs set's jets). Contact forces are not known before
  // a step; the first step's measurement has them.
  void observe(double t, EffectorRun& run) override;
  void commanded(double t, EffectorRun& run) override;
  void declare_channels(Channels& ch, const std::function<EffectorState()>& now) override;
  std::string check_finite(const double* x) const override;
  double potential_energy(const EffectorState& st) const override { return slosh_potential(st); }
  // The tank and its fuel settled along settle_axis, and each slosh mode's mass.
  void drawables(Drawables& out, const EffectorState& st) const override;

  // Fuel mass of the state at the end of the last accepted step [kg].
  double state_mass() const { return plant_.effector_state(*this).x[0]; }
  double capacity() const { return capacity_; }
  int link() const { return link_; }
  const Pose& pose_in_link() const { return T_; }

  // Mass properties of the rigid fuel of mass m in the link frame (COM, inertia about it).
  MassProperties rigid_fuel(double m) const;
  // Mode k's parameters now (after the last accepted step), and at fuel mass m with the
  // acceleration estimate accel [m/s^2] (floored at min_accel).
  SloshNow slosh_now(size_t k) const { return slosh_at(k, plant_.effector_state(*this).d); }
  SloshNow slosh_at(size_t k, const double* d) const;
  SloshNow slosh_at(const SloshMode& s, double m, double accel) const;
  // The start's acceleration into d[kAccel] (observe, commanded).
  void start_accel(double* d) const;
  // Spring potential energy of the slosh modes at the current joint positions [J].
  double slosh_potential() const { return slosh_potential(plant_.effector_state(*this)); }
  double slosh_potential(const EffectorState& st) const;
  // Frequency of a mode on a hub held fixed [rad/s]: sqrt(k / m) (spring),
  // sqrt(m a L / (m L^2 + I_b)) = sqrt(a / L / 1.004) (pendulum: a the current
  // non-gravitational acceleration, at least min_accel; the bob a sphere of radius L / 10,
  // I_b = 0.004 m L^2 about its centre).
  double fixed_hub_frequency(size_t k) const { return fixed_hub_frequency(k, plant_.effector_state(*this).d); }
  double fixed_hub_frequency(size_t k, const double* d) const;
  // Frequencies of a mode with the rest of the craft free [rad/s], ascending: one for a
  // spring, two for a pendulum (its two swing directions). The rest (hub, rigid fuel, the
  // other modes frozen) is one rigid body of mass M_r and inertia J_r about its COM c_r; the
  // mode pushes it at r (the bob of a spring, the pivot of a pendulum) along the mode's
  // directions D, where the rest's compliance is C = I / M_r + [r - c_r]x^T J_r^-1 [r - c_r]x.
  // For small motions about the current state: omega^2 = eig(omega_fixed^2 (I + m1 D^T C D))
  // for a spring, m1 its mass; for a pendulum with the bob's own inertia I_b = e m1 L^2,
  // omega^2 = (a / L) / (e + 1 / lambda), lambda the eigenvalues of I + m1 D^T C D (the
  // rest pushed at the pivot by the rod's lateral force, the bob turning with the rod). Exact for a
  // spring mode (tests/analytic/slosh_coupled_frequency_test.cc: 2e-5 on a light hub) and
  // for a pendulum pivoting at the rest's centre of mass; a pendulum pivoting off it, under
  // thrust, also feels the tension's moment arm and the thrust turning with the hub, which
  // this leaves out (on a 20 kg hub with a 3 kg bob 0.22 m off, 1-3 %).
  std::vector<double> coupled_frequencies(size_t k) const { return coupled_frequencies(k, plant_.effector_state(*this).d); }
  std::vector<double> coupled_frequencies(size_t k, const double* d) const;
  const std::vector<SloshMode>& slosh() const { return modes_; }
  TankModel model() const { return model_; }

 private:
  // The mass properties for fuel mass m with the acceleration estimate accel (rigid part
  // and slosh links), into out.
  void write_mass(double m, double accel, StepChanges& out) const;
  void declare_exhaust(double m_old, double m_new, double burnt, StepChanges& out) const;

  std::string name_;
  const PlantView& plant_;
  int link_ = -1;
  Pose T_;                  // tank frame in the link frame
  bool cylinder_ = false;
  double radius_ = 0.0, length_ = 0.0, density_ = 0.0;
  double capacity_ = 0.0;   // [kg] density * volume
  TankModel model_ = TankModel::ConstantDensitySphere;
  double m0_ = 0.0;
  int part_ = 0;                  // the rigid fuel's mass part of the link
  std::vector<SloshMode> modes_;
  Vec3 settle_ = Vec3(0, 0, -1);  // tank frame: where the fuel settles (against the thrust)
  double min_accel_ = 1e-4;       // [m/s^2] floor of the acceleration for derived parameters
  double accel0_ = 0.0;           // [m/s^2] acceleration assumed before the first step (0: the loads')
  Vec3 gravity_ = Vec3::Zero();
  // Where burnt fuel leaves from: every part in proportion to its mass, or first what each
  // slosh mode loses as the fill falls (Exhaust::Losses), the rest from the rigid fuel.
  enum class Exhaust { Proportional, Losses };
  Exhaust exhaust_ = Exhaust::Proportional;
};

// First-mode slosh of an upright cylindrical tank (radius R, fill height h), potential
// flow (Abramson, NASA SP-106, 1966, ch. 6; Dodge, SwRI 2000, ch. 3), xi = 1.8412:
//   omega^2 = a xi tanh(xi h / R) / R
//   m1 / m_fuel = 2 tanh(xi h / R) / (xi (xi^2 - 1) h / R)
//   pendulum analog length L1 = a / omega^2 = R / (xi tanh(xi h / R))
struct CylinderSlosh {
  double omega2_per_accel, mass_fraction, pendulum_length;
};
CylinderSlosh cylinder_first_mode(double radius, double fill_height);

}  // namespace tvsim
