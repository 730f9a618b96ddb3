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
#include "engine/physics/bt_convert.h"
#include "engine/physics/joint_stops.h"
#include "engine/physics/joint_space.h"
#include "engine/physics/mass_properties.h"
#include "engine/core/world.h"

namespace tvsim {

struct BulletPlant::LinkData {
  std::string name, joint;
  int parent = -1;
  JointType type = JointType::Fixed;
  Pose origin;                 // parent scene frame -> this scene frame at q = 0
  Vec3 axis = Vec3::UnitZ();   // scene link frame
  double viscous = 0.0, coulomb = 0.0;
  double stiffness = 0.0, spring_ref = 0.0;       // joint spring (1-dof joints)
  double armature = 0.0;                          // added joint-space inertia, every dof
  double effort_limit = 0.0, velocity_limit = 0.0;  // actuator limits, 0 = none
  MassProperties mp;           // scene link frame
  Mat3 P = Mat3::Identity();   // principal axes (columns) in the scene link frame
  Vec3 Id = Vec3::Ones();      // principal moments
  int qi = 0, vi = 0;          // offsets into the position / rate parts of y
  int nqv = 0, ndof = 0;
  int actuated = -1;           // index in q(), or -1
  SourceLoc loc;
};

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
};

namespace {

// TimeFunction evaluated into out[0..n) without allocating.
void eval_into(const TimeFunction& f, double t, double* out, int n) {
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

Mat3 skew(const Vec3& a) {
  Mat3 m;
  m << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return m;
}

}  // namespace

// ------------------------------------------------------------------ the stage face
class BulletPlant::Stage final : public StageState {
 public:
  Stage(BulletPlant& p, const Kin& k, double t) : p_(p), k_(k), t_(t) {}
  double time() const override { return t_; }
  Pose link_pose(int link) const override {
    const LinkData& L = link < 0 ? *p_.base_ : p_.links_[size_t(link)];
    const Mat3 RL = k_.R[size_t(link + 1)] * L.P.transpose();
    Pose out;
    out.q = Quat(RL).normalized();
    out.p = k_.p[size_t(link + 1)] - RL * L.mp.com;
    return out;
  }
  Vec3 link_point_velocity(int link, const Vec3& point) const override {
    const LinkData& L = link < 0 ? *p_.base_ : p_.links_[size_t(link)];
    const size_t b = size_t(link + 1);
    const Mat3 RL = k_.R[b] * L.P.transpose();
    return k_.v[b] + k_.w[b].cross(RL * (point - L.mp.com));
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

 private:
  BulletPlant& p_;
  const Kin& k_;
  double t_;
};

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

// ------------------------------------------------------------------ state
void BulletPlant::read_bullet_state(double* y) const {
  if (floating_) {
    const btVector3& p = mb_->getBasePos();
    const btQuaternion& qwb = mb_->getWorldToBaseRot();  // world -> base: conjugate of world_R_base
    y[0] = p.x(); y[1] = p.y(); y[2] = p.z();
    y[3] = qwb.w(); y[4] = -qwb.x(); y[5] = -qwb.y(); y[6] = -qwb.z();
  }
  const int v0 = nq_;
  if (floating_) {
    const btVector3 v = mb_->getBaseVel(), w = mb_->getBaseOmega();
    for (int k = 0; k < 3; ++k) { y[v0 + k] = v[k]; y[v0 + 3 + k] = w[k]; }
  }
  const int vj = v0 + (floating_ ? 6 : 0);
  for (size_t i = 0; i < links_.size(); ++i) {
    const LinkData& L = links_[i];
    const btScalar* q = mb_->getJointPosMultiDof(int(i));
    const btScalar* qd = mb_->getJointVelMultiDof(int(i));
    if (L.nqv == 1) y[L.qi] = q[0];
    else if (L.nqv == 4) { y[L.qi] = q[3]; y[L.qi + 1] = q[0]; y[L.qi + 2] = q[1]; y[L.qi + 3] = q[2]; }
    for (int k = 0; k < L.ndof; ++k) y[vj + L.vi + k] = qd[k];
  }
}

void BulletPlant::write_bullet_state(const double* y) {
  // The multibody already holds y (the first stage of a step, probes at the current
  // state): setting the joints again would only redo the link caches (sin, cos).
  const size_t bytes = size_t(nq_ + nv_) * sizeof(double);
  if (mb_holds_written_ && std::memcmp(y, written_.data(), bytes) == 0) return;
  if (!floating_) {
    if (fixed_base_dirty_) {  // the scene pose or the base's (com, P) changed
      const Mat3 Rs = fixed_base_pose_.q.toRotationMatrix();
      mb_->setBasePos(to_bt(Vec3(fixed_base_pose_.p + Rs * base_->mp.com)));
      mb_->setWorldToBaseRot(to_bt(Quat(Mat3(Rs * base_->P)).conjugate()));
      fixed_base_dirty_ = false;
    }
  } else {
    mb_->setBasePos(btVector3(y[0], y[1], y[2]));
    const double n = std::sqrt(y[3] * y[3] + y[4] * y[4] + y[5] * y[5] + y[6] * y[6]);
    mb_->setWorldToBaseRot(btQuaternion(-y[4] / n, -y[5] / n, -y[6] / n, y[3] / n));
    mb_->setBaseVel(btVector3(y[nq_], y[nq_ + 1], y[nq_ + 2]));
    mb_->setBaseOmega(btVector3(y[nq_ + 3], y[nq_ + 4], y[nq_ + 5]));
  }
  const int vj = nq_ + (floating_ ? 6 : 0);
  for (size_t i = 0; i < links_.size(); ++i) {
    const LinkData& L = links_[i];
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
  std::memcpy(written_.data(), y, bytes);
  mb_holds_written_ = true;
}

void BulletPlant::sync_bullet() const { const_cast<BulletPlant&>(*this).write_bullet_state(y_); }

void BulletPlant::get_state(double* y) const {
  if (y != y_) std::copy(y_, y_ + state_size(), y);
}

void BulletPlant::set_state(const double* y) {
  if (y != y_) std::copy(y, y + state_size(), y_);
  kin_valid_ = false;  // a new state
}

void BulletPlant::bind_state(double* y) {
  std::copy(y_, y_ + state_size(), y);
  y_ = y;
  kin_valid_ = false;
}

void BulletPlant::read_back_after_bullet_step() {
  read_bullet_state(y_);
  std::memcpy(written_.data(), y_, size_t(nq_ + nv_) * sizeof(double));
  mb_holds_written_ = true;
  kin_valid_ = false;
}

double BulletPlant::joint_position(int link) const { return y_[links_.at(size_t(link)).qi]; }

double BulletPlant::joint_rate(int link) const {
  return y_[nq_ + (floating_ ? 6 : 0) + links_.at(size_t(link)).vi];
}

void BulletPlant::set_joint(int link, double q, double qd) {
  const LinkData& L = links_.at(size_t(link));
  if (L.nqv != 1) throw std::logic_error("BulletPlant::set_joint: link '" + L.name + "' has no 1-dof joint");
  y_[L.qi] = q;
  y_[nq_ + (floating_ ? 6 : 0) + L.vi] = qd;
  kin_valid_ = false;
}

void BulletPlant::normalize(double* y) const {
  auto norm4 = [](double* q) {
    const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (int k = 0; k < 4; ++k) q[k] /= n;
  };
  if (floating_) norm4(y + 3);
  for (const auto& L : links_) if (L.nqv == 4) norm4(y + L.qi);
}

// ------------------------------------------------------------------ kinematics
void BulletPlant::update_kinematics(Kin& k) const {
  const btQuaternion& qwb = mb_->getWorldToBaseRot();
  k.R[0] = from_bt(qwb).conjugate().toRotationMatrix();
  k.p[0] = from_bt(mb_->getBasePos());
  k.v[0] = from_bt(mb_->getBaseVel());
  k.w[0] = from_bt(mb_->getBaseOmega());
  for (size_t i = 0; i < links_.size(); ++i) {
    const btMultibodyLink& bl = mb_->getLink(int(i));
    const size_t b = i + 1, pb = size_t(links_[i].parent + 1);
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

// ------------------------------------------------------------------ loads and dynamics
void BulletPlant::apply_loads(double t, Kin* k, const double* ex) {
  btMultiBody& mb = *mb_;
  mb.clearForcesAndTorques();
  const VecX& tau = clip_efforts_ ? tau_applied_ : tau_cmd_;
  for (size_t j = 0; j < actuated_.size(); ++j) mb.addJointTorque(actuated_[j], tau[Eigen::Index(j)]);
  if (has_springs_)
    for (size_t i = 0; i < links_.size(); ++i) {
      const LinkData& L = links_[i];
      if (L.stiffness > 0.0) mb.addJointTorque(int(i), -L.stiffness * (mb.getJointPos(int(i)) - L.spring_ref));
    }
  for (size_t i = 0; i < links_.size(); ++i) {
    const LinkData& L = links_[i];
    if (L.ndof == 0 || (L.viscous == 0.0 && L.coulomb == 0.0)) continue;
    const btScalar* qd = mb.getJointVelMultiDof(int(i));
    if (L.ndof == 1) {
      mb.addJointTorque(int(i), -L.viscous * qd[0] - L.coulomb * sgn(qd[0]));
    } else {
      const double wn = std::sqrt(qd[0] * qd[0] + qd[1] * qd[1] + qd[2] * qd[2]);
      for (int d = 0; d < 3; ++d)
        mb.addJointTorqueMultiDof(int(i), d, -L.viscous * qd[d] - (wn > 0 ? L.coulomb * qd[d] / wn : 0.0));
    }
  }
  if (floating_ && !base_torque_applied_.isZero(0.0)) {
    const Mat3 Rs = from_bt(mb.getWorldToBaseRot()).conjugate().toRotationMatrix() * base_->P.transpose();
    mb.addBaseTorque(to_bt(Vec3(Rs * base_torque_applied_)));
  }
  if (floating_ && !base_force_cmd_.isZero(0.0)) mb.addBaseForce(to_bt(base_force_cmd_));
  // Joint torques need no kinematics: the stage's kinematics are computed only for
  // loads in Cartesian space and for effectors.
  bool cartesian = !effectors_.empty();
  for (const Load& ld : loads_) {
    if (ld.kind != LoadSpec::Kind::JointTorque) { cartesian = true; continue; }
    double f = 0.0;
    eval_into(ld.f, t, &f, 1);
    mb.addJointTorque(ld.link, f);
  }
  if (cartesian) {
    if (k == nullptr) { update_kinematics(*stage_kin_); k = stage_kin_.get(); }
    Stage s(*this, *k, t);
    for (const Load& ld : loads_) {
      if (ld.kind == LoadSpec::Kind::JointTorque) continue;
      double f[3] = {0, 0, 0};
      eval_into(ld.f, t, f, 3);
      Vec3 F(f[0], f[1], f[2]);
      if (ld.frame == LoadSpec::Frame::Body) F = s.link_pose(ld.link).q * F;
      if (ld.kind == LoadSpec::Kind::Torque) s.add_torque(ld.link, F);
      else s.add_force(ld.link, F, s.link_pose(ld.link).apply(ld.point));
    }
    for (size_t e = 0; e < effectors_.size(); ++e) {
      s.x = ex + effector_offset_[e];
      s.dx = scratch_->effector_dx.data() + effector_offset_[e];
      effectors_[e]->apply(s);
    }
  }
}

void BulletPlant::derivative(double t, const double* y, double* dy) {
  write_bullet_state(y);
  apply_loads(t, nullptr, y + nq_ + nv_);  // effectors read their stage states from y
  btMultiBody& mb = *mb_;
  mb.addBaseForce(to_bt(Vec3(base_->mp.mass * gravity_)));
  for (size_t i = 0; i < links_.size(); ++i) mb.addLinkForce(int(i), to_bt(Vec3(links_[i].mp.mass * gravity_)));
  mb.computeAccelerationsArticulatedBodyAlgorithmMultiDof(0.0, scratch_->r, scratch_->v, scratch_->m, false, false, false);
  btScalar* acc = &scratch_->r[mb.getNumDofs()];  // 6 base (angular, linear; world), then joints
  const bool holds = held_count_ > 0 && !probing_;
  if (!armature_dofs_.empty() || holds) correct_accelerations(acc, holds);
  if (floating_) {
    const double* q = y + 3;
    const double* w = y + nq_ + 3;
    dy[0] = y[nq_]; dy[1] = y[nq_ + 1]; dy[2] = y[nq_ + 2];
    // qdot = 1/2 (0, w_world) (x) q
    dy[3] = -0.5 * (w[0] * q[1] + w[1] * q[2] + w[2] * q[3]);
    dy[4] = 0.5 * (q[0] * w[0] + w[1] * q[3] - w[2] * q[2]);
    dy[5] = 0.5 * (q[0] * w[1] + w[2] * q[1] - w[0] * q[3]);
    dy[6] = 0.5 * (q[0] * w[2] + w[0] * q[2] - w[1] * q[1]);
    for (int k = 0; k < 3; ++k) { dy[nq_ + k] = acc[3 + k]; dy[nq_ + 3 + k] = acc[k]; }
  }
  const int vj = nq_ + (floating_ ? 6 : 0);
  for (const LinkData& L : links_) {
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
    for (const Stop& st : stops_)
      if (st.held != 0) { dy[st.qi] = 0.0; dy[st.vi] = 0.0; }
  if (ne_ > 0) std::copy(scratch_->effector_dx.begin(), scratch_->effector_dx.end(), dy + nq_ + nv_);
}

void BulletPlant::add_loads_for_bullet_step(double t) {
  sync_bullet();  // the step starts from the plant's state
  if (armature_dofs_.empty()) {
    apply_loads(t, nullptr, y_ + nq_ + nv_);  // gravity comes from the dynamics world
    mb_holds_written_ = false;  // Bullet's step moves the multibody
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
  std::vector<double> qdd(armature_dofs_.size());
  const int vj = nq_ + (floating_ ? 6 : 0);
  for (size_t k = 0; k < armature_dofs_.size(); ++k) qdd[k] = scratch_->dy[size_t(vj + armature_dofs_[k])];
  apply_loads(t, nullptr, y_ + nq_ + nv_);
  for (size_t k = 0; k < armature_dofs_.size(); ++k) {
    const int link = armature_link_[k];
    mb_->addJointTorqueMultiDof(link, armature_dofs_[k] - links_[size_t(link)].vi, -armature_[k] * qdd[k]);
  }
  mb_holds_written_ = false;
}

void BulletPlant::make_stop_constraints(std::vector<std::unique_ptr<btMultiBodyConstraint>>& out) {
  for (const Stop& st : stops_)
    out.push_back(make_joint_stop_constraint(mb_.get(), st.link, st.lower, st.upper, st.restitution));
}

void BulletPlant::euler_effector_states(double dt) {
  double* x = y_ + nq_ + nv_;
  for (int k = 0; k < ne_; ++k) x[k] += dt * scratch_->effector_dx[size_t(k)];
  kin_valid_ = false;
}

Pose BulletPlant::bullet_frame_in_link(int link) const {
  const LinkData& L = link < 0 ? *base_ : links_.at(size_t(link));
  return {L.mp.com, Quat(L.P).normalized()};
}

void BulletPlant::finish_step(double t, double dt) {
  kin_valid_ = false;
  inertia_rate_effectors_.setZero();
  mass_changed_ = false;
  if (effectors_.empty()) return;
  changes_.clear();
  for (size_t e = 0; e < effectors_.size(); ++e)
    effectors_[e]->after_step(t, dt, y_ + nq_ + nv_ + effector_offset_[e], changes_);
  for (std::string& m : changes_.events) events_.push_back(std::move(m));
  apply_changes(changes_, dt);
  for (auto& e : effectors_) e->observe(t);
}

void BulletPlant::apply_changes(const StepChanges& c, double dt) {
  // Exhaust at the state the step ended in (mass properties do not move the scene frames,
  // so this is also where it was while the other changes were said): mass, sum of m x,
  // momentum, angular momentum about the world origin (world axes).
  double ex_mass = 0.0;
  Vec3 ex_mx = Vec3::Zero(), ex_linear = Vec3::Zero(), ex_angular = Vec3::Zero();
  for (const StepChanges::Exhaust& e : c.exhausts) {
    if (!(e.mass > 0.0)) continue;
    const Pose X = link_pose(e.link);
    const Vec3 x = X.apply(e.point);
    const Vec3 v = link_point_velocity(e.link, e.point);
    const Mat3 R = X.q.toRotationMatrix();
    const Vec3 H = e.mass * x.cross(v) + R * e.inertia * R.transpose() * link_angular_velocity(e.link);
    ex_mass += e.mass;
    ex_mx += e.mass * x;
    ex_linear += e.mass * v;
    ex_angular += H;
  }
  exhaust_total_.mass += ex_mass;
  exhaust_total_.linear += ex_linear;
  exhaust_total_.angular += ex_angular;
  if (c.masses.empty()) return;
  const Mat3 before = composite().inertia;
  // Momentum bookkeeping of the mass changes (floating bases; a fixed base takes any
  // reaction): what remains keeps the momentum before the changes less the exhaust's,
  // and the centre of mass of what remains is where the mass was.
  Momentum m0;
  double M0 = 0.0;
  if (floating_) { m0 = momentum(); M0 = composite().mass; }
  // The last entry of each link is what it takes (set_link_mass_properties keeps the
  // scene frames, so the earlier ones would leave nothing behind).
  for (size_t i = 0; i < c.masses.size(); ++i) {
    bool later = false;
    for (size_t j = i + 1; j < c.masses.size() && !later; ++j) later = c.masses[j].link == c.masses[i].link;
    if (!later) set_link_mass_properties(c.masses[i].link, c.masses[i].mp);
  }
  kin_valid_ = false;
  if (floating_ && mass_changed_) {
    const double M1 = composite().mass;
    // Mass that vanished without being declared as exhaust: keep the old behaviour
    // (velocities kept) rather than guess where it went.
    if (std::abs(M0 - ex_mass - M1) <= 1e-9 * M0) {
      Momentum target;
      target.linear = m0.linear - ex_linear;
      target.com = (M0 * m0.com - ex_mx) / M1;
      const Vec3 H_origin = m0.angular + m0.com.cross(m0.linear) - ex_angular;
      target.angular = H_origin - target.com.cross(target.linear);
      restore_momentum(target);
    }
  }
  kin_valid_ = false;
  if (dt > 0) inertia_rate_effectors_ = (composite().inertia - before) / dt;
}

VecX BulletPlant::accelerations(double t) {
  std::vector<double> y(static_cast<size_t>(state_size())), dy(static_cast<size_t>(state_size()));
  get_state(y.data());
  probing_ = true;
  derivative(t, y.data(), dy.data());
  probing_ = false;
  write_bullet_state(y.data());
  VecX a(nv_);
  for (int k = 0; k < nv_; ++k) a[k] = dy[size_t(nq_ + k)];
  if (floating_) { VecX b = a; a.head<3>() = b.segment<3>(3); a.segment<3>(3) = b.head<3>(); }
  return a;
}

VecX BulletPlant::joint_accelerations(double t) {
  VecX a = accelerations(t);
  VecX out(dof());
  const int off = floating_ ? 6 : 0;
  for (int j = 0; j < dof(); ++j) out[j] = a[off + links_[size_t(actuated_[size_t(j)])].vi];
  return out;
}

void BulletPlant::set_joint_state(const VecX& q, const VecX& qd) {
  const int vj = nq_ + (floating_ ? 6 : 0);
  for (int j = 0; j < dof() && j < q.size(); ++j) y_[links_[size_t(actuated_[size_t(j)])].qi] = q[j];
  for (int j = 0; j < dof() && j < qd.size(); ++j) y_[vj + links_[size_t(actuated_[size_t(j)])].vi] = qd[j];
  kin_valid_ = false;
}

void BulletPlant::set_base_state(const Pose& X, const Vec3& v_origin, const Vec3& w_body) {
  const Mat3 Rs = X.q.normalized().toRotationMatrix();
  const Vec3 wW = Rs * w_body;
  if (floating_) {
    const Vec3 p = X.p + Rs * base_->mp.com;
    const Quat Q(Mat3(Rs * base_->P));
    const Vec3 v = v_origin + wW.cross(Rs * base_->mp.com);
    y_[0] = p.x(); y_[1] = p.y(); y_[2] = p.z();
    y_[3] = Q.w(); y_[4] = Q.x(); y_[5] = Q.y(); y_[6] = Q.z();
    for (int k = 0; k < 3; ++k) { y_[nq_ + k] = v[k]; y_[nq_ + 3 + k] = wW[k]; }
  } else {
    fixed_base_pose_ = {X.p, X.q.normalized()};
    fixed_base_dirty_ = true;
    mb_holds_written_ = false;  // the base pose is not part of y
  }
  kin_valid_ = false;
}

// ------------------------------------------------------------------ mass properties
MassProperties BulletPlant::link_mass_properties(int link) const {
  return link < 0 ? base_->mp : links_.at(size_t(link)).mp;
}

void BulletPlant::set_link_mass_properties(int link, const MassProperties& mp) {
  LinkData& L = link < 0 ? *base_ : links_.at(size_t(link));
  PrincipalAxes pa;
  std::string why;
  if (!(mp.mass > 0.0) || !principal_axes(mp.inertia, pa, &why))
    throw RunError("body '" + name_ + "' link '" + L.name + "': invalid mass properties " + why);
  double* y = y_;
  const Mat3 P_old = L.P;
  const Vec3 c_old = L.mp.com;
  mb_holds_written_ = false;  // new link geometry: the state is written again
  L.mp = mp; L.P = pa.R; L.Id = pa.moments;
  masses_[size_t(link + 1)] = {mp.mass, pa.moments};
  mass_changed_ = true;
  if (link < 0) {
    configure_base();
    fixed_base_dirty_ = true;
    // A fixed base keeps its scene pose (not part of y); write_bullet_state places
    // Bullet's base frame from it and the new (com, P).
    if (floating_) {
      const Mat3 Rs = Quat(y[3], y[4], y[5], y[6]).normalized().toRotationMatrix() * P_old.transpose();
      const Vec3 shift = Rs * (mp.com - c_old);
      const Vec3 w(y[nq_ + 3], y[nq_ + 4], y[nq_ + 5]);
      for (int k = 0; k < 3; ++k) y[k] += shift[k];
      const Quat Q(Mat3(Rs * L.P));
      y[3] = Q.w(); y[4] = Q.x(); y[5] = Q.y(); y[6] = Q.z();
      const Vec3 dv = w.cross(shift);
      for (int k = 0; k < 3; ++k) y[nq_ + k] += dv[k];
    }
  } else {
    configure_link(link);
    if (L.type == JointType::Spherical) {
      // Keep the scene-frame joint rotation Qs = P qb P^T and the rate w_L = P w_B.
      double* q = y + L.qi;
      const Mat3 Qs = P_old * Quat(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix() * P_old.transpose();
      const Quat qb(Mat3(L.P.transpose() * Qs * L.P));
      q[0] = qb.w(); q[1] = qb.x(); q[2] = qb.y(); q[3] = qb.z();
      double* v = y + nq_ + (floating_ ? 6 : 0) + L.vi;
      const Vec3 wb = L.P.transpose() * (P_old * Vec3(v[0], v[1], v[2]));
      for (int k = 0; k < 3; ++k) v[k] = wb[k];
    }
  }
  for (size_t i = 0; i < links_.size(); ++i)
    if (links_[i].parent == link) configure_link(int(i));
  kin_valid_ = false;
}

// ------------------------------------------------------------------ Plant
VecX BulletPlant::q() const {
  VecX out(dof());
  for (int j = 0; j < dof(); ++j) out[j] = y_[links_[size_t(actuated_[size_t(j)])].qi];
  for (const auto& e : effectors_) if (e->map_joint_positions(out)) break;  // encoders
  return out;
}

VecX BulletPlant::qd() const {
  VecX out(dof());
  const int vj = nq_ + (floating_ ? 6 : 0);
  for (int j = 0; j < dof(); ++j) out[j] = y_[vj + links_[size_t(actuated_[size_t(j)])].vi];
  return out;
}

std::vector<std::string> BulletPlant::joint_names() const {
  std::vector<std::string> out;
  for (int i : actuated_) out.push_back(links_[size_t(i)].joint);
  return out;
}

Pose BulletPlant::base_pose() const {
  if (floating_) {
    // From the state: world_R_B from its quaternion (as the multibody holds it), then the
    // scene frame L = B (com, P)^-1.
    const double n = std::sqrt(y_[3] * y_[3] + y_[4] * y_[4] + y_[5] * y_[5] + y_[6] * y_[6]);
    const Mat3 RL = Quat(y_[3] / n, y_[4] / n, y_[5] / n, y_[6] / n).toRotationMatrix() * base_->P.transpose();
    return {Vec3(Vec3(y_[0], y_[1], y_[2]) - RL * base_->mp.com), Quat(RL).normalized()};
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
  if (floating_) {  // from the state: COM velocity and angular velocity (world)
    const double n = std::sqrt(y_[3] * y_[3] + y_[4] * y_[4] + y_[5] * y_[5] + y_[6] * y_[6]);
    const Mat3 R = Quat(y_[3] / n, y_[4] / n, y_[5] / n, y_[6] / n).toRotationMatrix();
    const Vec3 v(y_[nq_], y_[nq_ + 1], y_[nq_ + 2]), w(y_[nq_ + 3], y_[nq_ + 4], y_[nq_ + 5]);
    derived_.base_v = v - w.cross(R * (base_->P.transpose() * base_->mp.com));
    derived_.base_w = base_->P * (R.transpose() * w);
    return;
  }
  const Kin& k = kin();
  if (derived_.base_twist_gen == kin_gen_) return;
  const Mat3 Rs = k.R[0] * base_->P.transpose();
  derived_.base_v = k.v[0] - k.w[0].cross(Rs * base_->mp.com);
  derived_.base_w = base_->P * (k.R[0].transpose() * k.w[0]);
  derived_.base_twist_gen = kin_gen_;
}

void BulletPlant::set_joint_torques(const VecX& tau) {
  if (tau.size() != tau_cmd_.size())
    throw RunError("body '" + name_ + "': set_joint_torques got " + std::to_string(tau.size()) +
                   " torques, the plant has " + std::to_string(tau_cmd_.size()) + " actuated joints");
  tau_cmd_ = tau;
  tau_applied_ = tau;
  for (size_t j = 0; j < actuated_.size(); ++j) {
    const double lim = links_[size_t(actuated_[j])].effort_limit;
    const Eigen::Index k = Eigen::Index(j);
    if (lim > 0.0) tau_applied_[k] = std::clamp(tau[k], -lim, lim);
  }
}

void BulletPlant::set_base_torque(const Vec3& torque_body) {
  base_torque_cmd_ = torque_body;
  base_torque_applied_ = torque_body;
  for (const auto& e : effectors_) {
    Vec3 out;
    if (e->map_base_torque(torque_body, out)) { base_torque_applied_ = out; break; }
  }
}

void BulletPlant::set_base_force(const Vec3& force_world) { base_force_cmd_ = force_world; }

Vec3 BulletPlant::applied_base_torque() const { return base_torque_applied_; }

MassProperties BulletPlant::composite_of(const Kin& k) const {
  const MassProperties w = composite_world(masses_, k);  // world axes
  const Mat3 Rs = k.R[0] * base_->P.transpose();          // world_R_scene base
  return {w.mass, w.com, Rs.transpose() * w.inertia * Rs};
}

MassProperties BulletPlant::composite() const {
  const Kin& k = kin();
  if (derived_.composite_gen != kin_gen_) { derived_.composite = composite_of(k); derived_.composite_gen = kin_gen_; }
  return derived_.composite;
}

// The base axes turn with the base (angular velocity W): d/dt (Rs^T Iw Rs) =
// Rs^T (dIw - [W]x Iw + Iw [W]x) Rs.
Mat3 BulletPlant::composite_rate_kinematic(const Kin& k) const {
  const Mat3 Iw = composite_world(masses_, k).inertia;
  const Mat3 dIw = composite_inertia_rate_world(masses_, k);
  const Mat3 Rs = k.R[0] * base_->P.transpose();
  const Mat3 W = skew(k.w[0]);
  return Rs.transpose() * (dIw - W * Iw + Iw * W) * Rs;
}

Mat3 BulletPlant::composite_inertia_rate() const {
  return composite_rate_kinematic(kin()) + inertia_rate_effectors_;
}

Vec3 BulletPlant::angular_momentum() const {
  const Kin& k = kin();
  if (derived_.momentum_gen == kin_gen_) return derived_.angular_momentum;
  const Vec3 H = tvsim::angular_momentum(masses_, k, composite().com);
  derived_.angular_momentum = H;
  derived_.momentum_gen = kin_gen_;
  return H;
}

void BulletPlant::energies() const {
  const Kin& k = kin();
  if (derived_.energy_gen != kin_gen_) {
    double T = kinetic_energy(masses_, k), U = 0.0;
    const Vec3 P = linear_momentum(masses_, k);
    for (size_t b = 0; b < masses_.size(); ++b) U -= masses_[b].mass * gravity_.dot(k.p[b]);
    // Kinetic energy of the rotor inertia (armature) and the joint springs' potential.
    for (size_t i = 0; i < links_.size(); ++i) {
      const LinkData& L = links_[i];
      const double* qd = y_ + nq_ + (floating_ ? 6 : 0) + L.vi;
      for (int d = 0; d < L.ndof; ++d) T += 0.5 * L.armature * qd[d] * qd[d];
    }
    U += joint_spring_potential();
    for (const auto& e : effectors_) U += e->potential_energy();
    derived_.kinetic = T, derived_.potential = U, derived_.linear_momentum = P;
    derived_.energy_gen = kin_gen_;
  }
}

bool BulletPlant::truth(std::string_view key, VecX& value) const {
  energies();
  const double T = derived_.kinetic, U = derived_.potential;
  const Vec3& P = derived_.linear_momentum;
  if (key == "energy") { value = VecX::Constant(1, T + U); return true; }
  if (key == "kinetic") { value = VecX::Constant(1, T); return true; }
  if (key == "potential") { value = VecX::Constant(1, U); return true; }
  if (key == "linear_momentum") { value = P; return true; }
  if (key == "angular_momentum") { value = angular_momentum(); return true; }
  for (const auto& e : effectors_) if (e->truth(key, value)) return true;
  // "M", "bias", "friction", "link<k>.I", "link<k>.d" (joint_space.h): probes the forward
  // dynamics and restores the state, hence the const_cast.
  return joint_space_truth(const_cast<BulletPlant&>(*this), key, value);
}

BulletPlant::Momentum BulletPlant::momentum() const {
  Momentum m;
  VecX P;
  truth("linear_momentum", P);
  m.linear = P;
  m.angular = angular_momentum();
  m.com = composite().com;
  return m;
}

// A change (dv, dw) of the base COM velocity and angular velocity (joint rates kept)
// changes every body's velocity by dv + dw x (p - p_base): the momentum by
// dP = M (dv + dw x (c - p_base)) and, about the COM c, dL = I_c dw.
void BulletPlant::restore_momentum(const Momentum& target) {
  if (!floating_) return;
  const Momentum now = momentum();
  for (int c = 0; c < 3; ++c) y_[c] += target.com[c] - now.com[c];
  kin_valid_ = false;
  const Kin& k = kin();
  const MassProperties c = composite_of(k);
  const Mat3 Rs = k.R[0] * base_->P.transpose();
  const Mat3 Iw = Rs * c.inertia * Rs.transpose();
  const Vec3 dw = Iw.ldlt().solve(Vec3(target.angular - now.angular));
  const Vec3 dv = (target.linear - now.linear) / c.mass - dw.cross(c.com - k.p[0]);
  for (int c = 0; c < 3; ++c) { y_[nq_ + c] += dv[c]; y_[nq_ + 3 + c] += dw[c]; }
  kin_valid_ = false;
}

// ------------------------------------------------------------------ logs, checks, poses
void BulletPlant::declare_channels(Channels& ch) {
  const std::string b = name_ + ".";
  for (size_t i = 0; i < links_.size(); ++i) {
    const LinkData& L = links_[i];
    const int li = int(i);
    const std::string j = b + L.joint + ".";
    if (L.nqv == 1) {
      const bool lin = L.type == JointType::Prismatic;
      ch.add(j + "q", lin ? "m" : "rad", [this, li] { return joint_position(li); });
      ch.add(j + "qd", lin ? "m/s" : "rad/s", [this, li] { return joint_rate(li); });
      if (L.actuated >= 0) {
        const int a = L.actuated;
        ch.add(j + "tau", lin ? "N" : "N m", [this, a] { return tau_applied_[a]; });
      }
    } else if (L.nqv == 4) {
      // Joint rotation and rate in the scene's link frame.
      const char* qn[4] = {"qw", "qx", "qy", "qz"};
      for (int c = 0; c < 4; ++c)
        ch.add(j + qn[c], "", [this, li, c] {
          const LinkData& L = links_[size_t(li)];
          const double* q = y_ + L.qi;  // w x y z
          const Quat qs(Mat3(L.P * Quat(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix() * L.P.transpose()));
          return c == 0 ? qs.w() : qs.vec()[c - 1];
        });
      const char* wn[3] = {"wx", "wy", "wz"};
      for (int c = 0; c < 3; ++c)
        ch.add(j + wn[c], "rad/s", [this, li, c] {
          const LinkData& L = links_[size_t(li)];
          const double* v = y_ + nq_ + (floating_ ? 6 : 0) + L.vi;
          return (L.P * Vec3(v[0], v[1], v[2]))[c];
        });
    }
  }
  if (floating_) {
    const char* xyz[3] = {"x", "y", "z"};
    for (int c = 0; c < 3; ++c) ch.add(b + "base." + xyz[c], "m", [this, c] { return base_pose().p[c]; });
    const char* qn[4] = {"qw", "qx", "qy", "qz"};
    for (int c = 0; c < 4; ++c)
      ch.add(b + "base." + qn[c], "", [this, c] { const Quat q = base_pose().q; return c == 0 ? q.w() : q.vec()[c - 1]; });
    const char* vn[3] = {"vx", "vy", "vz"};
    for (int c = 0; c < 3; ++c) ch.add(b + "base." + vn[c], "m/s", [this, c] { return base_linear_velocity()[c]; });
    const char* wn[3] = {"wx", "wy", "wz"};
    for (int c = 0; c < 3; ++c) ch.add(b + "base." + wn[c], "rad/s", [this, c] { return base_angular_velocity()[c]; });
    const char* tn[3] = {"tau_x", "tau_y", "tau_z"};
    for (int c = 0; c < 3; ++c) ch.add(b + "base." + tn[c], "N m", [this, c] { return base_torque_applied_[c]; });
  }
  ch.add(b + "mass", "kg", [this] { return composite().mass; });
  const char* xyz[3] = {"x", "y", "z"};
  for (int c = 0; c < 3; ++c) ch.add(b + "com." + xyz[c], "m", [this, c] { return composite().com[c]; });
  const int ij[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
  const char* in[6] = {"xx", "yy", "zz", "xy", "xz", "yz"};
  for (int c = 0; c < 6; ++c) {
    const int r = ij[c][0], s = ij[c][1];
    ch.add(b + "I." + in[c], "kg m^2", [this, r, s] { return composite().inertia(r, s); });
  }
  for (int c = 0; c < 3; ++c) ch.add(b + "L." + xyz[c], "kg m^2/s", [this, c] { return angular_momentum()[c]; });
  ch.add(b + "energy", "J", [this] { energies(); return derived_.kinetic + derived_.potential; });
  for (size_t e = 0; e < effectors_.size(); ++e) {
    const size_t off = size_t(effector_offset_[e]);
    try {
      effectors_[e]->declare_channels(ch, [this, off] { return static_cast<const double*>(y_ + nq_ + nv_ + off); });
    } catch (const std::invalid_argument& x) {  // a channel name taken already
      const auto& [loc, kind] = effector_elements_[e];
      throw InputError(loc, kind.empty() ? "element" : kind,
                       fmt::format("{} (an element's channels are named after it: give each element of body '{}' a "
                                   "name of its own)", x.what(), name_));
    }
  }
}

bool BulletPlant::finite() const {
  const int n = state_size();
  for (int k = 0; k < n; ++k) if (!std::isfinite(y_[k])) return false;
  return true;
}

std::string BulletPlant::check_finite() const {
  if (effectors_.empty() && finite()) return {};  // effectors may also refuse finite states
  // Straight from the state the next step starts from: no copy.
  auto bad = [&](const std::string& where, const std::string& what) {
    return "body '" + name_ + "' " + where + ": " + what + " is not finite";
  };
  auto fin = [](const double* v, int n) {
    for (int k = 0; k < n; ++k) if (!std::isfinite(v[k])) return false;
    return true;
  };
  if (floating_) {
    if (!fin(y_, 3)) return bad("base", "position");
    if (!fin(y_ + 3, 4)) return bad("base", "attitude quaternion");
    if (!fin(y_ + nq_, 3)) return bad("base", "linear velocity");
    if (!fin(y_ + nq_ + 3, 3)) return bad("base", "angular velocity");
  }
  const int vj = nq_ + (floating_ ? 6 : 0);
  for (const LinkData& L : links_) {
    if (!fin(y_ + L.qi, L.nqv)) return bad("link '" + L.name + "'", "joint position q");
    if (!fin(y_ + vj + L.vi, L.ndof)) return bad("link '" + L.name + "'", "joint rate qd");
  }
  for (size_t e = 0; e < effectors_.size(); ++e) {
    std::string s = effectors_[e]->check_finite(y_ + nq_ + nv_ + effector_offset_[e]);
    if (!s.empty()) return "body '" + name_ + "' effector '" + effectors_[e]->name() + "': " + s;
  }
  return {};
}

void BulletPlant::drawables(Drawables& out) const {
  for (const auto& e : effectors_) e->drawables(out);
}

void BulletPlant::link_poses(std::vector<LinkPose>& out) const {
  out.push_back({name_, -1, link_pose(-1)});
  for (int i = 0; i < num_links(); ++i) out.push_back({name_, i, link_pose(i)});
}

}  // namespace tvsim

namespace tvsim {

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
  const int r = int(armature_dofs_.size());
  if (r == 0) return;
  const int N = 6 + mb_->getNumDofs();
  Scratch& S = *scratch_;
  S.unit.assign(size_t(N), 0.0);
  S.Ga.resize(N, r);
  for (int k = 0; k < r; ++k) {
    const int d = 6 + armature_dofs_[size_t(k)];
    S.unit[size_t(d)] = 1.0;
    mb_->calcAccelerationDeltasMultiDof(S.unit.data(), S.Ga.col(k).data(), S.r2, S.v2);
    S.unit[size_t(d)] = 0.0;
  }
  MatX K(r, r);
  for (int a = 0; a < r; ++a)
    for (int b = 0; b < r; ++b) K(a, b) = S.Ga(6 + armature_dofs_[size_t(a)], b);
  K = 0.5 * (K + K.transpose());
  for (int a = 0; a < r; ++a) K(a, a) += 1.0 / armature_[size_t(a)];
  S.K.compute(K);
}

void BulletPlant::effective_inverse_column(int dof, double* out) {
  const int N = 6 + mb_->getNumDofs();
  Scratch& S = *scratch_;
  S.unit.assign(size_t(N), 0.0);
  S.unit[size_t(dof)] = 1.0;
  mb_->calcAccelerationDeltasMultiDof(S.unit.data(), out, S.r2, S.v2);
  const int r = int(armature_dofs_.size());
  if (r == 0) return;
  VecX g(r);
  for (int a = 0; a < r; ++a) g[a] = out[6 + armature_dofs_[size_t(a)]];
  const VecX z = S.K.solve(g);
  Eigen::Map<VecX>(out, N) -= S.Ga * z;
}

// Held stops: the joints h of H keep qdd_h = 0 through constraint forces lambda along
// them: qdd = qdd_free + B lambda with B = (M + A)^-1 columns at H, B[H] lambda = -qdd_free[H].
void BulletPlant::correct_accelerations(double* acc, bool with_holds) {
  const int N = 6 + mb_->getNumDofs();
  Scratch& S = *scratch_;
  Eigen::Map<VecX> a(acc, N);
  const int r = int(armature_dofs_.size());
  if (r > 0) {
    prepare_armature();
    VecX g(r);
    for (int k = 0; k < r; ++k) g[k] = a[6 + armature_dofs_[size_t(k)]];
    S.z = S.K.solve(g);
    a -= S.Ga * S.z;
  }
  if (!with_holds) return;
  S.held_dofs.clear(); S.held_stops.clear();
  for (size_t k = 0; k < stops_.size(); ++k)
    if (stops_[k].held != 0) {
      S.held_dofs.push_back(6 + links_[size_t(stops_[k].link)].vi);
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
  S.lambda = S.S.partialPivLu().solve(rhs);
  a += S.B * S.lambda;
  for (int c = 0; c < h; ++c) stops_[size_t(S.held_stops[size_t(c)])].force = S.lambda[c];
}

bool BulletPlant::stop_impact(double t, double* y, int k, int side, double hold_window) {
  Stop& st = stops_.at(size_t(k));
  const int N = 6 + mb_->getNumDofs();
  const int vj = nq_ + (floating_ ? 6 : 0);
  Scratch& S = *scratch_;
  S.dy.resize(size_t(state_size()));
  y[st.qi] = side < 0 ? st.lower : st.upper;
  // The inverse inertia at the impact configuration: a forward-dynamics pass caches the
  // articulated inertias (and the armature's K) for this configuration.
  auto free_dynamics = [&] {
    probing_ = true;
    derivative(t, y, S.dy.data());
    probing_ = false;
  };
  auto impulse_to = [&](double target) {
    S.col.assign(size_t(N), 0.0);
    const int dof = 6 + links_[size_t(st.link)].vi;
    effective_inverse_column(dof, S.col.data());
    const double lambda = (target - y[st.vi]) / S.col[size_t(dof)];
    if (floating_)
      for (int c = 0; c < 3; ++c) { y[nq_ + c] += lambda * S.col[size_t(3 + c)]; y[nq_ + 3 + c] += lambda * S.col[size_t(c)]; }
    for (int d = 0; d < mb_->getNumDofs(); ++d) y[vj + d] += lambda * S.col[size_t(6 + d)];
    y[st.vi] = target;
  };
  free_dynamics();
  impulse_to(-st.restitution * y[st.vi]);
  // Hold when pressed against the stop and the rebound would return within the window.
  free_dynamics();
  const double a = S.dy[size_t(st.vi)];
  const double v = y[st.vi];
  const bool pressed = side < 0 ? a < 0.0 : a > 0.0;
  if (pressed && (v == 0.0 || 2.0 * std::abs(v) < std::abs(a) * hold_window)) {
    impulse_to(0.0);
    st.held = side;
    ++held_count_;
    return true;
  }
  return false;
}

bool BulletPlant::release_stops(double t, double* y) {
  if (held_count_ == 0) return false;
  scratch_->dy.resize(size_t(state_size()));
  derivative(t, y, scratch_->dy.data());  // records the constraint forces
  bool changed = false;
  for (Stop& st : stops_)
    if (st.held != 0 && st.held * st.force > 0.0) {  // lower stop pushes up (force > 0)
      st.held = 0;
      --held_count_;
      changed = true;
    }
  return changed;
}

double BulletPlant::joint_spring_potential() const {
  if (!has_springs_) return 0.0;
  double U = 0.0;
  for (size_t i = 0; i < links_.size(); ++i) {
    const LinkData& L = links_[i];
    if (L.stiffness <= 0.0) continue;
    const double e = joint_position(int(i)) - L.spring_ref;
    U += 0.5 * L.stiffness * e * e;
  }
  return U;
}

void BulletPlant::check_actuator_limits(double t, double dt) {
  if (!has_limits_) return;
  for (size_t j = 0; j < actuated_.size(); ++j) {
    const LinkData& L = links_[size_t(actuated_[j])];
    LimitStats& s = limit_stats_[j];
    const Eigen::Index k = Eigen::Index(j);
    if (L.effort_limit > 0.0 && std::abs(tau_cmd_[k]) > L.effort_limit) {
      s.effort_time += dt;
      if (!s.effort_reported) {
        s.effort_reported = true;
        events_.push_back(fmt::format("body '{}' joint '{}': commanded torque {:.6g} clipped to the effort limit {:.6g} at t = {:.6g} s",
                          name_, L.joint, tau_cmd_[k], L.effort_limit, t));
      }
    }
    if (L.velocity_limit > 0.0) {
      const double r = std::abs(joint_rate(actuated_[j])) / L.velocity_limit;
      s.peak_speed_ratio = std::max(s.peak_speed_ratio, r);
      if (r > 1.0) {
        s.velocity_time += dt;
        if (!s.velocity_reported) {
          s.velocity_reported = true;
          events_.push_back(fmt::format("body '{}' joint '{}': joint speed {:.6g} exceeds the velocity limit {:.6g} at t = {:.6g} s",
                            name_, L.joint, r * L.velocity_limit, L.velocity_limit, t));
        }
      }
    }
  }
}

void BulletPlant::finish(Metrics& metrics) {
  for (size_t j = 0; j < actuated_.size(); ++j) {
    const LinkData& L = links_[size_t(actuated_[j])];
    const LimitStats& s = limit_stats_[j];
    const std::string b = name_ + "." + L.joint + ".";
    if (L.effort_limit > 0.0) metrics.set(b + "effort_limited_time", s.effort_time, "s");
    if (L.velocity_limit > 0.0) {
      metrics.set(b + "over_velocity_limit_time", s.velocity_time, "s");
      metrics.set(b + "peak_speed_over_velocity_limit", s.peak_speed_ratio, "");
    }
  }
}

}  // namespace tvsim

namespace tvsim {

Vec3 BulletPlant::link_point_velocity(int link, const Vec3& point) const {
  const Kin& k = kin();
  Stage s(const_cast<BulletPlant&>(*this), k, time());
  return s.link_point_velocity(link, point);
}

Vec3 BulletPlant::link_angular_velocity(int link) const { return kin().w.at(size_t(link + 1)); }

}  // namespace tvsim

namespace tvsim {

std::string BulletPlant::velocity_at_clamp() const {
  bool any = false;  // the rates of the state (read back from the step) first
  for (int k = 0; k < nv_ && !any; ++k) any = std::abs(y_[nq_ + k]) >= clamp_;
  if (!any) return {};
  const double c = clamp_;
  const btScalar* v = mb_->getVelocityVector();  // 6 base (angular, linear; world), then joints
  if (floating_)
    for (int k = 0; k < 6; ++k)
      if (std::abs(v[k]) >= c)
        return fmt::format("body '{}': base {} velocity component {} = {:.6g}", name_, k < 3 ? "angular" : "linear",
                           "xyz"[k % 3], v[k]);
  for (size_t i = 0; i < links_.size(); ++i) {
    const LinkData& L = links_[i];
    for (int d = 0; d < L.ndof; ++d)
      if (std::abs(v[6 + L.vi + d]) >= c)
        return fmt::format("body '{}' joint '{}': rate {:.6g}", name_, L.joint, v[6 + L.vi + d]);
  }
  return {};
}

}  // namespace tvsim
