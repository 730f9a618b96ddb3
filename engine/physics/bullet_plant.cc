// BulletPlant, the build: the const model (PlantModel, from the scene's links and joints)
// and the initial mass state, their Bullet geometry, the effectors and loads that complete
// the model, the held commands.
#include "engine/physics/bullet_plant_internal.h"

namespace tvsim {

// ------------------------------------------------------------------ construction
BulletPlant::BulletPlant(const MultibodySpec& spec, const PhysicsSpec& physics)
    : building_(std::make_shared<PlantModel>(spec, physics)), model_(building_),
      seed_(physics.seed), stage_kin_(std::make_unique<Kin>()), kin_(std::make_unique<Kin>()),
      scratch_(std::make_unique<Scratch>()) {
  const PlantModel& pm = *model_;
  const int n = int(pm.links.size());
  const int nq = pm.nq;
  // The mass state: each body's mass properties from the scene, with principal axes.
  auto principal = [&](const InertialSpec& in, const PlantLink& L, const std::string& what, bool may_be_massless) {
    const MassProperties mp{in.mass, in.com, in.inertia};
    // A massless frame (a link between two joints of one imported body, a fixed base
    // without an inertial): no inertia, Bullet's articulated inertia comes from beyond it.
    if (may_be_massless && mp.mass == 0.0 && mp.inertia.isZero(0.0)) {
      masses_.push_back(mp, Mat3::Identity(), Vec3::Zero());
      return;
    }
    if (!(mp.mass > 0.0)) throw InputError(L.loc, "inertial", "mass of " + what + " must be > 0");
    PrincipalAxes pa;
    std::string why;
    if (!principal_axes(mp.inertia, pa, &why))
      throw InputError(L.loc, "inertial", "inertia of " + what + ": " + why);
    masses_.push_back(mp, pa.R, pa.moments);
  };
  principal(spec.base_inertial, pm.base, "the base of '" + pm.name + "'", !pm.floating);
  for (int i = 0; i < n; ++i)
    principal(spec.links[size_t(i)].inertial, pm.links[size_t(i)], "link '" + pm.links[size_t(i)].name + "'", true);
  joint_modes_.resize(pm.event_joints.size());

  const std::vector<BodyMass>& bm = masses_.body;
  mb_ = std::make_unique<btMultiBody>(n, bm[0].mass, to_bt(bm[0].moments), !pm.floating, false);
  for (int i = 0; i < n; ++i) {
    const PlantLink& L = pm.links[size_t(i)];
    const BodyMass& b = bm[size_t(i + 1)];
    const btQuaternion qi(0, 0, 0, 1);
    const btVector3 z(0, 0, 0), ax(0, 0, 1);
    switch (L.type) {
      case JointType::Revolute: mb_->setupRevolute(i, b.mass, to_bt(b.moments), L.parent, qi, ax, z, z, true); break;
      case JointType::Prismatic: mb_->setupPrismatic(i, b.mass, to_bt(b.moments), L.parent, qi, ax, z, z, true); break;
      case JointType::Spherical: mb_->setupSpherical(i, b.mass, to_bt(b.moments), L.parent, qi, z, z, true); break;
      case JointType::Fixed: mb_->setupFixed(i, b.mass, to_bt(b.moments), L.parent, qi, z, z); break;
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
  tau_cmd_ = VecX::Zero(int(pm.actuated.size()));
  tau_applied_ = tau_cmd_;
  limit_stats_.resize(pm.actuated.size());
  kin_->resize(size_t(n + 1));
  stage_kin_->resize(size_t(n + 1));

  // Initial state from the scene.
  std::vector<double> y(size_t(state_size()), 0.0);
  if (pm.floating) {
    const Pose& X = spec.base_pose;
    const Mat3 Rs = X.q.normalized().toRotationMatrix();
    const Vec3 wW = Rs * spec.base_angular_velocity;
    const Vec3 p = X.p + Rs * masses_.com[0];
    const Quat Q(Mat3(Rs * masses_.axes[0]));
    const Vec3 v = spec.base_linear_velocity + wW.cross(Rs * masses_.com[0]);
    y[0] = p.x(); y[1] = p.y(); y[2] = p.z();
    y[3] = Q.w(); y[4] = Q.x(); y[5] = Q.y(); y[6] = Q.z();
    for (int k = 0; k < 3; ++k) { y[size_t(nq + k)] = v[k]; y[size_t(nq + 3 + k)] = wW[k]; }
  } else {
    fixed_base_pose_ = spec.base_pose;
    fixed_base_pose_.q.normalize();
  }
  for (int i = 0; i < n; ++i) {
    const PlantLink& L = pm.links[size_t(i)];
    const Mat3& P = masses_.axes[size_t(i + 1)];
    const JointSpec& js = spec.links[size_t(i)].joint;
    double* yq = y.data() + L.qi;
    double* yv = y.data() + pm.joint_rate_offset() + L.vi;
    if (L.nqv == 1) { yq[0] = js.q0; yv[0] = js.qd0; }
    if (L.type == JointType::Spherical) {
      const Quat qb(Mat3(P.transpose() * js.q0_spherical.normalized().toRotationMatrix() * P));
      yq[0] = qb.w(); yq[1] = qb.x(); yq[2] = qb.y(); yq[3] = qb.z();
      const Vec3 wb = P.transpose() * js.w0_spherical;
      for (int k = 0; k < 3; ++k) yv[k] = wb[k];
    }
  }
  own_y_ = std::move(y);
  y_ = own_y_.data();
  written_.assign(size_t(pm.nq + pm.nv), 0.0);
  write_bullet_state(y_);
}

BulletPlant::~BulletPlant() = default;

PlantModel& BulletPlant::building(const char* what) {
  if (!building_)
    throw std::logic_error(std::string("BulletPlant::") + what + " after the model was complete (the state was bound "
                           "to a world or a step finished)");
  return *building_;
}

void BulletPlant::configure_base() {
  mb_->setBaseMass(masses_.body[0].mass);
  mb_->setBaseInertia(to_bt(masses_.body[0].moments));
}

// Bullet's geometry of link i from the scene (see the header: B = L * (com, P)).
void BulletPlant::configure_link(int i) {
  const PlantLink& L = model_->links[size_t(i)];
  const size_t b = size_t(i + 1), pb = size_t(L.parent + 1);
  const Mat3& P = masses_.axes[b];
  const Mat3& Pp = masses_.axes[pb];
  btMultibodyLink& bl = mb_->getLink(i);
  const Mat3 Rj = L.origin.q.normalized().toRotationMatrix();
  const Mat3 zero_R = P.transpose() * Rj.transpose() * Pp;  // this_R_parent at q = 0 (B frames)
  bl.m_mass = masses_.body[b].mass;
  bl.m_inertiaLocal = to_bt(masses_.body[b].moments);
  bl.m_zeroRotParentToThis = to_bt(Quat(zero_R).normalized());
  bl.m_eVector = to_bt(Vec3(Pp.transpose() * (L.origin.p - masses_.com[pb])));  // parent COM -> pivot, parent B
  const Vec3 d = P.transpose() * masses_.com[b];                                // pivot -> COM, this B
  bl.m_dVector = to_bt(d);
  const Vec3 a = P.transpose() * L.axis;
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
  PlantModel& pm = building("add_effector");
  pm.effector_elements.emplace_back(std::move(loc), std::move(kind));
  const int m = e->state_size();
  std::vector<double> x0(size_t(std::max(m, 0)), 0.0);
  if (m > 0) e->initial_state(x0.data());
  pm.effector_offset.push_back(pm.ne);
  own_y_.insert(own_y_.end(), x0.begin(), x0.end());
  y_ = own_y_.data();
  pm.ne += m;
  const int nd = e->discrete_size();
  pm.effector_discrete.push_back(pm.nd);
  discrete_.resize(size_t(pm.nd + std::max(nd, 0)), 0.0);
  if (nd > 0) e->initial_discrete(discrete_.data() + pm.nd);
  pm.nd += std::max(nd, 0);
  pm.effector_record.push_back(pm.nr);
  pm.nr += std::max(e->record_size(), 0);
  records_.assign(size_t(pm.nr), 0.0);
  // The reservoirs the factory declared: their initial masses from the initial state.
  for (size_t r = reservoir_mass_.size(); r < pm.reservoirs.size(); ++r)
    reservoir_mass_.push_back(own_y_[size_t(pm.nq + pm.nv + pm.reservoirs[r].mass)]);
  effectors_.push_back(std::move(e));
  scratch_->effector_dx.assign(size_t(pm.ne), 0.0);
}

EffectorState BulletPlant::effector_state(size_t e) const {
  const PlantModel& pm = *model_;
  return {y_ + pm.nq + pm.nv + pm.effector_offset.at(e), discrete_.data() + pm.effector_discrete.at(e),
          records_.data() + pm.effector_record.at(e)};
}

EffectorState BulletPlant::effector_state(const Effector& e) const {
  for (size_t i = 0; i < effectors_.size(); ++i)
    if (effectors_[i].get() == &e) return effector_state(i);
  throw std::logic_error("BulletPlant::effector_state: effector '" + e.name() + "' is not on body '" + name() + "'");
}

EffectorRun BulletPlant::effector_run(size_t e) {
  const PlantModel& pm = *model_;
  return EffectorRun(y_ + pm.nq + pm.nv + pm.effector_offset[e], discrete_.data() + pm.effector_discrete[e], &rngs_);
}

void BulletPlant::finalize_model() {
  if (!building_) return;
  PlantModel& pm = *building_;
  for (auto& ref : pm.reservoir_refs) {
    for (size_t r = 0; r < pm.reservoirs.size() && ref.index < 0; ++r)
      if (pm.reservoirs[r].name == ref.name) ref.index = int(r);
    if (ref.index < 0) throw InputError(ref.loc, ref.element, "no tank named '" + ref.name + "' on body '" + pm.name + "'");
  }
  for (auto& e : effectors_) e->connect(*this);
  building_.reset();
}

// ------------------------------------------------------------------ the build face
void BulletPlant::initial_mass(int link, const MassProperties& mp) {
  (void)building("initial_mass");
  set_link_mass_properties(link, mp);
}

void BulletPlant::initial_joint(int link, double q, double qd) {
  (void)building("initial_joint");
  set_joint(link, q, qd);
}

int BulletPlant::mass_part(int link, const MassProperties& initial) {
  (void)building("mass_part");
  (void)model_->link(link);  // checks the index
  size_t b = 0;
  while (b < part_books_.size() && part_books_[b].link != link) ++b;
  if (b == part_books_.size()) part_books_.push_back({link, link_mass_properties(link), {}});
  part_books_[b].parts.push_back(initial);
  // A part with mass or inertia changes the link now (a part without waits for its first set).
  if (initial.mass > 0.0 || !initial.inertia.isZero(0.0)) set_link_mass_properties(link, link_with_parts(b));
  return int(part_books_[b].parts.size()) - 1;
}

int BulletPlant::add_reservoir(const std::string& name, int mass_state, int burnt_state, double capacity,
                               const SourceLoc& loc) {
  PlantModel& pm = building("add_reservoir");
  for (const auto& r : pm.reservoirs)
    if (r.name == name) throw InputError(loc, "tank", "body '" + pm.name + "' has a tank named '" + name + "' already");
  PlantModel::Reservoir r;
  r.name = name;
  r.effector = int(effectors_.size());  // the effector being built
  r.mass = pm.ne + mass_state;
  r.burnt = pm.ne + burnt_state;
  r.capacity = capacity;
  r.loc = loc;
  pm.reservoirs.push_back(r);
  // Its holder is the next effector added; a reference to it resolves at once.
  pm.reservoir_refs.push_back({name, loc, "tank", int(pm.reservoirs.size()) - 1});
  return int(pm.reservoir_refs.size()) - 1;
}

int BulletPlant::reservoir(const std::string& name, const SourceLoc& loc, const std::string& element) {
  PlantModel& pm = building("reservoir");
  pm.reservoir_refs.push_back({name, loc, element, -1});
  return int(pm.reservoir_refs.size()) - 1;
}

int BulletPlant::burn(int reservoir) {
  PlantModel& pm = building("burn");
  pm.flows.push_back({reservoir, -1});
  return int(pm.flows.size()) - 1;
}

int BulletPlant::transfer(int from, int to) {
  PlantModel& pm = building("transfer");
  pm.flows.push_back({from, to});
  return int(pm.flows.size()) - 1;
}

int BulletPlant::random_stream(const std::string& name) {
  (void)building("random_stream");
  rngs_.emplace_back(stream_seed(seed_, name));
  return int(rngs_.size()) - 1;
}

// ------------------------------------------------------------------ the view's reads
double BulletPlant::reservoir_mass(int r) const {
  const int i = model_->reservoir_refs.at(size_t(r)).index;
  if (i < 0) throw std::logic_error("BulletPlant::reservoir_mass: reservoir '" + model_->reservoir_refs[size_t(r)].name +
                                    "' is not resolved before the model is complete");
  return reservoir_mass_[size_t(i)];
}

double BulletPlant::reservoir_capacity(int r) const {
  const int i = model_->reservoir_refs.at(size_t(r)).index;
  return i < 0 ? 0.0 : model_->reservoirs[size_t(i)].capacity;
}

const std::string& BulletPlant::reservoir_name(int r) const { return model_->reservoir_refs.at(size_t(r)).name; }

JointSpaceDynamics BulletPlant::joint_space() const {
  // Probes the forward dynamics and restores the state (joint_space.h), hence the const_cast.
  return joint_space_dynamics(const_cast<BulletPlant&>(*this));
}

void BulletPlant::add_load(const Load& load) { building("add_load").loads.push_back(load); }

void BulletPlant::make_stop_constraints(std::vector<std::unique_ptr<btMultiBodyConstraint>>& out) {
  for (const Stop& st : model_->stops)
    out.push_back(make_joint_stop_constraint(mb_.get(), st.link, st.lower, st.upper, 0.0));  // restitution: impact()
}

Pose BulletPlant::bullet_frame_in_link(int link) const {
  (void)model_->link(link);  // checks the index
  const size_t b = size_t(link + 1);
  return {masses_.com[b], Quat(masses_.axes[b]).normalized()};
}

}  // namespace tvsim
