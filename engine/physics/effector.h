// Effectors: things attached to a Bullet plant that add forces at every integrator stage,
// change a link's mass properties between steps, and may carry ODE states of their own
// (a tank's fill level, a wheel's spin) that are integrated together with the multibody,
// and discrete states (what they decided at the last step, their records) that live in
// the run's data beside the state vector (MuJoCo's plugin_state).
//
// An effector sees the plant through two faces, never the concrete plant:
//   PlantBuild  while its factory runs: the model (links, spec), the link mass properties
//               and the initial changes it wants (mass properties, a joint's start), the
//               mass parts it contributes to a link, the reservoirs it holds or draws
//               from, the random streams it uses. Everything it asks for here is the
//               plant's to keep; the effector keeps only the handles (small integers).
//   PlantView   for the rest of the run: the reads of the current state (poses,
//               velocities, mass properties, composite, momentum, reservoir masses), const.
//
// Life of an effector in one physics step of size dt, starting at time t:
//   apply(s)                 at every integrator stage (RK4: 4 times; Dopri5: 6 or 7 per
//                            internal step; Bullet stepping: once at t). Read the stage
//                            state through s, add forces through s, write the derivative
//                            of the effector's own states into s.dx, declare the flows it
//                            draws from reservoirs (s.flow). Must not change anything
//                            else: a stage may be rejected (Dopri5). Its discrete state
//                            s.d is read-only here.
//   after_step(t + dt, dt, run, out)
//                            once the step is accepted: update the discrete state run.d,
//                            say which mass properties change, which mass leaves, which
//                            events happened (StepChanges); the engine applies them all
//                            and keeps the momentum.
//   observe(t + dt, run)     after that: read the plant as the next step starts from it.
//   commanded(t + dt, run)   between steps, each time a controller changes a base torque
//                            or force command.
// Between steps an attitude actuator also sees the base torque a controller commands
// (map_base_torque), and may record what it decided in its discrete state.
//
// The books. The plant's momentum and energy are those of its links plus what each
// effector reports through momentum() and kinetic_energy() (a rotor spinning inside its
// link: the link carries the rotor's mass and transverse inertia, the effector the spin),
// plus potential_energy(). Mass moves only through StepChanges and the reservoirs' flows.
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
#include "tvsim/source.h"
#include "engine/core/rng.h"
#include "engine/core/world.h"
#include "engine/spec/element_catalog.h"

class btMultiBodyDynamicsWorld;

namespace tvsim {

struct ElementSpec;
struct SceneSpec;
struct MultibodySpec;
struct JointSpaceDynamics;
class Effector;

// An effector's part of the run's data, for reading: its ODE states x (state_size(), in
// the world's state vector), its discrete state d (discrete_size(), the plant's run data)
// and its stage records r (record_size(): what it computed at the last stage evaluated,
// for the log; not state).
struct EffectorState {
  const double* x = nullptr;
  const double* d = nullptr;
  const double* r = nullptr;
};

// The same between steps, where the discrete state may change, with the random streams
// the effector asked for (PlantBuild::random_stream), which are run data too.
class EffectorRun {
 public:
  EffectorRun(const double* x, double* d, std::vector<Rng>* rngs) : x(x), d(d), rngs_(rngs) {}
  const double* x;
  double* d;
  Rng& random(int stream) const { return (*rngs_)[size_t(stream)]; }

 private:
  std::vector<Rng>* rngs_;
};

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

  // Reservoirs (PlantBuild::reservoir): the mass a reservoir holds at this stage [kg],
  // and a flow (PlantBuild::burn, transfer) of mdot [kg/s] at this stage. The reservoirs'
  // mass states take the sum of the flows declared at the stage.
  virtual double reservoir_mass(int reservoir) const = 0;
  virtual void flow(int flow, double mdot) = 0;

  // The effector's own states at the stage and their derivatives (state_size() each), its
  // discrete state (read-only at stages) and its stage records (record_size(), written
  // at every stage: the last stage evaluated is what channels read).
  const double* x = nullptr;
  double* dx = nullptr;
  const double* d = nullptr;
  double* r = nullptr;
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
  // full symmetric) that link (-1 base) takes, or (part >= 0) that one mass part of the
  // link takes (PlantBuild::mass_part: the link is then its own mass when the first part
  // was declared plus its parts). Positions and joint coordinates of the scene frames are
  // kept. A later entry for the same link (or part) replaces an earlier one.
  struct Mass { int link; MassProperties mp; int part = -1; };
  // Mass [kg] that leaves the plant from `link`: its centre of mass at `point` (scene link
  // frame), moving with the link there, with `inertia` [kg m^2] about that point (link
  // axes) for the spin it takes along. Evaluated at the state the step ended in.
  struct Exhaust { int link; double mass; Vec3 point; Mat3 inertia; };

  // A link that is a mode of a continuum (a slosh mode of a tank's fuel: a spherical or
  // prismatic joint) whose mass and geometry the effector changes between steps by flows
  // inside the plant. The engine re-sets its joint rate so that (docs/math.md, "Slosh modes
  // whose parameters follow the fill"): the exhaust declared from the link takes its own
  // momentum about the joint; mass leaving the link for the rest of the plant keeps the
  // link's velocity (takes its share of the momentum); mass joining it comes from
  // `from_point` (scene frame of link `from_link`) with that point's velocity; and a change
  // of the link's geometry (its centre of mass moving along a pendulum's rod, its inertia)
  // keeps its momentum about the joint (angular momentum about a spherical joint's pivot,
  // linear momentum along a prismatic joint's axis, both relative to the joint's parent
  // side). The rest of the plant then takes the total momentum.
  struct Mode { int link; int from_link; Vec3 from_point; };

  void set_mass_properties(int link, const MassProperties& mp) { masses.push_back({link, mp, -1}); }
  void keep_mode_momentum(int link, int from_link, const Vec3& from_point) { modes.push_back({link, from_link, from_point}); }
  // `part` is a handle from PlantBuild::mass_part(link).
  void set_mass_part(int link, int part, const MassProperties& mp) { masses.push_back({link, mp, part}); }
  void exhaust(int link, double mass, const Vec3& point, const Mat3& inertia) {
    exhausts.push_back({link, mass, point, inertia});
  }
  void event(std::string message) { events.push_back(std::move(message)); }  // the run's event log
  void clear() { masses.clear(); exhausts.clear(); modes.clear(); events.clear(); }
  bool empty() const { return masses.empty() && exhausts.empty() && modes.empty() && events.empty(); }

  std::vector<Mass> masses;
  std::vector<Mode> modes;
  std::vector<Exhaust> exhausts;
  std::vector<std::string> events;
};

// The base torque a controller commands (Plant::set_base_torque, body axes), passed
// through the plant's attitude actuators in scene order. Each actuator takes what it
// handles out of `remaining` (what it leaves there goes on to the next one) and says what
// it delivers: an external torque on the base (the plant applies the sum over the step,
// body axes), or an internal one (a wheel's reaction: its own states apply it, the
// plant only reports it in Plant::applied_base_torque()).
struct BaseTorque {
  Vec3 remaining = Vec3::Zero();
  void deliver_external(const Vec3& tq) { external = any_external ? Vec3(external + tq) : tq; any_external = true; delivered_internal(tq); }
  void deliver_internal(const Vec3& tq) { delivered_internal(tq); }
  Vec3 external = Vec3::Zero();
  Vec3 delivered = Vec3::Zero();  // external + internal
  bool any_external = false, any_delivered = false;

 private:
  void delivered_internal(const Vec3& tq) { delivered = any_delivered ? Vec3(delivered + tq) : tq; any_delivered = true; }
};

// The const view of a plant that effectors read between steps, and from their channels,
// drawables and truths: the current state (the one the next step starts from). Frames
// and units as in StageState.
class PlantView {
 public:
  virtual ~PlantView() = default;
  virtual const std::string& name() const = 0;   // the body's name
  virtual double time() const = 0;               // [s] the world's clock
  virtual bool floating_base() const = 0;
  virtual const MultibodySpec& spec() const = 0; // the body as built (with effectors' links)
  virtual int dof() const = 0;                   // actuated joints
  virtual VecX q() const = 0;                    // actuated joint positions (as the encoders report them)
  virtual Pose link_pose(int link) const = 0;
  virtual Vec3 link_point_velocity(int link, const Vec3& point_in_link) const = 0;
  virtual Vec3 link_angular_velocity(int link) const = 0;
  virtual double joint_position(int link) const = 0;
  virtual double joint_rate(int link) const = 0;
  virtual Pose base_pose() const = 0;
  virtual Vec3 base_angular_velocity() const = 0;   // body axes
  // Mass, COM (scene link frame) and inertia about it of link (-1 base), as Bullet holds it.
  virtual MassProperties link_mass_properties(int link) const = 0;
  // Composite of the links: COM world, inertia about it in base axes (Plant::composite).
  virtual MassProperties composite() const = 0;
  // Total linear momentum [kg m/s] world (links and effectors).
  virtual Vec3 linear_momentum() const = 0;
  // What the effectors report through Effector::momentum: angular momentum [kg m^2/s]
  // about the world origin, world axes (a rotor's spin).
  virtual Vec3 effector_angular_momentum() const = 0;
  // The base torque the actuators deliver (Plant::applied_base_torque), body axes [N m].
  virtual Vec3 applied_base_torque() const = 0;
  // The sum of the external forces other than gravity on the plant at the current state
  // and time, as the next stage applies them (effectors' loads, the scene's loads, the held
  // base force command) [N, world]: the plant's centre of mass accelerates at this / mass
  // plus gravity, when nothing else touches it (contacts, which only a step finds).
  // Evaluates the loads once (a probe: the state, the effectors' stage records and
  // derivatives are as they were).
  virtual Vec3 external_force() const = 0;
  // Mass [kg] of a reservoir (a handle from PlantBuild::reservoir) at the end of the last
  // accepted step (the start of the next one).
  virtual double reservoir_mass(int reservoir) const = 0;
  virtual double reservoir_capacity(int reservoir) const = 0;
  virtual const std::string& reservoir_name(int reservoir) const = 0;
  // Joint-space dynamics at the current state (engine/physics/joint_space.h).
  virtual JointSpaceDynamics joint_space() const = 0;
  // Any effector's part of the run's data (an effector reads its own: public accessors
  // of effector classes, tests).
  virtual EffectorState effector_state(const Effector& e) const = 0;
};

// What a factory may do to the plant while the effector is built. Every declaration made
// while a factory runs belongs to the effector it returns.
class PlantBuild : public PlantView {
 public:
  // Link index by name: -1 the base ("base" or ""), -2 when the body has no such link.
  virtual int link_index(const std::string& link) const = 0;
  // Initial changes, applied when the effector is added: link mass properties (keeping the
  // scene frames' positions and velocities, no momentum bookkeeping) and a 1-dof joint's
  // position [rad or m] and rate.
  virtual void initial_mass(int link, const MassProperties& mp) = 0;
  virtual void initial_joint(int link, double q, double qd) = 0;
  // A mass part of link: from then on the link's mass properties are the link's own (as
  // when its first part is declared) plus every part's (StepChanges::set_mass_part). The
  // part starts with `initial` (link frame; none by default), which the link takes at once
  // (an initial change). Returns the part's handle.
  virtual int mass_part(int link, const MassProperties& initial = MassProperties{}) = 0;
  // A reservoir this effector holds: its mass and the mass burnt from it are its own ODE
  // states mass_state and burnt_state (indices into its states), which take the sum of
  // the flows other effectors declare at every stage (the effector leaves their
  // derivatives alone). Names are unique in the plant. Returns a reservoir handle.
  virtual int add_reservoir(const std::string& name, int mass_state, int burnt_state, double capacity,
                            const SourceLoc& loc) = 0;
  // A reservoir by name, for effectors that draw from it: a handle, resolved once every
  // element of the plant is built (declaration order does not matter); an unknown name is
  // an InputError at loc naming `element`.
  virtual int reservoir(const std::string& name, const SourceLoc& loc, const std::string& element) = 0;
  // Flows between reservoir handles: a burn leaves the plant (its mass leaves as exhaust,
  // which the reservoir declares), a transfer moves mass from one to another. Returns a
  // flow handle for StageState::flow.
  virtual int burn(int reservoir) = 0;
  virtual int transfer(int from, int to) = 0;
  // A random stream of the run, seeded by stream_seed(scene seed, name); its state is run
  // data. Returns its handle for EffectorRun::random.
  virtual int random_stream(const std::string& name) = 0;
};

class Effector {
 public:
  virtual ~Effector() = default;
  virtual const std::string& name() const = 0;

  // Extra ODE states (0 = none) and their initial values.
  virtual int state_size() const { return 0; }
  virtual void initial_state(double* x) const { (void)x; }
  // Discrete states (0 = none), run data, and their initial values.
  virtual int discrete_size() const { return 0; }
  virtual void initial_discrete(double* d) const { (void)d; }
  // Stage records (0 = none): values computed at stages for the log (a flow), zero at first.
  virtual int record_size() const { return 0; }

  // Once every element of the plant is built (reservoir handles resolve now): checks that
  // depend on other elements (InputError at the element's line).
  virtual void connect(const PlantView& plant) { (void)plant; }

  // Add loads at a stage; write dx when state_size() > 0. Called often: do not allocate.
  virtual void apply(StageState& s) = 0;

  // Once per accepted step, at the new time t [s]: update the discrete state, say what
  // changes (mass properties, exhaust, events) into `out`. The plant still holds the state
  // and the mass properties the step ended with; nothing is applied before every effector
  // has spoken, so the order of effectors does not change what they read.
  virtual void after_step(double t, double dt, EffectorRun& run, StepChanges& out) {
    (void)t; (void)dt; (void)run; (void)out;
  }
  // Once the step's changes are applied and the momentum kept: a look at the plant as the
  // next step starts from it (records for metrics, sensors' samples).
  virtual void observe(double t, EffectorRun& run) { (void)t; (void)run; }
  // Between steps, once a controller has changed a command that may move the plant
  // (Plant::set_base_torque, after the attitude actuators have taken it; set_base_force):
  // the loads of the next step are no longer those observe saw.
  virtual void commanded(double t, EffectorRun& run) { (void)t; (void)run; }

  // Attitude actuators (see BaseTorque): take part of the command, say what is delivered,
  // record in run.d what the next steps need. Return false when not an actuator.
  virtual bool map_base_torque(BaseTorque& torque, EffectorRun& run) { (void)torque; (void)run; return false; }

  // Channels read the run's data through `now` (valid for the whole run).
  virtual void declare_channels(Channels& channels, const std::function<EffectorState()>& now) {
    (void)channels; (void)now;
  }
  virtual std::string check_finite(const double* x) const { (void)x; return {}; }

  // The books (see the top): potential energy [J] the effector stores (springs of slosh
  // modes); kinetic energy [J], linear momentum [kg m/s] and angular momentum about the
  // world origin [kg m^2/s] (world axes) of what its own states move beyond the links'
  // rigid bodies. Added to out / returned; the plant sums them.
  virtual double potential_energy(const EffectorState& st) const { (void)st; return 0.0; }
  virtual double kinetic_energy(const EffectorState& st) const { (void)st; return 0.0; }
  // Returns false (and adds nothing) when the effector carries no momentum of its own.
  virtual bool momentum(const EffectorState& st, Vec3& linear, Vec3& angular) const {
    (void)st; (void)linear; (void)angular;
    return false;
  }

  // Intercepts the actuated joint positions a controller reads through Plant::q() (joint
  // encoders that quantise). Return false when not a joint sensor. BulletPlant's own
  // channels and state stay the truth.
  virtual bool map_joint_positions(VecX& q) const { (void)q; return false; }

  // Ground truth a controller may ask for through Plant::truth (e.g. "sensor.imu.q").
  virtual bool truth(std::string_view key, VecX& value, const EffectorState& st) const {
    (void)key; (void)value; (void)st;
    return false;
  }
  // Summary metrics at the end of the run (also after a failure).
  virtual void finish(Metrics& metrics, const EffectorState& st) { (void)metrics; (void)st; }

  // What frames should show of the effector's state after the last accepted step
  // (particles, liquid, slosh masses, streams, plumes), world coordinates; appends.
  virtual void drawables(Drawables& out, const EffectorState& st) const { (void)out; (void)st; }
};

// Declares the channel `key` of an element kind (engine/spec/element_catalog.cc) as `name`,
// with the unit (`prismatic`: of a prismatic joint) and the meaning (<c> = `component`) the
// catalog gives it. std::logic_error when the catalog has no such key.
inline void add_channel(Channels& ch, const ElementKind& kind, std::string_view key, const std::string& name,
                        std::function<double()> get, bool prismatic = false, std::string_view component = {}) {
  const ChannelDecl& d = kind.channel(key);
  ch.add(name, d.unit_for(prismatic), d.describe(component), std::move(get));
}

// Builds an effector for one <element>; `plant` is the build face of the body named by
// element.body. Throws InputError at the element's (or a parameter's) line on bad input.
using EffectorFactory =
    std::function<std::unique_ptr<Effector>(const ElementSpec&, const SceneSpec&, PlantBuild&)>;

// Every effector kind by element name. Built explicitly in effectors/registry.cc.
const std::map<std::string, EffectorFactory>& effector_registry();

// Effectors that add rigid bodies to the dynamics world (the element catalog's contact
// kinds: particles); the Bullet world builds them with its btMultiBodyDynamicsWorld.
using ContactEffectorFactory = std::function<std::unique_ptr<Effector>(const ElementSpec&, const SceneSpec&, PlantBuild&,
                                                                       btMultiBodyDynamicsWorld&)>;
const std::map<std::string, ContactEffectorFactory>& contact_effector_registry();

}  // namespace tvsim
