// BulletPlant, the state: the plant's state vector (the only owner of its dynamic state),
// binding it to the world's vector, writing it into Bullet's multibody only where Bullet
// evaluates something and reading it back after Bullet's own step; the accessors.
#include "engine/physics/bullet_plant_internal.h"

namespace tvsim {

// ------------------------------------------------------------------ state
void BulletPlant::read_bullet_state(double* y) const {
  const PlantModel& pm = *model_;
  const bool floating = pm.floating;
  if (floating) {
    const btVector3& p = mb_->getBasePos();
    const btQuaternion& qwb = mb_->getWorldToBaseRot();  // world -> base: conjugate of world_R_base
    y[0] = p.x(); y[1] = p.y(); y[2] = p.z();
    y[3] = qwb.w(); y[4] = -qwb.x(); y[5] = -qwb.y(); y[6] = -qwb.z();
  }
  // Bullet's velocity vector: base angular, base linear (world), then the joints' rates
  // in dof order, which is the order of the joint rates in y.
  const btScalar* v = mb_->getVelocityVector();
  const int v0 = pm.nq;
  if (floating)
    for (int k = 0; k < 3; ++k) { y[v0 + k] = v[3 + k]; y[v0 + 3 + k] = v[k]; }
  std::copy(v + 6, v + 6 + mb_->getNumDofs(), y + pm.joint_rate_offset());
  for (size_t i = 0; i < pm.links.size(); ++i) {
    const PlantLink& L = pm.links[i];
    const btScalar* q = mb_->getLink(int(i)).m_jointPos;
    if (L.nqv == 1) y[L.qi] = q[0];
    else if (L.nqv == 4) { y[L.qi] = q[3]; y[L.qi + 1] = q[0]; y[L.qi + 2] = q[1]; y[L.qi + 3] = q[2]; }
  }
}

void BulletPlant::write_bullet_state(const double* y) {
  // The multibody already holds y (the first stage of a step, probes at the current
  // state): setting the joints again would only redo the link caches (sin, cos).
  const PlantModel& pm = *model_;
  const int nq = pm.nq;
  const size_t bytes = size_t(nq + pm.nv) * sizeof(double);
  // (memcmp and memcpy only with bytes > 0: a body without state has no buffer, a null data()).
  if (mb_holds_written_ && (bytes == 0 || std::memcmp(y, written_.data(), bytes) == 0)) {
    if (y == y_) mb_holds_y_ = true;
    return;
  }
  if (!pm.floating) {
    if (fixed_base_dirty_) {  // the scene pose or the base's (com, P) changed
      const Mat3 Rs = fixed_base_pose_.q.toRotationMatrix();
      mb_->setBasePos(to_bt(Vec3(fixed_base_pose_.p + Rs * masses_.com[0])));
      mb_->setWorldToBaseRot(to_bt(Quat(Mat3(Rs * masses_.axes[0])).conjugate()));
      fixed_base_dirty_ = false;
    }
  } else {
    mb_->setBasePos(btVector3(y[0], y[1], y[2]));
    const double n = std::sqrt(y[3] * y[3] + y[4] * y[4] + y[5] * y[5] + y[6] * y[6]);
    mb_->setWorldToBaseRot(btQuaternion(-y[4] / n, -y[5] / n, -y[6] / n, y[3] / n));
    mb_->setBaseVel(btVector3(y[nq], y[nq + 1], y[nq + 2]));
    mb_->setBaseOmega(btVector3(y[nq + 3], y[nq + 4], y[nq + 5]));
  }
  const int vj = pm.joint_rate_offset();
  for (size_t i = 0; i < pm.links.size(); ++i) {
    const PlantLink& L = pm.links[i];
    if (L.nqv == 1) {
      mb_->setJointPosMultiDof(int(i), y + L.qi);
    } else if (L.nqv == 4) {
      const double* q = y + L.qi;
      const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      const double xyzw[4] = {q[1] / n, q[2] / n, q[3] / n, q[0] / n};
      mb_->setJointPosMultiDof(int(i), xyzw);
    }
    if (L.ndof > 0) mb_->setJointVelMultiDof(int(i), y + vj + L.vi);
  }
  if (bytes > 0) std::memcpy(written_.data(), y, bytes);
  mb_holds_written_ = true;
  mb_holds_y_ = y == y_;
}

// Between steps the state changes only through the plant (each change drops mb_holds_y_)
// or through the world's integrators (which end with set_state): the flag is enough here.
// derivative() compares the values, since integrators move y_ in place during a step.
void BulletPlant::sync_bullet() const {
  if (!mb_holds_y_) const_cast<BulletPlant&>(*this).write_bullet_state(y_);
}

void BulletPlant::get_state(double* y) const {
  if (y != y_) std::copy(y_, y_ + state_size(), y);
}

void BulletPlant::set_state(const double* y) {
  if (y != y_) std::copy(y, y + state_size(), y_);
  invalidate();  // a new state
}

void BulletPlant::bind_state(double* y) {
  finalize_model();
  const PlantModel& pm = *model_;
  bool joint_loads_only = effectors_.empty();
  for (const Load& ld : pm.loads) joint_loads_only &= ld.kind == LoadSpec::Kind::JointTorque;
  if (joint_loads_only && ArticulatedBody::supports(pm)) {
    aba_ = std::make_unique<ArticulatedBody>(pm);
    own_dynamics_ = true;
  }
  std::copy(y_, y_ + state_size(), y);
  y_ = y;
  invalidate();
}

void BulletPlant::read_back_after_bullet_step() {
  read_bullet_state(y_);
  // The multibody holds y_ (sync_bullet skips it); written_ is not kept up to date, so a
  // derivative at another vector writes in full.
  mb_holds_written_ = false;
  invalidate_caches();
  mb_holds_y_ = true;
}

double BulletPlant::joint_position(int link) const { return y_[model_->links.at(size_t(link)).qi]; }

double BulletPlant::joint_rate(int link) const {
  return y_[model_->joint_rate_offset() + model_->links.at(size_t(link)).vi];
}

void BulletPlant::set_joint(int link, double q, double qd) {
  const PlantLink& L = model_->links.at(size_t(link));
  if (L.nqv != 1) throw std::logic_error("BulletPlant::set_joint: link '" + L.name + "' has no 1-dof joint");
  y_[L.qi] = q;
  y_[model_->joint_rate_offset() + L.vi] = qd;
  invalidate();
}

void BulletPlant::normalize(double* y) const {
  auto norm4 = [](double* q) {
    const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (int k = 0; k < 4; ++k) q[k] /= n;
  };
  if (model_->floating) norm4(y + 3);
  for (const PlantLink& L : model_->links) if (L.nqv == 4) norm4(y + L.qi);
}

// ------------------------------------------------------------------ kinematics
void BulletPlant::update_kinematics(Kin& k) const {
  const btQuaternion& qwb = mb_->getWorldToBaseRot();
  k.R[0] = from_bt(qwb).conjugate().toRotationMatrix();
  k.p[0] = from_bt(mb_->getBasePos());
  k.v[0] = from_bt(mb_->getBaseVel());
  k.w[0] = from_bt(mb_->getBaseOmega());
  const std::vector<PlantLink>& links = model_->links;
  for (size_t i = 0; i < links.size(); ++i) {
    const btMultibodyLink& bl = mb_->getLink(int(i));
    const size_t b = i + 1, pb = size_t(links[i].parent + 1);
    const Mat3 C = from_bt(bl.m_cachedRotParentToThis).toRotationMatrix();  // this_R_parent
    k.R[b] = k.R[pb] * C.transpose();
    k.p[b] = k.p[pb] + k.R[b] * from_bt(bl.m_cachedRVector);
    Vec3 top = Vec3::Zero(), bottom = Vec3::Zero();
    const btScalar* qd = mb_->getJointVelMultiDof(int(i));
    for (int d = 0; d < bl.m_dofCount; ++d) {
      top += from_bt(bl.getAxisTop(d)) * qd[d];
      bottom += from_bt(bl.getAxisBottom(d)) * qd[d];
    }
    k.w[b] = k.w[pb] + k.R[b] * top;
    k.v[b] = k.v[pb] + k.w[pb].cross(k.p[b] - k.p[pb]) + k.R[b] * bottom;
  }
}

const BulletPlant::Kin& BulletPlant::kin() const {
  if (!kin_valid_) { sync_bullet(); update_kinematics(*kin_); kin_valid_ = true; ++kin_gen_; }
  return *kin_;
}

Pose BulletPlant::link_pose(int link) const {
  const Kin& k = kin();
  Stage s(const_cast<BulletPlant&>(*this), k, time());
  return s.link_pose(link);
}

void BulletPlant::set_joint_state(const VecX& q, const VecX& qd) {
  const PlantModel& pm = *model_;
  for (int j = 0; j < dof() && j < q.size(); ++j) y_[pm.actuated_q[size_t(j)]] = q[j];
  for (int j = 0; j < dof() && j < qd.size(); ++j) y_[pm.actuated_qd[size_t(j)]] = qd[j];
  invalidate();
}

void BulletPlant::set_base_state(const Pose& X, const Vec3& v_origin, const Vec3& w_body) {
  const Mat3 Rs = X.q.normalized().toRotationMatrix();
  const Vec3 wW = Rs * w_body;
  if (model_->floating) {
    const int nq = model_->nq;
    const Vec3 p = X.p + Rs * masses_.com[0];
    const Quat Q(Mat3(Rs * masses_.axes[0]));
    const Vec3 v = v_origin + wW.cross(Rs * masses_.com[0]);
    y_[0] = p.x(); y_[1] = p.y(); y_[2] = p.z();
    y_[3] = Q.w(); y_[4] = Q.x(); y_[5] = Q.y(); y_[6] = Q.z();
    for (int k = 0; k < 3; ++k) { y_[nq + k] = v[k]; y_[nq + 3 + k] = wW[k]; }
  } else {
    fixed_base_pose_ = {X.p, X.q.normalized()};
    fixed_base_dirty_ = true;
    mb_holds_written_ = mb_holds_y_ = false;  // the base pose is not part of y
  }
  invalidate();
}

// ------------------------------------------------------------------ Plant
VecX BulletPlant::q() const {
  VecX out;
  read_q(out);
  return out;
}

VecX BulletPlant::qd() const {
  VecX out;
  read_qd(out);
  return out;
}

void BulletPlant::read_q(VecX& out) const {
  const std::vector<int>& at = model_->actuated_q;
  const int n = int(at.size());
  out.resize(n);
  for (int j = 0; j < n; ++j) out[j] = y_[at[size_t(j)]];
  for (const auto& e : effectors_) if (e->map_joint_positions(out)) break;  // encoders
}

void BulletPlant::read_qd(VecX& out) const {
  const std::vector<int>& at = model_->actuated_qd;
  const int n = int(at.size());
  out.resize(n);
  for (int j = 0; j < n; ++j) out[j] = y_[at[size_t(j)]];
}

std::vector<std::string> BulletPlant::joint_names() const {
  std::vector<std::string> out;
  for (int i : model_->actuated) out.push_back(model_->links[size_t(i)].joint);
  return out;
}

Pose BulletPlant::base_pose() const { return base_pose_ref(); }

const Pose& BulletPlant::base_pose_ref() const {
  const bool floating = model_->floating;
  if (floating && derived_.base_pose_gen == state_gen_) return derived_.base_pose;
  if (floating) {
    // From the state: world_R_B from its quaternion (as the multibody holds it), then the
    // scene frame L = B (com, P)^-1.
    const double n = std::sqrt(y_[3] * y_[3] + y_[4] * y_[4] + y_[5] * y_[5] + y_[6] * y_[6]);
    const Mat3 RL = Quat(y_[3] / n, y_[4] / n, y_[5] / n, y_[6] / n).toRotationMatrix() * masses_.axes[0].transpose();
    derived_.base_pose = {Vec3(Vec3(y_[0], y_[1], y_[2]) - RL * masses_.com[0]), Quat(RL).normalized()};
    derived_.base_pose_gen = state_gen_;
    return derived_.base_pose;
  }
  kin();
  if (derived_.base_pose_gen != kin_gen_) { derived_.base_pose = link_pose(-1); derived_.base_pose_gen = kin_gen_; }
  return derived_.base_pose;
}

Vec3 BulletPlant::base_linear_velocity() const {
  base_twist();
  return derived_.base_v;
}

Vec3 BulletPlant::base_angular_velocity() const {
  base_twist();
  return derived_.base_w;
}

// Base origin velocity (world) and angular velocity (body axes), once per state.
void BulletPlant::base_twist() const {
  const bool floating = model_->floating;
  const Mat3& P = masses_.axes[0];
  const Vec3& com = masses_.com[0];
  if (floating && derived_.base_twist_gen == state_gen_) return;
  if (floating) {  // from the state: COM velocity and angular velocity (world)
    const int nq = model_->nq;
    const double n = std::sqrt(y_[3] * y_[3] + y_[4] * y_[4] + y_[5] * y_[5] + y_[6] * y_[6]);
    const Mat3 R = Quat(y_[3] / n, y_[4] / n, y_[5] / n, y_[6] / n).toRotationMatrix();
    const Vec3 v(y_[nq], y_[nq + 1], y_[nq + 2]), w(y_[nq + 3], y_[nq + 4], y_[nq + 5]);
    derived_.base_v = v - w.cross(R * (P.transpose() * com));
    derived_.base_w = P * (R.transpose() * w);
    derived_.base_twist_gen = state_gen_;
    return;
  }
  const Kin& k = kin();
  if (derived_.base_twist_gen == kin_gen_) return;
  const Mat3 Rs = k.R[0] * P.transpose();
  derived_.base_v = k.v[0] - k.w[0].cross(Rs * com);
  derived_.base_w = P * (k.R[0].transpose() * k.w[0]);
  derived_.base_twist_gen = kin_gen_;
}

void BulletPlant::set_joint_torques(const VecX& tau) {
  if (tau.size() != tau_cmd_.size())
    throw RunError("body '" + name() + "': set_joint_torques got " + std::to_string(tau.size()) +
                   " torques, the plant has " + std::to_string(tau_cmd_.size()) + " actuated joints");
  tau_cmd_ = tau;
  const PlantModel& pm = *model_;
  if (!pm.has_limits) return;  // as commanded (applied_torques())
  tau_applied_ = tau;
  for (size_t j = 0; j < pm.actuated.size(); ++j) {
    const double lim = pm.links[size_t(pm.actuated[j])].effort_limit;
    const Eigen::Index k = Eigen::Index(j);
    if (lim > 0.0) tau_applied_[k] = std::clamp(tau[k], -lim, lim);
  }
}

void BulletPlant::set_base_torque(const Vec3& torque_body) {
  base_torque_cmd_ = torque_body;
  base_torque_applied_ = base_torque_delivered_ = torque_body;
  // Through the attitude actuators in scene order (BaseTorque); without any the command is
  // applied as it is.
  BaseTorque bt;
  bt.remaining = torque_body;
  bool actuated = false;
  for (size_t e = 0; e < effectors_.size(); ++e) {
    EffectorRun run = effector_run(e);
    actuated = effectors_[e]->map_base_torque(bt, run) || actuated;
  }
  if (actuated) {
    base_torque_applied_ = bt.any_external ? bt.external : Vec3::Zero();
    base_torque_delivered_ = bt.any_delivered ? bt.delivered : Vec3::Zero();
  }
  commanded();
}

void BulletPlant::set_base_force(const Vec3& force_world) {
  base_force_cmd_ = force_world;
  commanded();
}

void BulletPlant::commanded() {
  for (size_t e = 0; e < effectors_.size(); ++e) {
    EffectorRun run = effector_run(e);
    effectors_[e]->commanded(time(), run);
  }
}

Vec3 BulletPlant::applied_base_torque() const { return base_torque_delivered_; }

Vec3 BulletPlant::link_point_velocity(int link, const Vec3& point) const {
  const Kin& k = kin();
  Stage s(const_cast<BulletPlant&>(*this), k, time());
  return s.link_point_velocity(link, point);
}

Vec3 BulletPlant::link_angular_velocity(int link) const { return kin().w.at(size_t(link + 1)); }

}  // namespace tvsim
