// BulletPlant's private parts shared by its source files (bullet_plant*.cc): the
// kinematics cache, scratch buffers of Bullet's forward dynamics and the StageState face
// effectors see at a stage. Not for use outside the plant. (The model's link data is
// PlantLink, plant_model.h; the links' mass properties are PlantMasses, mass_state.h.)
#pragma once

#include "engine/physics/bullet_plant.h"

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyLink.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

#include "tvsim/error.h"
#include "engine/physics/articulated_body.h"
#include "engine/physics/bt_convert.h"
#include "engine/physics/joint_stops.h"
#include "engine/physics/joint_space.h"
#include "engine/physics/mass_properties.h"
#include "engine/core/world.h"

namespace tvsim {

// Kinematics of every Bullet frame (index 0 = base, i + 1 = link i): COM position and
// velocity, attitude and angular velocity, all world.
struct BulletPlant::Kin : TreeKinematics {};

struct BulletPlant::Scratch {
  btAlignedObjectArray<btScalar> r;
  btAlignedObjectArray<btVector3> v;
  btAlignedObjectArray<btMatrix3x3> m;
  std::vector<double> effector_dx;
  // M^-1 columns (calcAccelerationDeltasMultiDof) for armature and held stops.
  btAlignedObjectArray<btScalar> r2;
  btAlignedObjectArray<btVector3> v2;
  std::vector<double> unit, col, dy;
  MatX Ga, B, S;       // N x r (M^-1 at the armature dofs), N x h, h x h
  VecX z, lambda;
  Eigen::LLT<MatX> K;  // diag(1/armature) + U^T M^-1 U
  std::vector<int> held_dofs, held_stops;
  std::vector<double> tau, acc;  // tvsim's own pass: joint forces, accelerations (6 + dofs)
  std::vector<unsigned char> locked;  // ... constrained joints (per dof)
  std::vector<double> force;          // ... their constraint forces (per dof)
};

namespace plant_detail {

// TimeFunction evaluated into out[0..n) without allocating.
inline void eval_into(const TimeFunction& f, double t, double* out, int n) {
  switch (f.kind) {
    case TimeFunction::Kind::Constant:
      for (int k = 0; k < n; ++k) out[k] = f.offset[k];
      return;
    case TimeFunction::Kind::Sine: {
      const double s = std::sin(2.0 * M_PI * f.frequency * t + f.phase);
      for (int k = 0; k < n; ++k)
        out[k] = (f.offset.size() ? f.offset[k] : 0.0) + (f.amplitude.size() ? f.amplitude[k] : 0.0) * s;
      return;
    }
    case TimeFunction::Kind::Table: {
      if (t <= f.times.front()) { for (int k = 0; k < n; ++k) out[k] = f.values.front()[k]; return; }
      if (t >= f.times.back()) { for (int k = 0; k < n; ++k) out[k] = f.values.back()[k]; return; }
      auto it = std::upper_bound(f.times.begin(), f.times.end(), t);
      const size_t i = size_t(it - f.times.begin());
      const double a = (t - f.times[i - 1]) / (f.times[i] - f.times[i - 1]);
      for (int k = 0; k < n; ++k) out[k] = (1.0 - a) * f.values[i - 1][k] + a * f.values[i][k];
      return;
    }
  }
}

inline Mat3 skew(const Vec3& a) {
  Mat3 m;
  m << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return m;
}

}  // namespace plant_detail

using plant_detail::eval_into;
using plant_detail::skew;

// ------------------------------------------------------------------ the stage face
class BulletPlant::Stage final : public StageState {
 public:
  Stage(BulletPlant& p, const Kin& k, double t) : p_(p), k_(k), t_(t) {}
  double time() const override { return t_; }
  Pose link_pose(int link) const override {
    const size_t b = size_t(link + 1);
    const Mat3 RL = k_.R[b] * p_.masses_.axes[b].transpose();
    Pose out;
    out.q = Quat(RL).normalized();
    out.p = k_.p[b] - RL * p_.masses_.com[b];
    return out;
  }
  Vec3 link_point_velocity(int link, const Vec3& point) const override {
    const size_t b = size_t(link + 1);
    const Mat3 RL = k_.R[b] * p_.masses_.axes[b].transpose();
    return k_.v[b] + k_.w[b].cross(RL * (point - p_.masses_.com[b]));
  }
  Vec3 link_angular_velocity(int link) const override { return k_.w[size_t(link + 1)]; }
  double joint_position(int link) const override { return p_.mb_->getJointPosMultiDof(link)[0]; }
  double joint_rate(int link) const override { return p_.mb_->getJointVelMultiDof(link)[0]; }
  void add_force(int link, const Vec3& f, const Vec3& point) override {
    const Vec3 tq = (point - k_.p[size_t(link + 1)]).cross(f);
    if (link < 0) { p_.mb_->addBaseForce(to_bt(f)); p_.mb_->addBaseTorque(to_bt(tq)); }
    else { p_.mb_->addLinkForce(link, to_bt(f)); p_.mb_->addLinkTorque(link, to_bt(tq)); }
  }
  void add_torque(int link, const Vec3& tq) override {
    if (link < 0) p_.mb_->addBaseTorque(to_bt(tq));
    else p_.mb_->addLinkTorque(link, to_bt(tq));
  }
  void add_joint_torque(int link, double tau) override { p_.mb_->addJointTorque(link, tau); }
  double reservoir_mass(int r) const override {
    const PlantModel& pm = *p_.model_;
    return ex_[pm.reservoirs[size_t(pm.reservoir_refs[size_t(r)].index)].mass];
  }
  void flow(int f, double mdot) override {
    const PlantModel& pm = *p_.model_;
    const PlantModel::Flow& fl = pm.flows[size_t(f)];
    double* dx = p_.scratch_->effector_dx.data();
    const PlantModel::Reservoir& a = pm.reservoirs[size_t(pm.reservoir_refs[size_t(fl.from)].index)];
    if (fl.to < 0) {  // a burn: the mass leaves the reservoir and is counted as burnt
      dx[a.mass] -= mdot;
      dx[a.burnt] += mdot;
      return;
    }
    const PlantModel::Reservoir& b = pm.reservoirs[size_t(pm.reservoir_refs[size_t(fl.to)].index)];
    dx[a.mass] += -mdot;
    dx[b.mass] += mdot;
  }
  const double* ex_ = nullptr;  // the effector states of the stage

 private:
  BulletPlant& p_;
  const Kin& k_;
  double t_;
};

}  // namespace tvsim
