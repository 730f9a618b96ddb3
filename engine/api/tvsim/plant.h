// The one interface a controller sees. BulletPlant and the analytic plants implement it;
// a controller never includes a Bullet header, so the same controller object runs on both.
//
// Units, frames and sizes (n = dof()):
//   q, qd          n      actuated joint coordinates [rad or m] and rates [rad/s or m/s],
//                         in tree order (the order of joint_names())
//   base_pose()           world_T_base: p [m] in world axes, q = world_R_base (w, x, y, z)
//   base_linear_velocity()  3  the base origin's velocity [m/s], world axes
//   base_angular_velocity() 3  w_B, the base's angular velocity in the world, base (body) axes [rad/s]
//   set_joint_torques(tau)  n  [N m, or N for prismatic joints], one per actuated joint
//   set_base_torque(t)    3  [N m] body axes;  set_base_force(f)  3  [N] world axes, at the base origin
//   composite()           mass [kg]; com [m] world; inertia [kg m^2] 3x3 symmetric, about the
//                         system's centre of mass, base axes
//   composite_inertia_rate()  3x3 [kg m^2/s], the time derivative of composite().inertia
//   angular_momentum()    3  [kg m^2/s] about the centre of mass, world axes
//
// When: a controller may read the plant in init() (the state at t = 0) and in update();
// commands written in update() hold (zero-order hold) until its next update, over every
// physics step in between; commands are not accumulated (the last call wins). A plant
// throws std::invalid_argument from set_joint_torques() when tau has the wrong size.
// Reads are cheap (no allocation beyond the returned vectors) and have no side effects.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "tvsim/export.h"
#include "tvsim/types.h"

namespace tvsim {

class TVSIM_API Plant {
 public:
  virtual ~Plant() = default;

  virtual const std::string& name() const = 0;  // the body's name in the scene
  virtual double time() const = 0;              // [s]

  // Actuated joint coordinates (revolute and prismatic joints, in tree order). Spherical
  // joints, slosh modes and joints with actuated="false" are not part of q.
  virtual int dof() const = 0;
  virtual VecX q() const = 0;   // n; as the joint sensors report it (an encoder quantises it)
  virtual VecX qd() const = 0;  // n
  // The same into out (resized to n): no allocation once out has its size, for
  // controllers that run at every step.
  virtual void read_q(VecX& out) const { out = q(); }
  virtual void read_qd(VecX& out) const { out = qd(); }
  virtual std::vector<std::string> joint_names() const = 0;  // n

  virtual bool floating_base() const = 0;
  virtual Pose base_pose() const = 0;
  virtual Vec3 base_linear_velocity() const = 0;   // world frame [m/s]
  virtual Vec3 base_angular_velocity() const = 0;  // body frame [rad/s]

  // Commands, held (zero-order hold) until the next call. Torques on joints [N m or N],
  // body torque [N m] in body axes (routed through the plant's attitude actuator, which
  // may saturate or quantise it), force [N] on the base in world axes. Plants without a
  // floating base ignore the base commands.
  virtual void set_joint_torques(const VecX& tau) = 0;
  virtual void set_base_torque(const Vec3& torque_body) { (void)torque_body; }
  virtual void set_base_force(const Vec3& force_world) { (void)force_world; }
  // The torque the actuators actually deliver after limits [N m], body axes (what a log should show).
  virtual Vec3 applied_base_torque() const { return Vec3::Zero(); }

  // Composite mass properties of the whole system: mass [kg], centre of mass (world),
  // inertia about the centre of mass in base body axes [kg m^2], its time derivative
  // [kg m^2/s], and the total angular momentum about the centre of mass in world axes
  // [kg m^2/s]. An analytic plant knows only what its model has (the single link: the
  // inertia about its axis, as element (2, 2)).
  virtual MassProperties composite() const = 0;
  virtual Mat3 composite_inertia_rate() const { return Mat3::Zero(); }
  virtual Vec3 angular_momentum() const = 0;

  // Named ground-truth quantities for oracles, tests and logs, e.g. "I", "M", "bias",
  // "link1.I", "H1", "sensor.star.q". Returns false when the plant does not know the key
  // (value is then unchanged). Matrices are flattened: "M" column-major (n x n), the 3x3
  // inertias ("H", "H1", "H1dot") row-major. docs/plugins.md lists every key each
  // built-in plant provides, with its size and unit.
  virtual bool truth(std::string_view key, VecX& value) const {
    (void)key; (void)value;
    return false;
  }
};

}  // namespace tvsim
