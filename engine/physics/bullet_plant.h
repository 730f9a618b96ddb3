// BulletPlant: one multibody tree of a scene on Bullet's btMultiBody (Featherstone), with
// the Plant face controllers see. No Bullet header here: engine/sim includes this file.
//
// Frames. The scene describes every link in its own frame L (joint at L's origin, COM and
// a full inertia tensor in L). Bullet wants each link's frame at its COM with principal
// axes; the plant keeps for each link the rotation P (columns: principal axes in L, a
// proper rotation) and translates: Bullet frame B = L * (com, P). Everything public here
// speaks in the scene's frames.
//
// State vector y of the plant (what tvsim's integrators advance), in Bullet's frames:
//   positions:  [base COM position (3, world), base attitude world_R_B as w,x,y,z (4)]
//               when floating, then per link: revolute/prismatic q (1), spherical
//               joint quaternion w,x,y,z (4, B_parent-zero to B), fixed none;
//   rates:      [base COM velocity (3, world), base angular velocity (3, world)] when
//               floating, then per link the joint rates (spherical: 3, relative angular
//               velocity in the link's B axes);
//   effectors:  each effector's own states, in the order they were added.
// Effectors' discrete states are run data beside y (discrete_), each effector's block in
// the order they were added.
// derivative(t, y, dy) is Bullet's articulated-body forward dynamics at (t, y) with the
// held commands, the scene's loads at t, joint friction at the stage rates, gravity and
// the effectors' loads applied freshly; quaternion rates are 1/2 w (x) q (world w, base)
// and 1/2 q (x) w (local w, spherical joints).
//
// Model, mass state, run data. What the plant holds falls in three parts (the private
// members below are in the same three blocks):
//   the model (PlantModel, plant_model.h): everything static, built once from the spec in
//     the constructor, completed by add_load and add_effector while the world is built,
//     and const from bind_state (or the first finish_step) on (model());
//   the mass state (PlantMasses, mass_state.h): every body's mass properties, state of
//     the run (fuel burns and moves), written only by set_link_mass_properties: while the
//     plant is built, by tests, and by finish_step with the effectors' changes;
//   run data: held commands, held stops, actuator-limit statistics, exhaust totals,
//     events, Bullet's multibody, caches and scratch.
// The dynamic state itself is the state vector y (above), owned by the world.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "tvsim/types.h"
#include "engine/core/clock.h"
#include "engine/physics/effector.h"
#include "engine/physics/mass_state.h"
#include "engine/physics/plant_model.h"
#include "engine/spec/spec.h"
#include "tvsim/controller.h"
#include "tvsim/plant.h"

class btMultiBody;
class btMultiBodyConstraint;

namespace tvsim {

// Effectors see the plant only through its two faces (effector.h): PlantBuild while
// their factories run, PlantView afterwards.
class BulletPlant final : public Plant, public PlantBuild {
 public:
  // Builds the btMultiBody (not yet in any dynamics world). Throws InputError at the
  // offending element's line.
  BulletPlant(const MultibodySpec& spec, const PhysicsSpec& physics);
  ~BulletPlant() override;
  BulletPlant(const BulletPlant&) = delete;
  BulletPlant& operator=(const BulletPlant&) = delete;

  // ------------------------------------------------------------------ Plant
  const std::string& name() const override { return model_->name; }
  // The world's clock (set_clock); 0 before the plant is in a world.
  double time() const override { return clock_ ? clock_->time() : 0.0; }
  int dof() const override { return int(model_->actuated.size()); }
  VecX q() const override;
  VecX qd() const override;
  void read_q(VecX& out) const override;
  void read_qd(VecX& out) const override;
  std::vector<std::string> joint_names() const override;
  bool floating_base() const override { return model_->floating; }
  Pose base_pose() const override;
  Vec3 base_linear_velocity() const override;   // world [m/s], of the scene base origin
  Vec3 base_angular_velocity() const override;  // body axes [rad/s]
  void set_joint_torques(const VecX& tau) override;
  void set_base_torque(const Vec3& torque_body) override;
  // Applied at the base's centre of mass (a force through the COM: no moment).
  void set_base_force(const Vec3& force_world) override;
  // What the attitude actuators deliver (external and internal, BaseTorque), body axes.
  Vec3 applied_base_torque() const override;
  // Held joint torques per actuated joint, as delivered (clipped to the joints' effort
  // limits; as commanded while clipping is off).
  const VecX& joint_torques() const { return clip_efforts_ ? applied_torques() : tau_cmd_; }
  const VecX& commanded_joint_torques() const { return tau_cmd_; }
  // Off while joint-space quantities are probed with unit torques (joint_space.h).
  void set_effort_clipping(bool on) { clip_efforts_ = on; }
  MassProperties composite() const override;
  // Analytic rate of the kinematic part (links moving relative to the base, at the
  // current rates) plus the effectors' mass changes of the last step divided by dt.
  Mat3 composite_inertia_rate() const override;
  Vec3 angular_momentum() const override;
  // Keys: "energy" (kinetic, with the armature's, + potential in gravity, of joint springs
  // and of effectors' springs such as slosh modes) [J], "kinetic", "potential",
  // "linear_momentum" (3) [kg m/s], and the joint-space keys of joint_space.h ("M", "bias",
  // "friction", "link<k>.I", "link<k>.d").
  bool truth(std::string_view key, VecX& value) const override;

  // ------------------------------------------------------------------ model and mass state
  // The static model (see the header comment): const once the plant is complete.
  const PlantModel& model() const { return *model_; }
  // Every body's mass properties now (index 0 base, i + 1 link i).
  const PlantMasses& masses() const { return masses_; }
  // Mass, centre of mass (scene link frame) and inertia about it (scene link axes) of link
  // (-1 base). Setting them keeps the positions and velocities of the scene frames (no
  // momentum bookkeeping: for building the plant and for tests; between steps effectors
  // hand their changes to finish_step through StepChanges).
  void set_link_mass_properties(int link, const MassProperties& mp);
  MassProperties link_mass_properties(int link) const override;
  // Velocity [m/s] (world) of a point given in the scene frame of link (-1 base).
  Vec3 link_point_velocity(int link, const Vec3& point_in_link) const override;
  // Angular velocity [rad/s] (world axes) of link (-1 base).
  Vec3 link_angular_velocity(int link) const override;
  // Mass that left as exhaust (StepChanges::exhaust) since the start: linear momentum
  // [kg m/s] and angular momentum about the world origin [kg m^2/s] it took (world axes)
  // at the time it left.
  // What left the plant as exhaust so far: mass [kg], linear momentum [kg m/s], angular
  // momentum about the world origin [kg m^2/s] (world axes) and kinetic energy [J], each
  // part with the velocity it had when it left.
  struct ExhaustTotal { double mass = 0.0; Vec3 linear = Vec3::Zero(), angular = Vec3::Zero(); double energy = 0.0; };
  const ExhaustTotal& exhaust_total() const { return exhaust_total_; }
  // The last finish_step changed mass properties (an integrator's carried derivative is stale).
  bool masses_changed() const { return mass_changed_; }
  // Momentum of the whole plant (links and effectors' books): system COM [m] world,
  // linear momentum [kg m/s] and angular momentum about the COM [kg m^2/s], world axes.
  struct Momentum { Vec3 com = Vec3::Zero(), linear = Vec3::Zero(), angular = Vec3::Zero(); };
  Momentum momentum() const;

  // ------------------------------------------------------------------ for the world
  const MultibodySpec& spec() const override { return model_->spec; }
  int num_links() const { return int(model_->links.size()); }
  int link_index(const std::string& link) const override { return model_->spec.link_index(link); }
  // Whoever writes through this pointer changes the state behind the plant's back: the
  // plant then writes its next stage state in full.
  void set_clock(const StepClock* clock) { clock_ = clock; }
  // Bullet's multibody holding the plant's current state (for the dynamics world and
  // for reading Bullet's own view in tests). What is written through it is not the
  // plant's state: the plant writes its state again before the next evaluation.
  btMultiBody* multibody() { sync_bullet(); mb_holds_written_ = mb_holds_y_ = false; return mb_.get(); }

  // Effectors add loads per stage; loads from the scene are added once at build.
  // `loc` and `kind`: the scene element it came from (named in errors about it). Both
  // complete the model: they throw std::logic_error once it is const (after bind_state or
  // finish_step).
  // Declarations an effector's factory made through the build face (reservoirs, mass
  // parts, random streams) belong to the next effector added.
  void add_effector(std::unique_ptr<Effector> e, SourceLoc loc = {}, std::string kind = {});
  const std::vector<std::unique_ptr<Effector>>& effectors() const { return effectors_; }
  // Effector e's part of the run's data (ODE states in y, discrete states).
  EffectorState effector_state(size_t e) const;
  EffectorState effector_state(const Effector& e) const override;

  // ------------------------------------------------------------------ the faces (effector.h)
  // PlantView (besides the Plant methods of the same names):
  Vec3 linear_momentum() const override;
  Vec3 effector_angular_momentum() const override;
  Vec3 external_force() const override;
  double reservoir_mass(int reservoir) const override;
  double reservoir_capacity(int reservoir) const override;
  const std::string& reservoir_name(int reservoir) const override;
  JointSpaceDynamics joint_space() const override;
  // PlantBuild: only while the model is built (std::logic_error afterwards).
  void initial_mass(int link, const MassProperties& mp) override;
  void initial_joint(int link, double q, double qd) override;
  int mass_part(int link, const MassProperties& initial = MassProperties{}) override;
  int add_reservoir(const std::string& name, int mass_state, int burnt_state, double capacity,
                    const SourceLoc& loc) override;
  int reservoir(const std::string& name, const SourceLoc& loc, const std::string& element) override;
  int burn(int reservoir) override;
  int transfer(int from, int to) override;
  int random_stream(const std::string& name) override;
  using Load = PlantLoad;
  void add_load(const Load& load);

  // State vector (see the header comment). The plant's state y is the only owner of its
  // dynamic state: every accessor reads it. It lives in the plant until a world binds it
  // to its part of the world's one vector (bind_state); Bullet's multibody is written from
  // it only where Bullet evaluates something (forward dynamics, link kinematics, its own
  // step), and skipped when it already holds it.
  int state_size() const { return model_->state_size(); }
  int position_size() const { return model_->nq; }
  int velocity_size() const { return model_->nv; }
  const double* state() const { return y_; }
  void get_state(double* y) const;   // copies the state out (nothing when y is the state)
  void set_state(const double* y);   // copies y in (nothing when y is the state); caches dropped
  // From now on the state lives at y[0, state_size()) (copied there first); the model is
  // complete and const from here on.
  void bind_state(double* y);
  // Bullet's stepping: the multibody moved; its positions and rates become the state.
  void read_back_after_bullet_step();
  // Position [rad or m] and rate of the 1-dof joint of link, from the state; and both set.
  double joint_position(int link) const override;
  double joint_rate(int link) const override;
  void set_joint(int link, double q, double qd);
  void derivative(double t, const double* y, double* dy);
  // Whether derivative() runs tvsim's own articulated-body pass (articulated_body.h) where
  // it applies (a tree of revolute, prismatic and fixed joints without Cartesian loads or
  // effectors, no joint stuck or held) instead of Bullet's; on by default where it can.
  // Off: Bullet's pass everywhere (the reference the tests hold the own pass to).
  bool own_dynamics() const { return own_dynamics_; }
  void set_own_dynamics(bool on) { own_dynamics_ = on && aba_ != nullptr; }
  // Renormalise the quaternions of y in place (after an accepted step).
  void normalize(double* y) const;

  // Bullet's own stepping: loads and held commands for the step starting at time t.
  void add_loads_for_bullet_step(double t);
  // Bullet stepping: advance the effectors' states by explicit Euler with the rates of
  // the loads added at the start of the step.
  void euler_effector_states(double dt) { if (model_->ne > 0) euler_effector_states_now(dt); }
  // After a step of either kind, at the world's new time t: the effectors' after_step, then
  // their changes applied together with the momentum bookkeeping (apply_changes), then
  // their observe.
  void finish_step(double t, double dt) {
    // Without effectors nothing changes the masses: the caches only.
    if (building_ || !effectors_.empty()) { finish_step_now(t, dt); return; }
    invalidate_caches();
    mass_changed_ = false;
  }
  // Bullet's frame of link (-1 base) in the scene link frame: (com, principal axes).
  Pose bullet_frame_in_link(int link) const;

  // Accelerations of the current state with the held commands (6 base + dofs when
  // floating: base angular then linear, world axes; then joint accelerations), for tests.
  VecX accelerations(double t);
  // Joint accelerations of the actuated joints only.
  VecX joint_accelerations(double t);
  // Sets actuated joint positions and rates (others unchanged), for tests and resets.
  void set_joint_state(const VecX& q, const VecX& qd);
  void set_base_state(const Pose& world_T_base, const Vec3& v_origin_world, const Vec3& w_body);

  // ------------------------------------------------------------------ joint stops and friction
  // Limited 1-dof joints and 1-dof joints with Coulomb friction move in modes (free,
  // stuck, held at a stop) whose switches are events: under tvsim's integrators the world
  // locates them inside a step (engine/physics/joint_events.h) with the guards below and
  // hands them to joint_event. A constrained joint (stuck or held) keeps qd = 0 through a
  // constraint force inside derivative(); a free joint's Coulomb friction is -coulomb * dir
  // with its slip direction dir. The modes are run data; the joints are the model's.
  using Stop = PlantStop;
  const std::vector<Stop>& stops() const { return model_->stops; }
  const std::vector<PlantEventJoint>& event_joints() const { return model_->event_joints; }
  enum JointModeKind : int { kFree = 0, kStuck = 1, kAtLower = 2, kAtUpper = 3 };
  struct JointMode {
    int mode = kFree;
    int dir = 0;         // free with Coulomb friction: the slip's sign (+1, -1); 0: sgn(qd)
    double force = 0.0;  // constrained: the constraint's generalized force [N m or N] (along +qd)
  };
  const JointMode& joint_mode(int e) const { return joint_modes_[size_t(e)]; }
  // Per event joint, three guards: 3e the distance to the nearer stop (free, limited), 3e+1
  // dir * qd (free, slipping), 3e+2 the constraint force's distance to its bounds
  // (constrained); +inf where a guard does not apply. Each is >= 0 while the mode holds.
  int guard_count() const { return 3 * int(model_->event_joints.size()); }
  void guards(double t, const double* y, double* g);
  // At the start of a step at (t, y) (this plant's part): modes made consistent with the
  // step's loads (a joint at rest may stick or rest on its stop; a constrained joint whose
  // force would leave its bounds is released). True when a mode or y changed.
  bool settle_joint_modes(double t, double* y, double h);
  // At a located event (t, y): `fired` lists the guards that crossed zero. Impacts of every
  // joint at its stop are resolved together (joint_events.h), bouncing that would return
  // within h ends in a hold, and the modes are settled.
  void joint_event(double t, double* y, double h, const std::vector<int>& fired);
  // The impact map at (t, y) over the joints `contacts` (event joint indices, each at its
  // stop: side -1 lower, +1 upper, in `sides`): the generalized impulses along those joints,
  // none pulling, that stop every approach (plastic, e = 0) plus each one's restitution
  // share (Poisson's), never adding energy. Returns the change of kinetic energy [J].
  // `restitution` (per contact) replaces the joints' own; `at_stops` false leaves the
  // positions where they are (Bullet's stepping: joints that reach their stops within the step).
  double impact(double t, double* y, const std::vector<int>& contacts, const std::vector<int>& sides,
                const std::vector<double>* restitution = nullptr, bool at_stops = true);
  // Bullet's stepping, at the start of a step of dt: the joints that would reach their
  // stops within it (and those resting on them) take the impact map above, with each
  // joint's restitution where its approach is faster than the resting speed |a| dt; Bullet's
  // joint-limit rows are plastic and keep the joints from passing (joint_stops.h).
  void stop_impacts_for_bullet_step(double t, double dt);
  struct JointEventStats {
    bool stepped = false;             // the joints' events were handled (tvsim's integrators)
    long impacts = 0;                 // impacts (events where some joint approached a stop)
    long holds = 0, sticks = 0;       // joints that came to rest on a stop, that stuck
    double energy_lost = 0.0;         // kinetic energy the impacts took [J]
    double worst_gain = -1e300;       // largest change of kinetic energy at one impact [J] (<= 0)
  };
  const JointEventStats& joint_event_stats() const { return event_stats_; }
  // Bullet's stepping: a unilateral joint-limit constraint per stop in the dynamics world.
  void make_stop_constraints(std::vector<std::unique_ptr<btMultiBodyConstraint>>& out);

  // Bullet's stepping: the first coordinate (base or joint) whose rate sits at Bullet's
  // clamp (max_coordinate_velocity), described, or "" when none does.
  std::string velocity_at_clamp() const;
  // Some rate of the state sits at the clamp (velocity_at_clamp then says which).
  bool at_velocity_clamp() const {
    const PlantModel& pm = *model_;
    for (int k = pm.nq; k < pm.nq + pm.nv; ++k)
      if (std::abs(y_[k]) >= pm.clamp) return true;
    return false;
  }
  // Events and metrics of actuator limits (effort clipping, velocity limit), per step.
  void check_actuator_limits(double t, double dt) { if (model_->has_limits) check_actuator_limits_now(t, dt); }
  void finish(Metrics& metrics);

  void declare_channels(Channels& channels);
  std::string check_finite() const;
  bool finite() const;  // every number of the state is finite (check_finite without the words)
  // check_finite().empty(): without effectors the one pass of finite(), with them
  // check_finite's (every entry of the state, then the effectors' own checks).
  bool state_ok() const { return effectors_.empty() ? finite() : check_finite().empty(); }
  void link_poses(std::vector<struct LinkPose>& out) const;
  // The effectors' drawables (Effector::drawables), in the order they were added.
  void drawables(Drawables& out) const;
  std::vector<std::string> take_events() { return std::move(events_); }
  bool has_events() const { return !events_.empty(); }

  // Scene link frame of link (-1 base) in the world, at the current state.
  Pose link_pose(int link) const override;

  // base_pose(), composite() and angular_momentum() as references to what the plant
  // computed once for the current state (valid until the state or the masses change).
  const Pose& base_pose_ref() const;
  const MassProperties& composite_ref() const;
  const Vec3& angular_momentum_ref() const;

 private:
  void euler_effector_states_now(double dt);
  void finish_step_now(double t, double dt);
  void check_actuator_limits_now(double t, double dt);
  struct Kin;
  class Stage;
  // The model is complete: the effectors' references resolved and connected (connect),
  // then building_ is dropped, only the const model_ remains.
  void finalize_model();
  // The model while the plant is built (add_load, add_effector); throws once it is const.
  PlantModel& building(const char* what);
  void configure_link(int i);
  void configure_base();
  void update_kinematics(Kin& k) const;   // from the btMultiBody's current state
  const Kin& kin() const;                 // cached kinematics of the current state
  // To the btMultiBody, world axes; ex: the effectors' states of the stage.
  void apply_loads(double t, Kin* k, const double* ex);
  void sync_bullet() const;               // the multibody holds y_ (skipped when it does)
  MassProperties composite_of(const Kin& k) const;
  Mat3 composite_rate_kinematic(const Kin& k) const;
  void read_bullet_state(double* y) const;
  void write_bullet_state(const double* y);
  // Bullet's articulated-body accelerations acc (6 base + dofs, Bullet order) at the state
  // in the btMultiBody (computeAccelerations must have run at it) corrected for armature
  // and constrained joints: exact, through M^-1 columns from calcAccelerationDeltasMultiDof.
  void correct_accelerations(double* acc, bool with_holds);
  // Joint accelerations at (t, y) with the event joints in `release` free (friction off
  // while their qd is 0) and the other constrained joints held, into acc (nv joint rates
  // part: the joints' dofs); leaves the articulated inertias of y cached.
  void free_accelerations(double t, const double* y, const std::vector<int>& release, std::vector<double>& acc);
  // (M + A)^-1 restricted to the dofs of event joints `rows` (W), and its columns (6 + dofs x rows).
  void inverse_inertia_block(const std::vector<int>& rows, MatX& W, MatX& cols);
  // Resolves the constrained joints' modes by the acceleration complementarity problem.
  bool settle_constrained(double t, double* y);
  void count_constrained();
  // Column of (M + A)^-1 for joint dof d (Bullet order, 6 + dofs) into out.
  void effective_inverse_column(int dof, double* out);
  void prepare_armature();
  double joint_spring_potential() const;
  // The joints' generalized forces at (t, y) (held commands, springs, friction, joint-torque
  // loads), per joint dof: what apply_loads adds to Bullet's joint accumulators.
  void joint_forces(double t, const double* y, std::vector<double>& tau) const;
  void base_twist() const;   // fills derived_.base_v, base_w for the current state
  // One step's changes of every effector: exhaust evaluated at the state the step ended
  // in, then the mass properties, then (floating base) the velocities and base position set
  // so that the momentum and the centre of mass are those physics says.
  void apply_changes(const StepChanges& c, double dt);
  // Moves the base and changes its twist (joint rates kept) so that the plant has momentum m.
  void restore_momentum(const Momentum& m);
  // A mode link's momentum about its joint (StepChanges::Mode) of a part of it: mass [kg]
  // at `point` (scene link frame) with `inertia` about it (link axes), moving with the
  // link. Spherical joint: angular momentum about the pivot relative to the pivot [kg m^2/s,
  // world axes]; prismatic: (m qdot, 0, 0) [kg m/s].
  Vec3 mode_momentum(int link, double mass, const Vec3& point, const Mat3& inertia) const;
  Vec3 mode_momentum(int link) const;
  // Per unit mass, of mass at world point x moving with velocity v that joins the link.
  Vec3 mode_momentum_joining(int link, const Vec3& x, const Vec3& v) const;
  // Sets the mode link's joint rate (its parent's motion kept) so that mode_momentum(link) = h.
  void set_mode_momentum(int link, const Vec3& h);
  void energies() const;     // fills derived_.kinetic, potential, linear_momentum
  // The effectors' books at the current state: sum of their linear momentum and angular
  // momentum about the world origin; false when none carries any.
  bool effector_momentum(Vec3& linear, Vec3& angular) const;
  EffectorRun effector_run(size_t e);
  // A base torque or force command changed: the effectors' commanded().
  void commanded();
  // A link's mass with its parts (StepChanges::set_mass_part): the link's own plus each part's.
  MassProperties link_with_parts(size_t book) const;

  // ================================================================ the model
  // Static (plant_model.h). building_ is the only non-const way to it, held while the
  // plant is built and dropped by finalize_model (bind_state, finish_step):
  // from then on the compiler refuses every write to the model.
  std::shared_ptr<PlantModel> building_;
  std::shared_ptr<const PlantModel> model_;

  // ================================================================ the mass state
  // Every body's mass properties (mass_state.h), the only copy: written only by
  // set_link_mass_properties (at build, by tests, and by finish_step's apply_changes
  // with the effectors' StepChanges).
  PlantMasses masses_;

  // ================================================================ run data
  // Everything else that changes during a run.
  const StepClock* clock_ = nullptr;
  std::unique_ptr<btMultiBody> mb_;      // Bullet's copy of the model, mass state and state
  std::vector<double> own_y_;            // the state until a world binds it
  double* y_ = nullptr;                  // the state (own_y_ or the world's vector)
  Pose fixed_base_pose_;                 // fixed base: the scene base pose (not part of y)
  bool fixed_base_dirty_ = true;         // ... not yet written into the multibody
  VecX tau_cmd_;                          // held joint torques, per actuated joint (as commanded)
  VecX tau_applied_;                      // the same, clipped to the joints' effort limits (kept with limits only)
  const VecX& applied_torques() const { return model_->has_limits ? tau_applied_ : tau_cmd_; }
  std::vector<JointMode> joint_modes_;     // per event joint of the model
  int constrained_count_ = 0;              // event joints stuck or held
  JointEventStats event_stats_;
  bool clip_efforts_ = true;
  bool probing_ = false;                  // accelerations(): the free dynamics, no held stops, friction sgn(qd)
  bool bullet_pass_ = false;              // derivative() runs Bullet's pass (its cached inertias are needed next)
  std::unique_ptr<class ArticulatedBody> aba_;  // tvsim's own forward dynamics, where it applies
  bool own_dynamics_ = false;
  long mass_gen_ = 0, aba_mass_gen_ = -1;  // changes of the mass state; the one aba_ holds
  struct LimitStats {                     // per actuated joint
    double effort_time = 0.0, velocity_time = 0.0, peak_speed_ratio = 0.0;
    bool effort_reported = false, velocity_reported = false;
  };
  std::vector<LimitStats> limit_stats_;
  StepChanges changes_;                   // the effectors' changes of the current step
  ExhaustTotal exhaust_total_;
  bool mass_changed_ = false;
  Vec3 base_torque_cmd_ = Vec3::Zero();  // body axes, as commanded
  Vec3 base_torque_applied_ = Vec3::Zero();    // external, on the base (BaseTorque::external)
  Vec3 base_torque_delivered_ = Vec3::Zero();  // external and internal (BaseTorque::delivered)
  Vec3 base_force_cmd_ = Vec3::Zero();   // world
  std::vector<std::unique_ptr<Effector>> effectors_;
  std::vector<double> discrete_;         // the effectors' discrete states (model_->effector_discrete)
  std::vector<double> records_;          // the effectors' stage records (model_->effector_record)
  std::vector<Rng> rngs_;                // the effectors' random streams (PlantBuild::random_stream)
  std::uint64_t seed_ = 0;               // the scene's seed (random streams)
  // Links with mass parts: the link's own mass properties and each part's (link frame).
  struct PartBook { int link; MassProperties own; std::vector<MassProperties> parts; };
  std::vector<PartBook> part_books_;
  std::vector<double> reservoir_mass_;   // per reservoir: its mass at the last accepted step [kg]
  std::vector<std::string> events_;
  std::unique_ptr<Kin> stage_kin_;       // scratch for stages
  mutable std::unique_ptr<Kin> kin_;     // cache of the current state
  mutable bool kin_valid_ = false;
  // Quantities of the current state computed once per state (log channels read them per
  // component): valid while their generation equals kin_gen_, which counts the updates
  // of kin_ (every change of the state or of the mass properties invalidates kin_).
  mutable long kin_gen_ = 0;
  struct Derived {
    long composite_gen = -1, momentum_gen = -1, energy_gen = -1, base_pose_gen = -1, base_twist_gen = -1;
    Pose base_pose;
    Vec3 base_v = Vec3::Zero(), base_w = Vec3::Zero();  // scene base origin [m/s] world, [rad/s] body
    MassProperties composite;
    Vec3 angular_momentum = Vec3::Zero();
    double kinetic = 0.0, potential = 0.0;
    Vec3 linear_momentum = Vec3::Zero();
  };
  mutable Derived derived_;
  mutable std::vector<double> check_y_;  // scratch of add_loads_for_bullet_step
  // The positions and rates last written into the multibody, while nothing else changed it.
  std::vector<double> written_;
  bool mb_holds_written_ = false;
  bool mb_holds_y_ = false;               // ... and what it holds is the state y_ as it is
  // Counts the changes of y_ (caches of quantities computed from y_ directly).
  long state_gen_ = 0;
  // y_ changed: caches and the multibody's copy are stale; or only the caches (a change
  // of the effector states, which the multibody does not hold).
  void invalidate() { kin_valid_ = false; mb_holds_y_ = false; ++state_gen_; }
  void invalidate_caches() { kin_valid_ = false; ++state_gen_; }
  Mat3 inertia_rate_effectors_ = Mat3::Zero();
  // Scratch buffers of Bullet's forward dynamics (kept to avoid allocation per stage).
  struct Scratch;
  std::unique_ptr<Scratch> scratch_;
};

}  // namespace tvsim
