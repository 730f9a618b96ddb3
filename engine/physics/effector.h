// Effectors: things attached to a Bullet plant that add forces at every integrator stage,
// change a link's mass properties between steps, and may carry ODE states of their own
// (a tank's fill level, a slosh phase) that are integrated together with the multibody.
//
// Life of an effector in one physics step of size dt, starting at time t:
//   apply(s)                 at every integrator stage (RK4: 4 times; Dopri5: 6 or 7 per
//                            internal step; Bullet stepping: once at t). Read the stage
//                            state through s, add forces through s, write the derivative
//                            of the effector's own states into s.dx. Must not change
//                            anything else: a stage may be rejected (Dopri5).
//   after_step(t + dt, dt, x, host)
//                            once the step is accepted: change mass properties through
//                            host (set_link_mass_properties), emit events.
//
// Effectors are built from the scene's <element> entries by kind (effector_registry());
// an unknown kind is an InputError at the element's line. Add a kind with one line in
// engine/physics/effectors/registry.cc.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "tvsim/types.h"
#include "tvsim/controller.h"
#include "engine/core/world.h"

namespace tvsim {

class BulletPlant;
struct ElementSpec;
struct SceneSpec;

// The state of one plant at one integrator stage, and the channel through which an
// effector adds loads to it. Poses and velocities are in the scene's link frames
// (link = -1 is the base). Forces and torques are world axes.
class StageState {
 public:
  virtual ~StageState() = default;
  virtual double time() const = 0;                         // stage time [s]
  virtual Pose link_pose(int link) const = 0;              // world_T_link
  virtual Vec3 link_point_velocity(int link, const Vec3& point_in_link) const = 0;  // [m/s] world
  virtual Vec3 link_angular_velocity(int link) const = 0;  // [rad/s] world axes
  virtual double joint_position(int link) const = 0;       // 1-dof joints [rad or m]
  virtual double joint_rate(int link) const = 0;           // 1-dof joints [rad/s or m/s]

  // Loads, accumulated over the stage.
  virtual void add_force(int link, const Vec3& force_world, const Vec3& point_world) = 0;  // [N] at a world point
  virtual void add_torque(int link, const Vec3& torque_world) = 0;                          // [N m]
  virtual void add_joint_torque(int link, double tau) = 0;                                  // 1-dof joints [N m or N]

  // The effector's own states at the stage and their derivatives (state_size() each).
  const double* x = nullptr;
  double* dx = nullptr;
};

// What an effector may change between steps. The engine does the momentum bookkeeping:
// effectors say what the mass properties become and which mass leaves the plant, from
// where; after every effector's after_step of a step the engine sets the velocities so
// that what remains has the momentum that physics says (see BulletPlant::finish_step).
class EffectorHost {
 public:
  virtual ~EffectorHost() = default;
  // Mass, centre of mass (scene link frame) and inertia about it (scene link axes, full
  // symmetric). Positions and joint coordinates of the scene frames are kept; on a
  // floating base the velocities are then corrected so that the plant's linear momentum,
  // angular momentum and centre of mass are those of before the step's changes, less what
  // left through exhaust() (mass moved inside the plant, or a model whose COM moves with
  // the fill, keeps the momentum; mass that leaves takes its share with it).
  virtual void set_link_mass_properties(int link, const MassProperties& mp) = 0;
  // Mass [kg] that leaves the plant at this step's end from `link`: its centre of mass is
  // at point (scene link frame) and it moves with the link there; inertia [kg m^2] about
  // that point (link axes) for the spin it takes along. Declare it before changing the
  // link's mass properties, in the same after_step.
  virtual void exhaust(int link, double mass, const Vec3& point, const Mat3& inertia) {
    (void)link; (void)mass; (void)point; (void)inertia;
  }
  virtual MassProperties link_mass_properties(int link) const = 0;
  virtual void event(const std::string& message) = 0;  // lands in the run's event log

  // Momentum of the whole plant: system COM [m] world, linear momentum [kg m/s] and
  // angular momentum about the COM [kg m^2/s], world axes. For mass moved inside the
  // system (a pump between tanks): read it, change the mass properties, restore it
  // (restore_momentum moves the base and changes its twist, joint rates kept).
  struct Momentum { Vec3 com = Vec3::Zero(), linear = Vec3::Zero(), angular = Vec3::Zero(); };
  virtual Momentum momentum() const { return {}; }
  virtual void restore_momentum(const Momentum& m) { (void)m; }
};

class Effector {
 public:
  virtual ~Effector() = default;
  virtual const std::string& name() const = 0;

  // Extra ODE states (0 = none) and their initial values.
  virtual int state_size() const { return 0; }
  virtual void initial_state(double* x) const { (void)x; }

  // Add loads at a stage; write dx when state_size() > 0. Called often: do not allocate.
  virtual void apply(StageState& s) = 0;

  // Once per accepted step, at the new time t [s], with the effector's states x.
  virtual void after_step(double t, double dt, const double* x, EffectorHost& host) {
    (void)t; (void)dt; (void)x; (void)host;
  }

  // Intercepts the base torque a controller commands (body axes) before it is applied
  // (attitude actuators that saturate or quantise). Return false when not an actuator.
  virtual bool map_base_torque(const Vec3& commanded_body, Vec3& delivered_body) const {
    (void)commanded_body; (void)delivered_body;
    return false;
  }

  virtual void declare_channels(Channels& channels, const std::function<const double*()>& state) {
    (void)channels; (void)state;
  }
  virtual std::string check_finite(const double* x) const { (void)x; return {}; }

  // Potential energy [J] the effector stores at the current state (springs of slosh
  // modes); part of the plant's logged energy.
  virtual double potential_energy() const { return 0.0; }

  // Intercepts the actuated joint positions a controller reads through Plant::q() (joint
  // encoders that quantise). Return false when not a joint sensor. BulletPlant's own
  // channels and state stay the truth.
  virtual bool map_joint_positions(VecX& q) const { (void)q; return false; }

  // Ground truth a controller may ask for through Plant::truth (e.g. "sensor.imu.q").
  virtual bool truth(std::string_view key, VecX& value) const { (void)key; (void)value; return false; }
  // Summary metrics at the end of the run (also after a failure).
  virtual void finish(Metrics& metrics) { (void)metrics; }

  // What frames should show of the effector's state after the last accepted step
  // (particles, liquid, slosh masses, streams, plumes), world coordinates; appends.
  virtual void drawables(Drawables& out) const { (void)out; }
};

// Builds an effector for one <element>; `plant` is the body named by element.body.
// Throws InputError at the element's (or a parameter's) line on bad input.
using EffectorFactory =
    std::function<std::unique_ptr<Effector>(const ElementSpec&, const SceneSpec&, BulletPlant&)>;

// Every effector kind by element name. Built explicitly in effectors/registry.cc.
const std::map<std::string, EffectorFactory>& effector_registry();

}  // namespace tvsim
