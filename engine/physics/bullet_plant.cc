// BulletPlant, the model: links and joints from the scene, their Bullet geometry, the
// effectors and loads attached, the held commands.
#include "engine/physics/bullet_plant_internal.h"

namespace tvsim {

// ------------------------------------------------------------------ construction
BulletPlant::BulletPlant(const MultibodySpec& spec, const PhysicsSpec& physics)
    : name_(spec.name), spec_(spec), gravity_(physics.gravity), floating_(!spec.fixed_base),
      stage_kin_(std::make_unique<Kin>()), kin_(std::make_unique<Kin>()),
      scratch_(std::make_unique<Scratch>()) {
  const int n = int(spec.links.size());
  base_ = std::make_unique<LinkData>();
  base_->name = "base";
  base_->mp = {spec.base_inertial.mass, spec.base_inertial.com, spec.base_inertial.inertia};
  base_->loc = spec.base_inertial.loc.known() ? spec.base_inertial.loc : spec.loc;
  if (floating_) { nq_ = 7; nv_ = 6; }
  links_.resize(size_t(n));
  for (int i = 0; i < n; ++i) {
    const LinkSpec& ls = spec.links[size_t(i)];
    LinkData& L = links_[size_t(i)];
    L.name = ls.name;
    L.joint = ls.joint.name.empty() ? ls.name : ls.joint.name;
    L.parent = ls.parent;
    L.type = ls.joint.type;
    L.origin = ls.joint.origin;
    L.viscous = ls.joint.viscous;
    L.coulomb = ls.joint.coulomb;
    L.stiffness = ls.joint.stiffness;
    L.spring_ref = ls.joint.spring_ref;
    L.armature = ls.joint.armature;
    L.effort_limit = ls.joint.effort_limit;
    L.velocity_limit = ls.joint.velocity_limit;
    L.mp = {ls.inertial.mass, ls.inertial.com, ls.inertial.inertia};
    L.loc = ls.loc;
    if (ls.parent < -1 || ls.parent >= i)
      throw InputError(ls.loc, "link", "parent of link '" + ls.name + "' must come before it");
    if (L.type == JointType::Revolute || L.type == JointType::Prismatic) {
      const double an = ls.joint.axis.norm();
      if (!(an > 1e-12)) throw InputError(ls.joint.loc, "joint", "axis of joint '" + L.joint + "' must not be zero");
      L.axis = ls.joint.axis / an;
      L.nqv = 1; L.ndof = 1;
      if (ls.joint.actuated) { L.actuated = int(actuated_.size()); actuated_.push_back(i); }
    } else if (L.type == JointType::Spherical) {
      L.nqv = 4; L.ndof = 3;
    }
    if (ls.joint.viscous < 0 || ls.joint.coulomb < 0)
      throw InputError(ls.joint.loc, "joint", "friction of joint '" + L.joint + "' must be >= 0");
    const JointSpec& js = ls.joint;
    auto refuse = [&](const std::string& what) {
      throw InputError(js.loc, "joint", "joint '" + L.joint + "': " + what);
    };
    const bool one_dof = L.type == JointType::Revolute || L.type == JointType::Prismatic;
    if (js.limited && !one_dof) refuse("limits need a revolute or prismatic joint");
    if (js.limited && !(js.lower <= js.upper)) refuse("lower must not exceed upper");
    if (js.limited && (js.q0 < js.lower || js.q0 > js.upper)) refuse("q0 is outside [lower, upper]");
    if (!(js.restitution >= 0.0 && js.restitution <= 1.0)) refuse("restitution must be in [0, 1]");
    if (!(js.stiffness >= 0.0)) refuse("stiffness must be >= 0");
    if (js.stiffness > 0.0 && !one_dof) refuse("a joint spring needs a revolute or prismatic joint");
    if (!(js.armature >= 0.0)) refuse("armature must be >= 0");
    if (js.armature > 0.0 && L.type == JointType::Fixed) refuse("a fixed joint has no armature");
    if (!(js.effort_limit >= 0.0) || !(js.velocity_limit >= 0.0)) refuse("actuator limits must be >= 0");
    if (js.stiffness > 0.0) has_springs_ = true;
    if (js.limited) {
      Stop st;
      st.link = i;
      st.lower = js.lower; st.upper = js.upper; st.restitution = js.restitution;
      stops_.push_back(st);
    }
    L.qi = nq_; L.vi = nv_ - (floating_ ? 6 : 0);
    nq_ += L.nqv; nv_ += L.ndof;
  }
  auto principal = [](LinkData& L, const std::string& what, bool may_be_massless) {
    // A massless frame (a link between two joints of one imported body, a fixed base
    // without an inertial): no inertia, Bullet's articulated inertia comes from beyond it.
    if (may_be_massless && L.mp.mass == 0.0 && L.mp.inertia.isZero(0.0)) {
      L.P.setIdentity();
      L.Id.setZero();
      return;
    }
    if (!(L.mp.mass > 0.0)) throw InputError(L.loc, "inertial", "mass of " + what + " must be > 0");
    PrincipalAxes pa;
    std::string why;
    if (!principal_axes(L.mp.inertia, pa, &why))
      throw InputError(L.loc, "inertial", "inertia of " + what + ": " + why);
    L.P = pa.R; L.Id = pa.moments;
  };
  principal(*base_, "the base of '" + name_ + "'", !floating_);
  for (auto& L : links_) principal(L, "link '" + L.name + "'", true);
  masses_.push_back({base_->mp.mass, base_->Id});
  for (const auto& L : links_) masses_.push_back({L.mp.mass, L.Id});
  for (Stop& st : stops_) {
    const LinkData& L = links_[size_t(st.link)];
    st.qi = L.qi;
    st.vi = nq_ + (floating_ ? 6 : 0) + L.vi;
  }
  for (size_t i = 0; i < links_.size(); ++i) {
    const LinkData& L = links_[i];
    if (L.armature > 0.0)
      for (int d = 0; d < L.ndof; ++d) {
        armature_dofs_.push_back(L.vi + d);
        armature_.push_back(L.armature);
        armature_link_.push_back(int(i));
      }
  }

  mb_ = std::make_unique<btMultiBody>(n, base_->mp.mass, to_bt(base_->Id), !floating_, false);
  for (int i = 0; i < n; ++i) {
    const LinkData& L = links_[size_t(i)];
    const btQuaternion qi(0, 0, 0, 1);
    const btVector3 z(0, 0, 0), ax(0, 0, 1);
    switch (L.type) {
      case JointType::Revolute: mb_->setupRevolute(i, L.mp.mass, to_bt(L.Id), L.parent, qi, ax, z, z, true); break;
      case JointType::Prismatic: mb_->setupPrismatic(i, L.mp.mass, to_bt(L.Id), L.parent, qi, ax, z, z, true); break;
      case JointType::Spherical: mb_->setupSpherical(i, L.mp.mass, to_bt(L.Id), L.parent, qi, z, z, true); break;
      case JointType::Fixed: mb_->setupFixed(i, L.mp.mass, to_bt(L.Id), L.parent, qi, z, z); break;
    }
  }
  mb_->finalizeMultiDof();
  // Bullet's defaults that break agreement with the equations of motion.
  mb_->setLinearDamping(0.0);
  mb_->setAngularDamping(0.0);
  mb_->setCanSleep(false);
  mb_->setMaxCoordinateVelocity(physics.max_coordinate_velocity);
  mb_->setMaxAppliedImpulse(1e30);
  // The gyroscopic term w x I w is part of the equations of motion (Euler's equations):
  // it stays on. (With Bullet's explicit stepping it gains energy on tumbling bodies; the
  // accurate integrators do not have that problem.)
  mb_->setUseGyroTerm(true);
  mb_->setHasSelfCollision(false);
  configure_base();
  for (int i = 0; i < n; ++i) configure_link(i);
  tau_cmd_ = VecX::Zero(int(actuated_.size()));
  tau_applied_ = tau_cmd_;
  limit_stats_.resize(actuated_.size());
  kin_->resize(n + 1);
  stage_kin_->resize(n + 1);

  // Initial state from the scene.
  std::vector<double> y(size_t(state_size()), 0.0);
  if (floating_) {
    const Pose& X = spec.base_pose;
    const Mat3 Rs = X.q.normalized().toRotationMatrix();
    const Vec3 wW = Rs * spec.base_angular_velocity;
    const Vec3 p = X.p + Rs * base_->mp.com;
    const Quat Q(Mat3(Rs * base_->P));
    const Vec3 v = spec.base_linear_velocity + wW.cross(Rs * base_->mp.com);
    y[0] = p.x(); y[1] = p.y(); y[2] = p.z();
    y[3] = Q.w(); y[4] = Q.x(); y[5] = Q.y(); y[6] = Q.z();
    for (int k = 0; k < 3; ++k) { y[size_t(nq_ + k)] = v[k]; y[size_t(nq_ + 3 + k)] = wW[k]; }
  } else {
    fixed_base_pose_ = spec.base_pose;
    fixed_base_pose_.q.normalize();
  }
  for (int i = 0; i < n; ++i) {
    const LinkData& L = links_[size_t(i)];
    const JointSpec& js = spec.links[size_t(i)].joint;
    double* yq = y.data() + L.qi;
    double* yv = y.data() + nq_ + (floating_ ? 6 : 0) + L.vi;
    if (L.nqv == 1) { yq[0] = js.q0; yv[0] = js.qd0; }
    if (L.type == JointType::Spherical) {
      const Quat qb(Mat3(L.P.transpose() * js.q0_spherical.normalized().toRotationMatrix() * L.P));
      yq[0] = qb.w(); yq[1] = qb.x(); yq[2] = qb.y(); yq[3] = qb.z();
      const Vec3 wb = L.P.transpose() * js.w0_spherical;
      for (int k = 0; k < 3; ++k) yv[k] = wb[k];
    }
  }
  own_y_ = std::move(y);
  y_ = own_y_.data();
  written_.assign(size_t(nq_ + nv_), 0.0);
  clamp_ = physics.max_coordinate_velocity * (1.0 - 1e-12);
  for (const LinkData& L : links_) has_limits_ |= L.effort_limit > 0.0 || L.velocity_limit > 0.0;
  write_bullet_state(y_);
}

BulletPlant::~BulletPlant() = default;

int BulletPlant::num_links() const { return int(links_.size()); }

void BulletPlant::configure_base() {
  mb_->setBaseMass(base_->mp.mass);
  mb_->setBaseInertia(to_bt(base_->Id));
}

// Bullet's geometry of link i from the scene (see the header: B = L * (com, P)).
void BulletPlant::configure_link(int i) {
  LinkData& L = links_[size_t(i)];
  const LinkData& Pa = L.parent < 0 ? *base_ : links_[size_t(L.parent)];
  btMultibodyLink& bl = mb_->getLink(i);
  const Mat3 Rj = L.origin.q.normalized().toRotationMatrix();
  const Mat3 zero_R = L.P.transpose() * Rj.transpose() * Pa.P;  // this_R_parent at q = 0 (B frames)
  bl.m_mass = L.mp.mass;
  bl.m_inertiaLocal = to_bt(L.Id);
  bl.m_zeroRotParentToThis = to_bt(Quat(zero_R).normalized());
  bl.m_eVector = to_bt(Vec3(Pa.P.transpose() * (L.origin.p - Pa.mp.com)));  // parent COM -> pivot, parent B
  const Vec3 d = L.P.transpose() * L.mp.com;                                // pivot -> COM, this B
  bl.m_dVector = to_bt(d);
  const Vec3 a = L.P.transpose() * L.axis;
  switch (L.type) {
    case JointType::Revolute:
      bl.setAxisTop(0, to_bt(a));
      bl.setAxisBottom(0, to_bt(a.cross(d)));
      break;
    case JointType::Prismatic:
      bl.setAxisTop(0, btVector3(0, 0, 0));
      bl.setAxisBottom(0, to_bt(a));
      bl.m_cachedRotParentToThis = bl.m_zeroRotParentToThis;
      break;
    case JointType::Spherical:
      for (int k = 0; k < 3; ++k) {
        const Vec3 e = Vec3::Unit(k);
        bl.setAxisTop(k, to_bt(e));
        bl.setAxisBottom(k, to_bt(e.cross(d)));
      }
      break;
    case JointType::Fixed:
      bl.m_cachedRotParentToThis = bl.m_zeroRotParentToThis;
      break;
  }
  bl.updateCacheMultiDof();
}

void BulletPlant::add_effector(std::unique_ptr<Effector> e, SourceLoc loc, std::string kind) {
  effector_elements_.emplace_back(std::move(loc), std::move(kind));
  const int m = e->state_size();
  std::vector<double> x0(size_t(std::max(m, 0)), 0.0);
  if (m > 0) e->initial_state(x0.data());
  if (y_ != own_y_.data()) throw std::logic_error("BulletPlant::add_effector after the state was bound to a world");
  effector_offset_.push_back(ne_);
  own_y_.insert(own_y_.end(), x0.begin(), x0.end());
  y_ = own_y_.data();
  ne_ += m;
  effectors_.push_back(std::move(e));
  scratch_->effector_dx.assign(size_t(ne_), 0.0);
}

void BulletPlant::make_stop_constraints(std::vector<std::unique_ptr<btMultiBodyConstraint>>& out) {
  for (const Stop& st : stops_)
    out.push_back(make_joint_stop_constraint(mb_.get(), st.link, st.lower, st.upper, st.restitution));
}

Pose BulletPlant::bullet_frame_in_link(int link) const {
  const LinkData& L = link < 0 ? *base_ : links_.at(size_t(link));
  return {L.mp.com, Quat(L.P).normalized()};
}

}  // namespace tvsim
