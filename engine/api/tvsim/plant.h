// The one interface a controller sees. BulletPlant and the analytic plants implement it;
// a controller never includes a Bullet header, so the same controller object runs on both.
//
// Conventions: SI units; joint coordinates q [rad or m], rates qd [rad/s or m/s];
// base pose world_T_base (position [m], quaternion w,x,y,z); base linear velocity in
// the world frame [m/s]; base angular velocity w_B in BODY axes [rad/s].
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "tvsim/types.h"

namespace tvsim {

class Plant {
 public:
  virtual ~Plant() = default;

  virtual const std::string& name() const = 0;
  virtual double time() const = 0;  // [s]

  // Actuated joint coordinates (revolute and prismatic joints, in tree order). Spherical
  // joints and slosh modes that are not actuated are not part of q.
  virtual int dof() const = 0;
  virtual VecX q() const = 0;
  virtual VecX qd() const = 0;
  virtual std::vector<std::string> joint_names() const = 0;

  virtual bool floating_base() const = 0;
  virtual Pose base_pose() const = 0;
  virtual Vec3 base_linear_velocity() const = 0;   // world frame [m/s]
  virtual Vec3 base_angular_velocity() const = 0;  // body frame [rad/s]

  // Commands, held (zero-order hold) until the next call. Torques on joints [N m or N],
  // body torque [N m] in body axes (routed through the plant's attitude actuator, which
  // may saturate or quantise it), force [N] on the base in world axes.
  virtual void set_joint_torques(const VecX& tau) = 0;
  virtual void set_base_torque(const Vec3& torque_body) { (void)torque_body; }
  virtual void set_base_force(const Vec3& force_world) { (void)force_world; }
  // The torque the actuators actually deliver after limits (what a log should show).
  virtual Vec3 applied_base_torque() const { return Vec3::Zero(); }

  // Composite mass properties of the whole system: mass [kg], centre of mass (world),
  // inertia about the centre of mass in base body axes [kg m^2], its time derivative
  // [kg m^2/s], and the total angular momentum about the centre of mass in world axes
  // [kg m^2/s].
  virtual MassProperties composite() const = 0;
  virtual Mat3 composite_inertia_rate() const { return Mat3::Zero(); }
  virtual Vec3 angular_momentum() const = 0;

  // Named ground-truth quantities for oracles and logs (e.g. "link1.I", "link1.d",
  // "H1"). Returns false when the plant does not know the key.
  virtual bool truth(std::string_view key, VecX& value) const {
    (void)key; (void)value;
    return false;
  }
};

}  // namespace tvsim
