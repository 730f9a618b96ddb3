// BulletPlant, the ODE: loads at a stage, Bullet's forward dynamics as the derivative of
// the state vector, Bullet's own stepping, armature and held joint stops.
#include "engine/physics/bullet_plant_internal.h"

namespace tvsim {

// ------------------------------------------------------------------ loads and dynamics
void BulletPlant::apply_loads(double t, Kin* k, const double* ex) {
  const PlantModel& pm = *model_;
  btMultiBody& mb = *mb_;
  mb.clearForcesAndTorques();
  const VecX& tau = joint_torques();
  // Joint forces go straight into the links' accumulators (what addJointTorque does, inline).
  for (size_t j = 0; j < pm.actuated.size(); ++j) mb.getLink(pm.actuated[j]).m_jointTorque[0] += tau[Eigen::Index(j)];
  if (pm.has_springs)
    for (size_t i = 0; i < pm.links.size(); ++i) {
      const PlantLink& L = pm.links[i];
      if (L.stiffness > 0.0) mb.addJointTorque(int(i), -L.stiffness * (mb.getJointPos(int(i)) - L.spring_ref));
    }
  const btScalar* rates = mb.getVelocityVector() + 6;  // the joints' rates in dof order
  for (const int i : pm.friction_links) {
    const PlantLink& L = pm.links[size_t(i)];
    const btScalar* qd = rates + L.vi;
    if (L.ndof == 1) {
      // Coulomb friction: the slip's direction while free (the mode's, sgn(qd) while
      // probing or without one); a constrained joint's is part of its constraint force.
      double dir = sgn(qd[0]);
      const int e = pm.event_joint_of_link[size_t(i)];
      if (e >= 0 && !probing_) {
        const JointMode& jm = joint_modes_[size_t(e)];
        dir = jm.mode != kFree ? 0.0 : jm.dir != 0 ? double(jm.dir) : dir;
      }
      mb.getLink(i).m_jointTorque[0] += -L.viscous * qd[0] - L.coulomb * dir;
    } else {
      const double wn = std::sqrt(qd[0] * qd[0] + qd[1] * qd[1] + qd[2] * qd[2]);
      for (int d = 0; d < 3; ++d)
        mb.addJointTorqueMultiDof(i, d, -L.viscous * qd[d] - (wn > 0 ? L.coulomb * qd[d] / wn : 0.0));
    }
  }
  if (pm.floating && !base_torque_applied_.isZero(0.0)) {
    const Mat3 Rs = from_bt(mb.getWorldToBaseRot()).conjugate().toRotationMatrix() * masses_.axes[0].transpose();
    mb.addBaseTorque(to_bt(Vec3(Rs * base_torque_applied_)));
  }
  if (pm.floating && !base_force_cmd_.isZero(0.0)) mb.addBaseForce(to_bt(base_force_cmd_));
  // Joint torques need no kinematics: the stage's kinematics are computed only for
  // loads in Cartesian space and for effectors.
  bool cartesian = !effectors_.empty();
  for (const Load& ld : pm.loads) {
    if (ld.kind != LoadSpec::Kind::JointTorque) { cartesian = true; continue; }
    double f = 0.0;
    eval_into(ld.f, t, &f, 1);
    mb.addJointTorque(ld.link, f);
  }
  if (cartesian) {
    if (k == nullptr) { update_kinematics(*stage_kin_); k = stage_kin_.get(); }
    Stage s(*this, *k, t);
    for (const Load& ld : pm.loads) {
      if (ld.kind == LoadSpec::Kind::JointTorque) continue;
      double f[3] = {0, 0, 0};
      eval_into(ld.f, t, f, 3);
      Vec3 F(f[0], f[1], f[2]);
      if (ld.frame == LoadSpec::Frame::Body) F = s.link_pose(ld.link).q * F;
      if (ld.kind == LoadSpec::Kind::Torque) s.add_torque(ld.link, F);
      else s.add_force(ld.link, F, s.link_pose(ld.link).apply(ld.point));
    }
    // The reservoirs' mass states take the sum of the flows declared at this stage.
    for (const PlantModel::Reservoir& r : pm.reservoirs) scratch_->effector_dx[size_t(r.mass)] = scratch_->effector_dx[size_t(r.burnt)] = 0.0;
    s.ex_ = ex;
    for (size_t e = 0; e < effectors_.size(); ++e) {
      s.x = ex + pm.effector_offset[e];
      s.dx = scratch_->effector_dx.data() + pm.effector_offset[e];
      s.d = discrete_.data() + pm.effector_discrete[e];
      s.r = records_.data() + pm.effector_record[e];
      effectors_[e]->apply(s);
    }
  }
}

void BulletPlant::joint_forces(double t, const double* y, std::vector<double>& tau) const {
  const PlantModel& pm = *model_;
  tau.assign(size_t(mb_->getNumDofs()), 0.0);
  const VecX& cmd = joint_torques();
  for (size_t j = 0; j < pm.actuated.size(); ++j) tau[size_t(pm.links[size_t(pm.actuated[j])].vi)] += cmd[Eigen::Index(j)];
  if (pm.has_springs)
    for (const PlantLink& L : pm.links)
      if (L.stiffness > 0.0) tau[size_t(L.vi)] += -L.stiffness * (y[L.qi] - L.spring_ref);
  const double* rates = y + pm.joint_rate_offset();
  for (const int i : pm.friction_links) {  // 1-dof joints (the own pass has no spherical ones)
    const PlantLink& L = pm.links[size_t(i)];
    const double qd = rates[L.vi];
    double dir = sgn(qd);
    const int e = pm.event_joint_of_link[size_t(i)];
    if (e >= 0 && !probing_) {
      const JointMode& jm = joint_modes_[size_t(e)];
      dir = jm.mode != kFree ? 0.0 : jm.dir != 0 ? double(jm.dir) : dir;
    }
    tau[size_t(L.vi)] += -L.viscous * qd - L.coulomb * dir;
  }
  for (const Load& ld : pm.loads) {
    double f = 0.0;
    eval_into(ld.f, t, &f, 1);
    tau[size_t(pm.links[size_t(ld.link)].vi)] += f;
  }
}

void BulletPlant::derivative(double t, const double* y, double* dy) {
  const PlantModel& pm = *model_;
  const bool holds = constrained_count_ > 0 && !probing_;
  btScalar* acc;
  Scratch& S = *scratch_;
  if (own_dynamics_ && !probing_ && !bullet_pass_) {
    // tvsim's own articulated-body pass (armature inside it, constrained joints rigid in
    // it): Bullet's multibody is not written, its inertias not needed.
    if (aba_mass_gen_ != mass_gen_) { aba_->set_masses(masses_); aba_mass_gen_ = mass_gen_; }
    joint_forces(t, y, S.tau);
    Vec3 torque = Vec3::Zero();
    if (pm.floating && !base_torque_applied_.isZero(0.0)) {
      const Mat3 Rs = Quat(y[3], y[4], y[5], y[6]).normalized().toRotationMatrix() * masses_.axes[0].transpose();
      torque = Rs * base_torque_applied_;
    }
    S.acc.resize(size_t(6 + mb_->getNumDofs()));
    if (holds) {
      S.locked.assign(size_t(mb_->getNumDofs()), 0);
      S.force.resize(size_t(mb_->getNumDofs()));
      for (size_t k = 0; k < pm.event_joints.size(); ++k)
        if (joint_modes_[k].mode != kFree) S.locked[size_t(pm.event_joints[k].dof)] = 1;
    }
    aba_->accelerations(y, fixed_base_pose_, S.tau.data(), pm.floating ? base_force_cmd_ : Vec3::Zero(), torque,
                        S.acc.data(), holds ? S.locked.data() : nullptr, S.force.data());
    if (holds)
      for (size_t k = 0; k < pm.event_joints.size(); ++k)
        if (joint_modes_[k].mode != kFree) joint_modes_[k].force = S.force[size_t(pm.event_joints[k].dof)];
    acc = S.acc.data();
  } else {
    write_bullet_state(y);
    apply_loads(t, nullptr, y + pm.nq + pm.nv);  // effectors read their stage states from y
    btMultiBody& mb = *mb_;
    mb.addBaseForce(to_bt(Vec3(masses_.body[0].mass * pm.gravity)));
    for (size_t i = 0; i < pm.links.size(); ++i)
      mb.addLinkForce(int(i), to_bt(Vec3(masses_.body[i + 1].mass * pm.gravity)));
    mb.computeAccelerationsArticulatedBodyAlgorithmMultiDof(0.0, S.r, S.v, S.m, false, false, false);
    acc = &S.r[mb.getNumDofs()];  // 6 base (angular, linear; world), then joints
    if (!pm.armature_dofs.empty() || holds) correct_accelerations(acc, holds);
  }
  if (pm.floating) {
    const double* q = y + 3;
    const double* w = y + pm.nq + 3;
    dy[0] = y[pm.nq]; dy[1] = y[pm.nq + 1]; dy[2] = y[pm.nq + 2];
    // qdot = 1/2 (0, w_world) (x) q
    dy[3] = -0.5 * (w[0] * q[1] + w[1] * q[2] + w[2] * q[3]);
    dy[4] = 0.5 * (q[0] * w[0] + w[1] * q[3] - w[2] * q[2]);
    dy[5] = 0.5 * (q[0] * w[1] + w[2] * q[1] - w[0] * q[3]);
    dy[6] = 0.5 * (q[0] * w[2] + w[0] * q[2] - w[1] * q[1]);
    for (int k = 0; k < 3; ++k) { dy[pm.nq + k] = acc[3 + k]; dy[pm.nq + 3 + k] = acc[k]; }
  }
  const int vj = pm.joint_rate_offset();
  for (const PlantLink& L : pm.links) {
    const double* v = y + vj + L.vi;
    if (L.nqv == 1) {
      dy[L.qi] = v[0];
    } else if (L.nqv == 4) {
      // qdot = 1/2 q (x) (0, w_local)
      const double* q = y + L.qi;
      dy[L.qi] = -0.5 * (q[1] * v[0] + q[2] * v[1] + q[3] * v[2]);
      dy[L.qi + 1] = 0.5 * (q[0] * v[0] + q[2] * v[2] - q[3] * v[1]);
      dy[L.qi + 2] = 0.5 * (q[0] * v[1] + q[3] * v[0] - q[1] * v[2]);
      dy[L.qi + 3] = 0.5 * (q[0] * v[2] + q[1] * v[1] - q[2] * v[0]);
    }
    for (int d = 0; d < L.ndof; ++d) dy[vj + L.vi + d] = acc[6 + L.vi + d];
  }
  if (holds)
    for (size_t k = 0; k < pm.event_joints.size(); ++k)
      if (joint_modes_[k].mode != kFree) { dy[pm.event_joints[k].qi] = 0.0; dy[pm.event_joints[k].vi] = 0.0; }
  if (pm.ne > 0) std::copy(scratch_->effector_dx.begin(), scratch_->effector_dx.end(), dy + pm.nq + pm.nv);
}

void BulletPlant::add_loads_for_bullet_step(double t) {
  const PlantModel& pm = *model_;
  sync_bullet();  // the step starts from the plant's state
  if (pm.armature_dofs.empty()) {
    apply_loads(t, nullptr, y_ + pm.nq + pm.nv);  // gravity comes from the dynamics world
    mb_holds_written_ = mb_holds_y_ = false;  // Bullet's step moves the multibody
    return;
  }
  // Armature under Bullet's stepping: the step integrates the articulated-body
  // accelerations M^-1 f of the step's start. The extra joint force -A qdd_A, with qdd_A
  // the exact accelerations with armature at that state ((M + A) qdd_A = f), makes them
  // M^-1 (f - A qdd_A) = qdd_A: exact for the unconstrained motion. Contact and stop
  // impulses see Bullet's own inertia (without armature).
  std::vector<double>& y = check_y_;
  y.resize(size_t(state_size()));
  scratch_->dy.resize(size_t(state_size()));
  get_state(y.data());
  derivative(t, y.data(), scratch_->dy.data());
  std::vector<double> qdd(pm.armature_dofs.size());
  const int vj = pm.joint_rate_offset();
  for (size_t k = 0; k < pm.armature_dofs.size(); ++k) qdd[k] = scratch_->dy[size_t(vj + pm.armature_dofs[k])];
  apply_loads(t, nullptr, y_ + pm.nq + pm.nv);
  for (size_t k = 0; k < pm.armature_dofs.size(); ++k) {
    const int link = pm.armature_link[k];
    mb_->addJointTorqueMultiDof(link, pm.armature_dofs[k] - pm.links[size_t(link)].vi, -pm.armature[k] * qdd[k]);
  }
  mb_holds_written_ = mb_holds_y_ = false;
}

void BulletPlant::euler_effector_states_now(double dt) {
  const PlantModel& pm = *model_;
  double* x = y_ + pm.nq + pm.nv;
  for (int k = 0; k < pm.ne; ++k) x[k] += dt * scratch_->effector_dx[size_t(k)];
  invalidate_caches();  // not in the multibody
}

Vec3 BulletPlant::external_force() const {
  // A probe of the loads at the current state (as joint_space_truth probes the dynamics):
  // internal pairs (a slosh damper's torques, a wheel's reaction) cancel in the sum.
  // Gravity is not among the loads (derivative() and Bullet's world add it). The probe
  // writes what a stage writes: the effectors' stage records (the log's flows, a
  // prescribed motion's force), their derivatives and Bullet's accumulators; the records
  // and derivatives are put back, so that the log and a Bullet step read what they would
  // without it (the accumulators are cleared by the next stage's apply_loads).
  auto& self = const_cast<BulletPlant&>(*this);
  const PlantModel& pm = *model_;
  std::vector<double> records = records_, dx = scratch_->effector_dx;
  self.probing_ = true;
  self.sync_bullet();
  self.apply_loads(time(), nullptr, y_ + pm.nq + pm.nv);
  self.probing_ = false;
  Vec3 F = from_bt(mb_->getBaseForce());
  for (int i = 0; i < mb_->getNumLinks(); ++i) F += from_bt(mb_->getLinkForce(i));
  // (in place: channels and stages hold pointers into both)
  std::copy(records.begin(), records.end(), self.records_.begin());
  std::copy(dx.begin(), dx.end(), self.scratch_->effector_dx.begin());
  return F;
}

VecX BulletPlant::accelerations(double t) {
  const PlantModel& pm = *model_;
  std::vector<double> y(static_cast<size_t>(state_size())), dy(static_cast<size_t>(state_size()));
  get_state(y.data());
  probing_ = true;
  derivative(t, y.data(), dy.data());
  probing_ = false;
  write_bullet_state(y.data());
  VecX a(pm.nv);
  for (int k = 0; k < pm.nv; ++k) a[k] = dy[size_t(pm.nq + k)];
  if (pm.floating) { VecX b = a; a.head<3>() = b.segment<3>(3); a.segment<3>(3) = b.head<3>(); }
  return a;
}

VecX BulletPlant::joint_accelerations(double t) {
  const PlantModel& pm = *model_;
  VecX a = accelerations(t);
  VecX out(dof());
  const int off = pm.floating ? 6 : 0;
  for (int j = 0; j < dof(); ++j) out[j] = a[off + pm.links[size_t(pm.actuated[size_t(j)])].vi];
  return out;
}

// ------------------------------------------------------------------ armature and held stops
// Bullet's articulated-body algorithm gives a0 = M^-1 f (f: every generalized force but
// the armature's). With a diagonal armature A = U diag(a) U^T on the dofs U the
// equations of motion are (M + A) qdd = f, and by the Woodbury identity
//   (M + A)^-1 = M^-1 - M^-1 U K^-1 U^T M^-1,   K = diag(1/a) + U^T M^-1 U,
// so qdd = a0 - G K^-1 a0[U] with G = M^-1 U, whose columns are the responses of the
// articulated bodies to unit joint forces (calcAccelerationDeltasMultiDof, an O(n) pass
// over the inertias that computeAccelerations cached). This is exact (round-off), which
// is what MuJoCo's armature is: the joint-space mass matrix plus diag(armature).
void BulletPlant::prepare_armature() {
  const PlantModel& pm = *model_;
  const int r = int(pm.armature_dofs.size());
  if (r == 0) return;
  const int N = 6 + mb_->getNumDofs();
  Scratch& S = *scratch_;
  S.unit.assign(size_t(N), 0.0);
  S.Ga.resize(N, r);
  for (int k = 0; k < r; ++k) {
    const int d = 6 + pm.armature_dofs[size_t(k)];
    S.unit[size_t(d)] = 1.0;
    mb_->calcAccelerationDeltasMultiDof(S.unit.data(), S.Ga.col(k).data(), S.r2, S.v2);
    S.unit[size_t(d)] = 0.0;
  }
  MatX K(r, r);
  for (int a = 0; a < r; ++a)
    for (int b = 0; b < r; ++b) K(a, b) = S.Ga(6 + pm.armature_dofs[size_t(a)], b);
  K = 0.5 * (K + K.transpose());
  for (int a = 0; a < r; ++a) K(a, a) += 1.0 / pm.armature[size_t(a)];
  S.K.compute(K);
}

void BulletPlant::effective_inverse_column(int dof, double* out) {
  const PlantModel& pm = *model_;
  const int N = 6 + mb_->getNumDofs();
  Scratch& S = *scratch_;
  S.unit.assign(size_t(N), 0.0);
  S.unit[size_t(dof)] = 1.0;
  mb_->calcAccelerationDeltasMultiDof(S.unit.data(), out, S.r2, S.v2);
  const int r = int(pm.armature_dofs.size());
  if (r == 0) return;
  VecX g(r);
  for (int a = 0; a < r; ++a) g[a] = out[6 + pm.armature_dofs[size_t(a)]];
  const VecX z = S.K.solve(g);
  Eigen::Map<VecX>(out, N) -= S.Ga * z;
}

// Constrained joints (stuck, or held at a stop): the joints h of H keep qdd_h = 0 through
// constraint forces lambda along them: qdd = qdd_free + B lambda with B = (M + A)^-1
// columns at H, B[H] lambda = -qdd_free[H].
void BulletPlant::correct_accelerations(double* acc, bool with_holds) {
  const PlantModel& pm = *model_;
  const int N = 6 + mb_->getNumDofs();
  Scratch& S = *scratch_;
  Eigen::Map<VecX> a(acc, N);
  const int r = int(pm.armature_dofs.size());
  if (r > 0) {
    prepare_armature();
    VecX g(r);
    for (int k = 0; k < r; ++k) g[k] = a[6 + pm.armature_dofs[size_t(k)]];
    S.z = S.K.solve(g);
    a -= S.Ga * S.z;
  }
  if (!with_holds) return;
  S.held_dofs.clear(); S.held_stops.clear();
  for (size_t k = 0; k < pm.event_joints.size(); ++k)
    if (joint_modes_[k].mode != kFree) {
      S.held_dofs.push_back(6 + pm.event_joints[k].dof);
      S.held_stops.push_back(int(k));
    }
  const int h = int(S.held_dofs.size());
  S.B.resize(N, h);
  for (int c = 0; c < h; ++c) effective_inverse_column(S.held_dofs[size_t(c)], S.B.col(c).data());
  S.S.resize(h, h);
  VecX rhs(h);
  for (int i = 0; i < h; ++i) {
    rhs[i] = -a[S.held_dofs[size_t(i)]];
    for (int c = 0; c < h; ++c) S.S(i, c) = S.B(S.held_dofs[size_t(i)], c);
  }
  S.lambda = S.S.llt().solve(rhs);
  a += S.B * S.lambda;
  for (int c = 0; c < h; ++c) joint_modes_[size_t(S.held_stops[size_t(c)])].force = S.lambda[c];
}

}  // namespace tvsim
