// BulletPlant, mass and momentum: the effectors' changes of a step and their momentum
// bookkeeping, link mass properties, and the composite, momentum and energy through the
// free functions of mass_state.h (mapped to the scene's base axes here).
#include "engine/physics/bullet_plant_internal.h"

namespace tvsim {

void BulletPlant::finish_step_now(double t, double dt) {
  if (building_) finalize_model();
  invalidate_caches();
  inertia_rate_effectors_.setZero();
  mass_changed_ = false;
  if (effectors_.empty()) return;
  changes_.clear();
  // The reservoirs' masses of the state the step ended in (what consumers read until the
  // next step is accepted).
  const PlantModel& pm = *model_;
  for (size_t r = 0; r < pm.reservoirs.size(); ++r) reservoir_mass_[r] = y_[pm.nq + pm.nv + pm.reservoirs[r].mass];
  for (size_t e = 0; e < effectors_.size(); ++e) {
    EffectorRun run = effector_run(e);
    effectors_[e]->after_step(t, dt, run, changes_);
  }
  for (std::string& m : changes_.events) events_.push_back(std::move(m));
  apply_changes(changes_, dt);
  for (size_t e = 0; e < effectors_.size(); ++e) {
    EffectorRun run = effector_run(e);
    effectors_[e]->observe(t, run);
  }
}

MassProperties BulletPlant::link_with_parts(size_t book) const {
  // The link's own mass properties and its parts, summed in the link frame (inertia about
  // the total COM, parallel axes).
  const PartBook& pb = part_books_[book];
  MassProperties out;
  out.mass = pb.own.mass;
  Vec3 mc = pb.own.mass * pb.own.com;
  for (const auto& p : pb.parts) { out.mass += p.mass; mc += p.mass * p.com; }
  out.com = mc / out.mass;
  auto shifted = [&](const MassProperties& p) {
    const Vec3 d = p.com - out.com;
    return Mat3(p.inertia + p.mass * (d.squaredNorm() * Mat3::Identity() - d * d.transpose()));
  };
  out.inertia = shifted(pb.own);
  for (const auto& p : pb.parts) out.inertia += shifted(p);
  out.inertia = 0.5 * (out.inertia + out.inertia.transpose());
  return out;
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
    const Vec3 w = link_angular_velocity(e.link);
    const Mat3 Iw = R * e.inertia * R.transpose();
    const Vec3 H = e.mass * x.cross(v) + Iw * w;
    ex_mass += e.mass;
    ex_mx += e.mass * x;
    ex_linear += e.mass * v;
    ex_angular += H;
    exhaust_total_.energy += 0.5 * (e.mass * v.squaredNorm() + w.dot(Iw * w));
  }
  exhaust_total_.mass += ex_mass;
  exhaust_total_.linear += ex_linear;
  exhaust_total_.angular += ex_angular;
  // Modes whose mass and geometry follow a continuum (StepChanges::Mode): their momentum
  // about the joint at the step's end, less what their exhaust takes, and what a unit of
  // mass joining them brings (docs/math.md, section 8).
  struct ModeBook { int link; double mass; Vec3 h, join; };
  std::vector<ModeBook> modes;
  for (const StepChanges::Mode& md : c.modes) {
    const MassProperties mp = link_mass_properties(md.link);
    ModeBook b{md.link, mp.mass, mode_momentum(md.link, mp.mass, mp.com, mp.inertia), Vec3::Zero()};
    for (const StepChanges::Exhaust& e : c.exhausts)
      if (e.link == md.link && e.mass > 0.0) {
        b.mass -= e.mass;
        b.h -= mode_momentum(md.link, e.mass, e.point, e.inertia);
      }
    const Vec3 xf = link_pose(md.from_link).apply(md.from_point);
    b.join = mode_momentum_joining(md.link, xf, link_point_velocity(md.from_link, md.from_point));
    modes.push_back(b);
  }
  if (c.masses.empty()) return;
  const Mat3 before = composite().inertia;
  // Momentum bookkeeping of the mass changes (floating bases; a fixed base takes any
  // reaction): what remains keeps the momentum before the changes less the exhaust's,
  // and the centre of mass of what remains is where the mass was.
  Momentum m0;
  double M0 = 0.0;
  if (model_->floating) { m0 = momentum(); M0 = composite().mass; }
  // Mass parts take their last values; then the last entry of each link is what it takes
  // (set_link_mass_properties keeps the scene frames, so the earlier ones would leave
  // nothing behind): a link with parts takes its own mass properties plus its parts.
  auto book_of = [&](int link) {
    for (size_t b = 0; b < part_books_.size(); ++b)
      if (part_books_[b].link == link) return int(b);
    return -1;
  };
  for (const StepChanges::Mass& m : c.masses) {
    const int b = book_of(m.link);
    if ((m.part >= 0) != (b >= 0))
      throw std::logic_error(fmt::format("body '{}' link {}: {}", model_->name, m.link,
                                         b >= 0 ? "has mass parts: an effector set its whole mass properties"
                                                : "an effector set a mass part it did not declare"));
    if (m.part >= 0) part_books_[size_t(b)].parts.at(size_t(m.part)) = m.mp;
  }
  for (size_t i = 0; i < c.masses.size(); ++i) {
    bool later = false;
    for (size_t j = i + 1; j < c.masses.size() && !later; ++j) later = c.masses[j].link == c.masses[i].link;
    if (later) continue;
    const int b = book_of(c.masses[i].link);
    set_link_mass_properties(c.masses[i].link, b >= 0 ? link_with_parts(size_t(b)) : c.masses[i].mp);
  }
  invalidate();
  // Each mode's momentum about its joint after the changes: mass that left it for the
  // rest of the plant took its share, mass that joined it brought its own.
  std::vector<Vec3> mode_target;
  for (const ModeBook& b : modes) {
    const double m1 = link_mass_properties(b.link).mass;
    mode_target.push_back(m1 <= b.mass ? Vec3(b.mass > 0.0 ? Vec3(b.h * (m1 / b.mass)) : Vec3::Zero())
                                       : Vec3(b.h + (m1 - b.mass) * b.join));
  }
  bool restore = false;
  Momentum target;
  if (model_->floating && mass_changed_) {
    const double M1 = composite().mass;
    // Mass that vanished without being declared as exhaust: keep the old behaviour
    // (velocities kept) rather than guess where it went.
    if (std::abs(M0 - ex_mass - M1) <= 1e-9 * M0) {
      restore = true;
      target.linear = m0.linear - ex_linear;
      target.com = (M0 * m0.com - ex_mx) / M1;
      const Vec3 H_origin = m0.angular + m0.com.cross(m0.linear) - ex_angular;
      target.angular = H_origin - target.com.cross(target.linear);
    }
  }
  // The modes' rates are relative to their parents, whose motion the momentum of the
  // whole sets: alternate until both hold (the error shrinks each round by about the
  // modes' share of the inertia).
  for (int it = 0; it < 100; ++it) {
    for (size_t k = 0; k < modes.size(); ++k) set_mode_momentum(modes[k].link, mode_target[k]);
    if (restore) restore_momentum(target);
    if (modes.empty() || !restore) break;
    double err = 0.0, scale = 0.0;
    for (size_t k = 0; k < modes.size(); ++k) {
      err = std::max(err, (mode_momentum(modes[k].link) - mode_target[k]).norm());
      scale = std::max(scale, mode_target[k].norm());
    }
    if (err <= 1e-15 * scale || err == 0.0) break;
  }
  invalidate();
  if (dt > 0) inertia_rate_effectors_ = (composite().inertia - before) / dt;
}

// ------------------------------------------------------------------ mass properties
MassProperties BulletPlant::link_mass_properties(int link) const {
  (void)model_->link(link);  // checks the index
  return masses_.properties(size_t(link + 1));
}

void BulletPlant::set_link_mass_properties(int link, const MassProperties& mp) {
  const PlantModel& pm = *model_;
  ++mass_gen_;
  const PlantLink& L = pm.link(link);
  const size_t b = size_t(link + 1);
  PrincipalAxes pa;
  std::string why;
  if (!(mp.mass > 0.0) || !principal_axes(mp.inertia, pa, &why))
    throw RunError("body '" + pm.name + "' link '" + L.name + "': invalid mass properties " + why);
  double* y = y_;
  const int nq = pm.nq;
  const Mat3 P_old = masses_.axes[b];
  const Vec3 c_old = masses_.com[b];
  mb_holds_written_ = mb_holds_y_ = false;  // new link geometry: the state is written again
  masses_.set(b, mp, pa.R, pa.moments);
  const Mat3& P = masses_.axes[b];
  mass_changed_ = true;
  if (link < 0) {
    configure_base();
    fixed_base_dirty_ = true;
    // A fixed base keeps its scene pose (not part of y); write_bullet_state places
    // Bullet's base frame from it and the new (com, P).
    if (pm.floating) {
      const Mat3 Rs = Quat(y[3], y[4], y[5], y[6]).normalized().toRotationMatrix() * P_old.transpose();
      const Vec3 shift = Rs * (mp.com - c_old);
      const Vec3 w(y[nq + 3], y[nq + 4], y[nq + 5]);
      for (int k = 0; k < 3; ++k) y[k] += shift[k];
      const Quat Q(Mat3(Rs * P));
      y[3] = Q.w(); y[4] = Q.x(); y[5] = Q.y(); y[6] = Q.z();
      const Vec3 dv = w.cross(shift);
      for (int k = 0; k < 3; ++k) y[nq + k] += dv[k];
    }
  } else {
    configure_link(link);
    if (L.type == JointType::Spherical) {
      // Keep the scene-frame joint rotation Qs = P qb P^T and the rate w_L = P w_B.
      double* q = y + L.qi;
      const Mat3 Qs = P_old * Quat(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix() * P_old.transpose();
      const Quat qb(Mat3(P.transpose() * Qs * P));
      q[0] = qb.w(); q[1] = qb.x(); q[2] = qb.y(); q[3] = qb.z();
      double* v = y + pm.joint_rate_offset() + L.vi;
      const Vec3 wb = P.transpose() * (P_old * Vec3(v[0], v[1], v[2]));
      for (int k = 0; k < 3; ++k) v[k] = wb[k];
    }
  }
  for (size_t i = 0; i < pm.links.size(); ++i)
    if (pm.links[i].parent == link) configure_link(int(i));
  invalidate();
}

MassProperties BulletPlant::composite_of(const Kin& k) const {
  const MassProperties w = composite_world(masses_.body, k);  // world axes
  const Mat3 Rs = k.R[0] * masses_.axes[0].transpose();        // world_R_scene base
  return {w.mass, w.com, Rs.transpose() * w.inertia * Rs};
}

MassProperties BulletPlant::composite() const { return composite_ref(); }

const MassProperties& BulletPlant::composite_ref() const {
  const Kin& k = kin();
  if (derived_.composite_gen != kin_gen_) { derived_.composite = composite_of(k); derived_.composite_gen = kin_gen_; }
  return derived_.composite;
}

// The base axes turn with the base (angular velocity W): d/dt (Rs^T Iw Rs) =
// Rs^T (dIw - [W]x Iw + Iw [W]x) Rs.
Mat3 BulletPlant::composite_rate_kinematic(const Kin& k) const {
  const Mat3 Iw = composite_world(masses_.body, k).inertia;
  const Mat3 dIw = composite_inertia_rate_world(masses_.body, k);
  const Mat3 Rs = k.R[0] * masses_.axes[0].transpose();
  const Mat3 W = skew(k.w[0]);
  return Rs.transpose() * (dIw - W * Iw + Iw * W) * Rs;
}

Mat3 BulletPlant::composite_inertia_rate() const {
  return composite_rate_kinematic(kin()) + inertia_rate_effectors_;
}

Vec3 BulletPlant::angular_momentum() const { return angular_momentum_ref(); }

const Vec3& BulletPlant::angular_momentum_ref() const {
  const Kin& k = kin();
  if (derived_.momentum_gen == kin_gen_) return derived_.angular_momentum;
  derived_.angular_momentum = tvsim::angular_momentum(masses_.body, k, composite_ref().com);
  Vec3 p_e = Vec3::Zero(), h_e = Vec3::Zero();  // the effectors' books, about the world origin
  if (effector_momentum(p_e, h_e)) derived_.angular_momentum += h_e - composite_ref().com.cross(p_e);
  derived_.momentum_gen = kin_gen_;
  return derived_.angular_momentum;
}

void BulletPlant::energies() const {
  const Kin& k = kin();
  if (derived_.energy_gen != kin_gen_) {
    const PlantModel& pm = *model_;
    const std::vector<BodyMass>& bm = masses_.body;
    double T = kinetic_energy(bm, k), U = 0.0;
    Vec3 P = tvsim::linear_momentum(bm, k);
    Vec3 p_e = Vec3::Zero(), h_e = Vec3::Zero();
    if (effector_momentum(p_e, h_e)) P += p_e;
    // A fixed base is welded to the world: its mass (1 kg unless the scene gives one) is not
    // part of the system, and its m g z would only add a constant.
    for (size_t b = pm.floating ? 0 : 1; b < bm.size(); ++b) U -= bm[b].mass * pm.gravity.dot(k.p[b]);
    // Kinetic energy of the rotor inertia (armature) and the joint springs' potential.
    for (size_t i = 0; i < pm.links.size(); ++i) {
      const PlantLink& L = pm.links[i];
      const double* qd = y_ + pm.joint_rate_offset() + L.vi;
      for (int d = 0; d < L.ndof; ++d) T += 0.5 * L.armature * qd[d] * qd[d];
    }
    U += joint_spring_potential();
    for (size_t e = 0; e < effectors_.size(); ++e) {
      const EffectorState st = effector_state(e);
      U += effectors_[e]->potential_energy(st);
      T += effectors_[e]->kinetic_energy(st);
    }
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
  for (size_t e = 0; e < effectors_.size(); ++e)
    if (effectors_[e]->truth(key, value, effector_state(e))) return true;
  // "M", "bias", "friction", "link<k>.I", "link<k>.d" (joint_space.h): probes the forward
  // dynamics and restores the state, hence the const_cast.
  return joint_space_truth(const_cast<BulletPlant&>(*this), key, value);
}

bool BulletPlant::effector_momentum(Vec3& linear, Vec3& angular) const {
  bool any = false;
  for (size_t e = 0; e < effectors_.size(); ++e) any = effectors_[e]->momentum(effector_state(e), linear, angular) || any;
  return any;
}

Vec3 BulletPlant::linear_momentum() const {
  energies();
  return derived_.linear_momentum;
}

Vec3 BulletPlant::effector_angular_momentum() const {
  Vec3 p = Vec3::Zero(), h = Vec3::Zero();
  effector_momentum(p, h);
  return h;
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
  if (!model_->floating) return;
  const int nq = model_->nq;
  const Momentum now = momentum();
  for (int c = 0; c < 3; ++c) y_[c] += target.com[c] - now.com[c];
  invalidate();
  const Kin& k = kin();
  const MassProperties c = composite_of(k);
  const Mat3 Rs = k.R[0] * masses_.axes[0].transpose();
  const Mat3 Iw = Rs * c.inertia * Rs.transpose();
  const Vec3 dw = Iw.ldlt().solve(Vec3(target.angular - now.angular));
  const Vec3 dv = (target.linear - now.linear) / c.mass - dw.cross(c.com - k.p[0]);
  for (int c = 0; c < 3; ++c) { y_[nq + c] += dv[c]; y_[nq + 3 + c] += dw[c]; }
  invalidate();
}

Vec3 BulletPlant::mode_momentum(int link, double mass, const Vec3& point, const Mat3& inertia) const {
  const PlantLink& L = model_->link(link);
  if (L.type == JointType::Prismatic) return Vec3(mass * joint_rate(link), 0.0, 0.0);
  if (L.type != JointType::Spherical)
    throw std::logic_error("BulletPlant: link '" + L.name + "' is a mode but has no spherical or prismatic joint");
  const Pose X = link_pose(link);
  const Mat3 R = X.q.toRotationMatrix();
  const Vec3 r = X.apply(point) - X.p;  // from the pivot (the link frame's origin)
  const Vec3 v = link_point_velocity(link, point) - link_point_velocity(link, Vec3::Zero());
  return mass * r.cross(v) + R * inertia * R.transpose() * link_angular_velocity(link);
}

Vec3 BulletPlant::mode_momentum(int link) const {
  const MassProperties mp = link_mass_properties(link);
  return mode_momentum(link, mp.mass, mp.com, mp.inertia);
}

Vec3 BulletPlant::mode_momentum_joining(int link, const Vec3& x, const Vec3& v) const {
  const PlantLink& L = model_->link(link);
  if (L.type == JointType::Prismatic) {
    // Relative to the parent's point where the mass is, along the axis.
    const Pose Xp = link_pose(L.parent);
    const Vec3 vp = link_point_velocity(L.parent, Xp.inverse().apply(x));
    return Vec3((v - vp).dot(link_pose(link).q * L.axis), 0.0, 0.0);
  }
  const Pose X = link_pose(link);
  return (x - X.p).cross(v - link_point_velocity(link, Vec3::Zero()));
}

void BulletPlant::set_mode_momentum(int link, const Vec3& h) {
  const PlantLink& L = model_->link(link);
  const MassProperties mp = link_mass_properties(link);
  double* v = y_ + model_->joint_rate_offset() + L.vi;
  if (L.type == JointType::Prismatic) {
    v[0] = h.x() / mp.mass;
  } else {
    // h = I_P w, I_P the link's inertia about the pivot (world axes), w its angular
    // velocity; the joint's rate is w less the parent's, in Bullet's link axes.
    const Pose X = link_pose(link);
    const Mat3 R = X.q.toRotationMatrix();
    const Mat3 IP = R * Mat3(mp.inertia + mp.mass * (mp.com.squaredNorm() * Mat3::Identity() - mp.com * mp.com.transpose())) *
                    R.transpose();
    const Vec3 w = IP.ldlt().solve(h);
    const Vec3 rel = masses_.axes[size_t(link + 1)].transpose() * (R.transpose() * (w - link_angular_velocity(L.parent)));
    for (int k = 0; k < 3; ++k) v[k] = rel[k];
  }
  invalidate();
}

double BulletPlant::joint_spring_potential() const {
  if (!model_->has_springs) return 0.0;
  double U = 0.0;
  for (size_t i = 0; i < model_->links.size(); ++i) {
    const PlantLink& L = model_->links[i];
    if (L.stiffness <= 0.0) continue;
    const double e = joint_position(int(i)) - L.spring_ref;
    U += 0.5 * L.stiffness * e * e;
  }
  return U;
}

}  // namespace tvsim
