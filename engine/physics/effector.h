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
//   after_step(t + dt, dt, x, out)
//                            once the step is accepted: say which mass properties change,
//                            which mass leaves, which events happened (StepChanges); the
//                            engine applies them all and keeps the momentum.
//   observe(t + dt)          after that: read the plant as the next step starts from it.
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
#include <utility>
#include <vector>

#include "tvsim/types.h"
#include "tvsim/controller.h"
#include "engine/core/world.h"
#include "engine/spec/element_catalog.h"

class btMultiBodyDynamicsWorld;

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

// What an effector changes when a step is accepted, handed back to the engine. The
// engine applies every effector's changes of one step together, after all of them have
// spoken, and does the momentum bookkeeping (BulletPlant::finish_step): on a floating base
// it sets the velocities so that what remains has the linear momentum, the angular
// momentum and the centre of mass of before the step's changes, less what left as
// exhaust. Mass moved inside the plant (a pump between tanks, a model whose COM moves with
// the fill) therefore keeps the momentum; mass that leaves takes its share with it.
struct StepChanges {
  // Mass [kg], centre of mass (scene link frame) and inertia about it (scene link axes,
  // full symmetric) that link (-1 base) takes. Positions and joint coordinates of the
  // scene frames are kept. A later entry for the same link replaces an earlier one.
  struct Mass { int link; MassProperties mp; };
  // Mass [kg] that leaves the plant from `link`: its centre of mass at `point` (scene link
  // frame), moving with the link there, with `inertia` [kg m^2] about that point (link
  // axes) for the spin it takes along. Evaluated at the state the step ended in.
  struct Exhaust { int link; double mass; Vec3 point; Mat3 inertia; };

  void set_mass_properties(int link, const MassProperties& mp) { masses.push_back({link, mp}); }
  void exhaust(int link, double mass, const Vec3& point, const Mat3& inertia) {
    exhausts.push_back({link, mass, point, inertia});
  }
  void event(std::string message) { events.push_back(std::move(message)); }  // the run's event log
  void clear() { masses.clear(); exhausts.clear(); events.clear(); }
  bool empty() const { return masses.empty() && exhausts.empty() && events.empty(); }

  std::vector<Mass> masses;
  std::vector<Exhaust> exhausts;
  std::vector<std::string> events;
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

  // Once per accepted step, at the new time t [s], with the effector's states x: say what
  // changes (mass properties, exhaust, events) into `out`. The plant still holds the state
  // and the mass properties the step ended with; nothing is applied before every effector
  // has spoken, so the order of effectors does not change what they read.
  virtual void after_step(double t, double dt, const double* x, StepChanges& out) {
    (void)t; (void)dt; (void)x; (void)out;
  }
  // Once the step's changes are applied and the momentum kept: a read-only look at the
  // plant as the next step starts from it (records for metrics).
  virtual void observe(double t) { (void)t; }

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

// Declares the channel `key` of an element kind (engine/spec/element_catalog.cc) as `name`,
// with the unit (`prismatic`: of a prismatic joint) and the meaning (<c> = `component`) the
// catalog gives it. std::logic_error when the catalog has no such key.
inline void add_channel(Channels& ch, const ElementKind& kind, std::string_view key, const std::string& name,
                        std::function<double()> get, bool prismatic = false, std::string_view component = {}) {
  const ChannelDecl& d = kind.channel(key);
  ch.add(name, d.unit_for(prismatic), d.describe(component), std::move(get));
}

// Builds an effector for one <element>; `plant` is the body named by element.body.
// Throws InputError at the element's (or a parameter's) line on bad input.
using EffectorFactory =
    std::function<std::unique_ptr<Effector>(const ElementSpec&, const SceneSpec&, BulletPlant&)>;

// Every effector kind by element name. Built explicitly in effectors/registry.cc.
const std::map<std::string, EffectorFactory>& effector_registry();

// Effectors that add rigid bodies to the dynamics world (the element catalog's contact
// kinds: particles); the Bullet world builds them with its btMultiBodyDynamicsWorld.
using ContactEffectorFactory = std::function<std::unique_ptr<Effector>(const ElementSpec&, const SceneSpec&, BulletPlant&,
                                                                       btMultiBodyDynamicsWorld&)>;
const std::map<std::string, ContactEffectorFactory>& contact_effector_registry();

}  // namespace tvsim
