#include "engine/physics/effectors/fuel_tank.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "tvsim/error.h"
#include "engine/physics/effectors/effectors.h"
#include "engine/spec/spec.h"

namespace tvsim {

namespace {

constexpr double kXi = 1.8412;          // first zero of J1': first antisymmetric cylinder mode
constexpr double kMinLinkMass = 1e-9;   // [kg] a drained slosh link keeps this (Bullet needs m > 0)
// The bob (pendulum) or the spring's mass is a small sphere of radius kBobRadius L (L the
// pendulum's length, or the tank's radius for a spring): inertia 2/5 m (kBobRadius L)^2
// about its centre (keeps Bullet's inertia positive; the pendulum's frequencies count it).
constexpr double kBobRadius = 0.1;
// A pendulum bob's own inertia about an axis across the rod over m L^2.
constexpr double kBobInertiaRatio = 0.4 * kBobRadius * kBobRadius;

struct TankGeometry {
  bool cylinder = false;
  double radius = 0, length = 0, density = 0, capacity = 0, m0 = 0;
};

TankGeometry read_geometry(const ElementSpec& el) {
  const ParamMap& p = el.params;
  TankGeometry g;
  const std::string shape = p.string("shape", "sphere");
  if (shape != "sphere" && shape != "cylinder") p.fail("shape", "expected sphere or cylinder, got '" + shape + "'");
  g.cylinder = shape == "cylinder";
  g.radius = p.positive("radius");
  if (g.cylinder) g.length = p.positive("length");
  else if (p.has("length")) p.fail("length", "only a cylinder tank has a length");
  g.density = p.positive("density");
  const double volume = g.cylinder ? M_PI * g.radius * g.radius * g.length : 4.0 / 3.0 * M_PI * std::pow(g.radius, 3);
  g.capacity = g.density * volume;
  if (p.has("fill_mass") == p.has("fill_fraction"))
    p.fail(p.has("fill_mass") ? "fill_fraction" : "fill_mass", "give exactly one of fill_mass [kg] and fill_fraction");
  if (p.has("fill_mass")) g.m0 = p.non_negative("fill_mass");
  else {
    const double f = p.non_negative("fill_fraction");
    if (f > 1.0) p.fail("fill_fraction", "must be in [0, 1]");
    g.m0 = f * g.capacity;
  }
  if (g.m0 > g.capacity * (1 + 1e-12))
    p.fail(p.has("fill_mass") ? "fill_mass" : "fill_fraction",
           fmt::format("{} kg does not fit: the tank holds {} kg", g.m0, g.capacity));
  return g;
}

}  // namespace

CylinderSlosh cylinder_first_mode(double R, double h) {
  CylinderSlosh c{};
  const double th = std::tanh(kXi * h / R);
  c.omega2_per_accel = kXi * th / R;
  c.mass_fraction = h > 0 ? std::min(0.9, 2.0 * th / (kXi * (kXi * kXi - 1.0) * h / R)) : 0.0;
  c.pendulum_length = R / (kXi * std::max(th, 1e-12));
  return c;
}

// ------------------------------------------------------------------ links for slosh modes
// Each <slosh> child of a <tank> becomes a link "<tank>_<slosh>" on the tank's link:
// a spherical joint at the pivot (pendulum, bob at length L along the settle axis) or a
// prismatic joint along `axis` (spring-mass-damper). Masses are placeholders here; the
// tank writes the real ones before the first step.
SceneSpec expand_slosh_links(const SceneSpec& in) {
  SceneSpec spec = in;
  for (const ElementSpec& el : in.elements) {
    if (el.kind != "tank") continue;
    MultibodySpec* mb = nullptr;
    for (auto& b : spec.bodies) if (b.name == el.body || (el.body.empty() && spec.bodies.size() == 1)) mb = &b;
    if (!mb) continue;  // the tank's factory reports it
    const ParamMap& p = el.params;
    const int parent = mb->link_index(el.link);
    if (parent == -2) throw InputError(el.loc, "tank", "body '" + mb->name + "' has no link '" + el.link + "'");
    Pose T;
    T.p = p.vec3("pos", Vec3::Zero());
    T.q = read_orientation(p);
    const TankGeometry g = read_geometry(el);
    Vec3 settle = p.vec3("settle_axis", Vec3(0, 0, -1));
    if (!(settle.norm() > 1e-12)) p.fail("settle_axis", "must not be zero");
    settle.normalize();
    for (const ElementSpec& c : el.children) {
      if (c.kind != "slosh") throw InputError(c.loc, c.kind, "a <tank> takes only <slosh> children");
      const ParamMap& q = c.params;
      const std::string type = q.string("type");
      if (type != "pendulum" && type != "spring") q.fail("type", "expected pendulum or spring, got '" + type + "'");
      if (c.name.empty()) throw InputError(c.loc, "slosh", "needs a name");
      LinkSpec L;
      L.name = el.name + "_" + c.name;
      if (mb->link_index(L.name) != -2) throw InputError(c.loc, "slosh", "link '" + L.name + "' already exists");
      L.parent = parent;
      L.loc = c.loc;
      L.joint.name = L.name;
      L.joint.loc = c.loc;
      L.joint.actuated = false;
      L.joint.origin.p = T.apply(q.vec3("pos", Vec3::Zero()));
      L.joint.origin.q = T.q;
      L.inertial.loc = c.loc;
      L.inertial.mass = 1.0;
      double len = 0.1;
      if (type == "pendulum") {
        L.joint.type = JointType::Spherical;
        if (q.has("length")) len = q.positive("length");
        else if (g.cylinder) len = cylinder_first_mode(g.radius, g.m0 / (g.density * M_PI * g.radius * g.radius)).pendulum_length;
        L.inertial.com = len * settle;
        if (q.has("angle0")) {
          const Vec3 a = q.vec3("angle0");
          if (a.norm() > 0) L.joint.q0_spherical = Quat(Eigen::AngleAxisd(a.norm(), a.normalized()));
        }
        L.joint.w0_spherical = q.vec3("w0", Vec3::Zero());
      } else {
        L.joint.type = JointType::Prismatic;
        Vec3 ax = q.vec3("axis", Vec3(1, 0, 0));
        if (!(ax.norm() > 1e-12)) q.fail("axis", "must not be zero");
        L.joint.axis = ax.normalized();
        L.joint.q0 = q.number("q0", 0.0);
        L.joint.qd0 = q.number("qd0", 0.0);
        len = g.radius;
      }
      const double rb = kBobRadius * len;  // the bob: a small sphere (keeps Bullet's inertia positive)
      L.inertial.inertia = Mat3::Identity() * (0.4 * rb * rb);
      mb->links.push_back(L);
    }
  }
  return spec;
}

// ------------------------------------------------------------------ FuelTank
FuelTank::FuelTank(std::string name, const ElementSpec& el, PlantBuild& plant, const PhysicsSpec& physics)
    : name_(std::move(name)), plant_(plant), gravity_(physics.gravity) {
  const ParamMap& p = el.params;
  if (!plant.floating_base()) throw InputError(el.loc, "tank", "needs a floating-base multibody");
  link_ = plant.link_index(el.link);
  if (link_ == -2) throw InputError(el.loc, "tank", "body '" + plant.name() + "' has no link '" + el.link + "'");
  T_.p = p.vec3("pos", Vec3::Zero());
  T_.q = read_orientation(p);
  const TankGeometry g = read_geometry(el);
  cylinder_ = g.cylinder; radius_ = g.radius; length_ = g.length; density_ = g.density;
  capacity_ = g.capacity; m0_ = g.m0;
  const std::string model = p.string("model", cylinder_ ? "uniform_burn_cylinder" : "constant_density_sphere");
  if (model == "constant_volume_sphere") model_ = TankModel::ConstantVolumeSphere;
  else if (model == "constant_density_sphere") model_ = TankModel::ConstantDensitySphere;
  else if (model == "uniform_burn_cylinder") model_ = TankModel::UniformBurnCylinder;
  else p.fail("model", "expected constant_volume_sphere, constant_density_sphere or uniform_burn_cylinder, got '" + model + "'");
  if ((model_ == TankModel::UniformBurnCylinder) != cylinder_)
    p.fail("model", "model '" + model + "' does not match the tank's shape");
  settle_ = p.vec3("settle_axis", Vec3(0, 0, -1)).normalized();
  min_accel_ = p.positive("min_accel", 1e-4);
  accel0_ = p.non_negative("accel0", 0.0);  // 0: what the loads give at the start (observe)
  const std::string ex = p.string("exhaust", "proportional");
  if (ex == "proportional") exhaust_ = Exhaust::Proportional;
  else if (ex == "losses") exhaust_ = Exhaust::Losses;
  else p.fail("exhaust", "expected proportional or losses, got '" + ex + "'");

  for (const ElementSpec& c : el.children) {
    const ParamMap& q = c.params;
    SloshMode m;
    m.name = c.name;
    m.type = q.string("type") == "pendulum" ? SloshMode::Type::Pendulum : SloshMode::Type::Spring;
    m.link = plant.link_index(name_ + "_" + c.name);
    if (m.link < 0) throw InputError(c.loc, "slosh", "its link was not created (is the tank inside a multibody?)");
    m.derived = q.boolean("derived", false);
    if (m.derived && !cylinder_) q.fail("derived", "derived slosh parameters need a cylinder tank (closed form of SP-106)");
    if (q.has("damping") && q.has("damping_ratio")) q.fail("damping_ratio", "give damping or damping_ratio, not both");
    if (q.has("damping_ratio")) {
      if (m.type != SloshMode::Type::Spring) q.fail("damping_ratio", "only for spring modes (pendulum: damping)");
      m.zeta = q.non_negative("damping_ratio");
    }
    const double c0 = q.non_negative("damping", 0.0);
    if (!m.derived) {
      m.fraction = q.number("mass_fraction");
      if (!(m.fraction > 0.0 && m.fraction < 1.0)) q.fail("mass_fraction", "must be in (0, 1)");
      if (m.type == SloshMode::Type::Pendulum) {
        m.length = q.positive("length");
      } else {
        if (q.has("stiffness") == q.has("frequency"))
          q.fail("stiffness", "give exactly one of stiffness [N/m] (at the initial slosh mass) and frequency [rad/s]");
        if (q.has("frequency")) m.omega2_given = std::pow(q.positive("frequency"), 2);
        else {
          const double m0 = m.fraction * m0_;
          if (!(m0 > 0)) q.fail("stiffness", "the tank starts empty: give frequency instead");
          m.omega2_given = q.positive("stiffness") / m0;
        }
      }
    } else if (m.type == SloshMode::Type::Pendulum) {
      (void)q.has("length");
      if (q.has("length")) q.fail("length", "a derived pendulum takes its length from the fill");
    }
    // read by expand_slosh_links
    (void)q.string("type");
    q.vec3("pos", Vec3::Zero());
    if (m.type == SloshMode::Type::Pendulum) { q.vec3("angle0", Vec3::Zero()); q.vec3("w0", Vec3::Zero()); }
    else { m.axis = q.vec3("axis", Vec3::UnitX()).normalized(); q.number("q0", 0.0); q.number("qd0", 0.0); }
    q.reject_unread();
    modes_.push_back(m);
    if (c0 > 0) {
      const double m_slosh = slosh_at(modes_.back(), m0_, accel0_).mass;
      if (!(m_slosh > 0)) q.fail("damping", "the tank starts empty: give damping_ratio instead");
      modes_.back().c_per_mass = c0 / m_slosh;
    }
  }
  p.reject_unread();

  // The rigid fuel is a mass part of the link (with every other tank's on it); the fuel
  // is a reservoir that thrusters, couples and pumps draw from.
  part_ = plant.mass_part(link_);
  plant.add_reservoir(name_, 0, 1, capacity_, el.loc);
}

void FuelTank::initial_discrete(double* d) const {
  d[kMassApplied] = m0_;
  d[kBurntApplied] = 0.0;
  d[kAccel] = accel0_;
  for (int k = 0; k < 3; ++k) d[kVPrev + k] = 0.0;
  d[kHaveVPrev] = 0.0;
  d[kDryReported] = 0.0;
  d[kStart] = 0.0;
}

void FuelTank::start_accel(double* d) const {
  if (accel0_ > 0.0 || modes_.empty()) return;  // the scene's; nothing reads it
  // Gravity accelerates every part alike: only the other forces move the liquid.
  d[kAccel] = plant_.external_force().norm() / plant_.composite().mass;
}

void FuelTank::observe(double t, EffectorRun& run) {
  (void)t;
  if (run.d[kStart] != 0.0) return;
  run.d[kStart] = 1.0;
  start_accel(run.d);
}

void FuelTank::commanded(double t, EffectorRun& run) {
  (void)t;
  if (run.d[kStart] == 1.0) start_accel(run.d);  // before the first step only
}

MassProperties FuelTank::rigid_fuel(double m) const {
  MassProperties mp;
  mp.mass = std::max(m, 0.0);
  mp.com = T_.p;
  Mat3 I = Mat3::Zero();
  switch (model_) {
    case TankModel::ConstantVolumeSphere: I = Mat3::Identity() * (0.4 * mp.mass * radius_ * radius_); break;
    case TankModel::ConstantDensitySphere: {
      const double r = std::cbrt(3.0 * mp.mass / (4.0 * M_PI * density_));
      I = Mat3::Identity() * (0.4 * mp.mass * r * r);
      break;
    }
    case TankModel::UniformBurnCylinder: {
      const double t = mp.mass * (radius_ * radius_ / 4.0 + length_ * length_ / 12.0);
      I = Vec3(t, t, 0.5 * mp.mass * radius_ * radius_).asDiagonal();
      break;
    }
  }
  const Mat3 R = T_.q.toRotationMatrix();
  mp.inertia = R * I * R.transpose();
  return mp;
}

SloshNow FuelTank::slosh_at(const SloshMode& s, double m, double accel_estimate) const {
  const double accel = std::max(accel_estimate, min_accel_);
  SloshNow n;
  if (s.derived) {
    const double h = m / (density_ * M_PI * radius_ * radius_);
    const CylinderSlosh c = cylinder_first_mode(radius_, h);
    n.mass = c.mass_fraction * m;
    n.omega2 = c.omega2_per_accel * accel;
    n.length = c.pendulum_length;
  } else {
    n.mass = s.fraction * m;
    n.omega2 = s.type == SloshMode::Type::Spring ? s.omega2_given : 0.0;
    n.length = s.length;
  }
  // k = m w^2: the frequency stays what the fill says while the mass drains.
  // (With the link's mass, floored at kMinLinkMass: a drained mode keeps oscillating
  // with a negligible mass instead of drifting freely.)
  const double ml = std::max(n.mass, kMinLinkMass);
  n.stiffness = s.type == SloshMode::Type::Spring ? ml * n.omega2 : 0.0;
  n.damping = s.zeta >= 0 ? 2.0 * s.zeta * ml * std::sqrt(n.omega2) : s.c_per_mass * ml;
  return n;
}

SloshNow FuelTank::slosh_at(size_t k, const double* d) const {
  return slosh_at(modes_.at(k), std::max(d[kMassApplied], 0.0), d[kAccel]);
}

void FuelTank::write_mass(double m, double accel, StepChanges& out) const {
  double slosh = 0.0;
  for (const SloshMode& s : modes_) {
    const SloshNow n = slosh_at(s, m, accel);
    const double ms = std::max(n.mass, kMinLinkMass);
    slosh += ms;
    MassProperties mp = plant_.link_mass_properties(s.link);
    const double rb = kBobRadius * (s.type == SloshMode::Type::Pendulum ? n.length : radius_);
    mp.mass = ms;
    if (s.type == SloshMode::Type::Pendulum) mp.com = n.length * settle_;
    mp.inertia = Mat3::Identity() * (0.4 * ms * rb * rb);
    out.set_mass_properties(s.link, mp);
  }
  out.set_mass_part(link_, part_, rigid_fuel(m - slosh));
}

void FuelTank::apply(StageState& s) {
  for (size_t k = 0; k < modes_.size(); ++k) {
    const SloshMode& m = modes_[k];
    if (m.type == SloshMode::Type::Spring) {
      const SloshNow n = slosh_at(k, s.d);
      s.add_joint_torque(m.link, -n.stiffness * s.joint_position(m.link) - n.damping * s.joint_rate(m.link));
    } else {
      const SloshNow n = slosh_at(k, s.d);
      if (!(n.damping > 0.0)) continue;
      // Damp the swing only (relative rate across the rod), as an internal torque pair.
      const Pose X = s.link_pose(m.link);
      const Vec3 rod = (X.q * settle_).normalized();
      Vec3 wr = s.link_angular_velocity(m.link) - s.link_angular_velocity(link_);
      wr -= rod * rod.dot(wr);
      const Vec3 tq = -n.damping * wr;
      s.add_torque(m.link, tq);
      s.add_torque(link_, -tq);
    }
  }
}

void FuelTank::after_step(double t, double dt, EffectorRun& run, StepChanges& out) {
  const double* x = run.x;
  double* d = run.d;
  // Acceleration that is not gravity, of the system's centre of mass (for derived modes).
  const Vec3 v = plant_.linear_momentum() / plant_.composite().mass;
  const Vec3 v_prev(d[kVPrev], d[kVPrev + 1], d[kVPrev + 2]);
  if (d[kHaveVPrev] != 0.0 && dt > 0) d[kAccel] = ((v - v_prev) / dt - gravity_).norm();
  for (int k = 0; k < 3; ++k) d[kVPrev + k] = v[k];
  d[kHaveVPrev] = 1.0;
  if (dt > 0) d[kStart] = 2.0;
  const double burnt = x[1] - d[kBurntApplied];
  d[kBurntApplied] = x[1];
  // Burnt mass leaves now (from the fuel as it was); transferred mass stays in the craft.
  const double m = std::max(x[0], 0.0);
  if (burnt > 0.0) declare_exhaust(d[kMassApplied], m, burnt, out);
  write_mass(m, d[kAccel], out);
  // Derived modes change mass and length with the fill: the engine keeps their momentum
  // about the joint (what the exhaust and the mass they give up take aside); mass they
  // gain comes from the rigid fuel at the tank's centre.
  if (m != d[kMassApplied])
    for (const SloshMode& s : modes_)
      if (s.derived) out.keep_mode_momentum(s.link, link_, T_.p);
  d[kMassApplied] = m;
  if (d[kDryReported] == 0.0 && x[0] <= 1e-12 * std::max(capacity_, 1.0) && m0_ > 0) {
    d[kDryReported] = 1.0;
    out.event(fmt::format("tank '{}' ran dry at t = {:.6f} s", name_, t));
  }
}

// The burnt mass leaves from every part of the fuel in proportion to the part's mass:
// from each slosh mode's bob (at its centre of mass, with its share of the bob's
// inertia) and from the rigid fuel at the tank's centre, taking the rigid model's outer
// part (the inertia of the rigid fuel before less after). For modes of given mass
// fraction this is exactly the mass each part loses, and the engine's momentum
// bookkeeping changes nothing; for derived modes (whose mass fraction and length follow
// the fill) the rest of the change is internal and the engine keeps the momentum.
//
// With exhaust="losses" the burnt mass leaves first from what each slosh mode loses as the
// fill goes from m_old to m_new (at most what it held, in scene order, until the burnt
// mass is used up), each with its bob's velocity; the rest from the rigid fuel. For modes
// of given mass fraction both ways are the same.
void FuelTank::declare_exhaust(double m_old, double m_new, double burnt, StepChanges& out) const {
  if (!(m_old > 0.0)) return;
  burnt = std::min(burnt, m_old);
  const double f = burnt / m_old;
  double slosh = 0.0, left = burnt;
  for (const SloshMode& s : modes_) {
    const MassProperties mp = plant_.link_mass_properties(s.link);
    slosh += mp.mass;
    double out_mass = f * mp.mass;
    if (exhaust_ == Exhaust::Losses) {
      const double lost = mp.mass - std::max(slosh_at(s, m_new, 0.0).mass, kMinLinkMass);
      out_mass = std::clamp(lost, 0.0, left);
    }
    left -= out_mass;
    out.exhaust(s.link, out_mass, mp.com, (mp.mass > 0 ? out_mass / mp.mass : 0.0) * mp.inertia);
  }
  const double rigid_old = std::max(m_old - slosh, 0.0);
  const double rigid_out = exhaust_ == Exhaust::Losses ? std::clamp(left, 0.0, rigid_old) : f * rigid_old;
  const Mat3 dI = rigid_fuel(rigid_old).inertia - rigid_fuel(rigid_old - rigid_out).inertia;
  out.exhaust(link_, rigid_out, T_.p, dI);
}

double FuelTank::fixed_hub_frequency(size_t k, const double* d) const {
  const SloshMode& s = modes_.at(k);
  const SloshNow n = slosh_at(k, d);
  // Pendulum: (m L^2 + I_b) w^2 = m a L, I_b = kBobInertiaRatio m L^2 the bob's own inertia.
  return s.type == SloshMode::Type::Spring
             ? std::sqrt(n.omega2)
             : std::sqrt(std::max(d[kAccel], min_accel_) / n.length / (1.0 + kBobInertiaRatio));
}

std::vector<double> FuelTank::coupled_frequencies(size_t k, const double* d) const {
  const SloshMode& s = modes_.at(k);
  const SloshNow n = slosh_at(k, d);
  const double w2 = std::pow(fixed_hub_frequency(k, d), 2);
  const double m1 = std::max(n.mass, kMinLinkMass);
  const MassProperties all = plant_.composite();  // COM in world, inertia in base axes
  const Mat3 Rb = plant_.base_pose().q.toRotationMatrix();
  const Mat3 J = Rb * all.inertia * Rb.transpose();
  const Pose X = plant_.link_pose(s.link);
  const bool pendulum = s.type == SloshMode::Type::Pendulum;
  const Vec3 bob = pendulum ? X.apply(n.length * settle_) : X.p;
  const double rb = kBobRadius * (pendulum ? n.length : radius_);
  auto shift = [](const Vec3& d) { return Mat3(d.squaredNorm() * Mat3::Identity() - d * d.transpose()); };
  const double Mr = all.mass - m1;
  const Vec3 cr = (all.mass * all.com - m1 * bob) / Mr;
  const Mat3 Jr = J - (0.4 * m1 * rb * rb * Mat3::Identity() + m1 * shift(bob - all.com)) - Mr * shift(cr - all.com);
  const Vec3 r = (pendulum ? X.p : bob) - cr;
  Mat3 S;  // [r]x
  S << 0.0, -r.z(), r.y(), r.z(), 0.0, -r.x(), -r.y(), r.x(), 0.0;
  const Mat3 C = Mat3::Identity() / Mr + S.transpose() * Jr.inverse() * S;
  std::vector<double> out;
  if (!pendulum) {
    const Vec3 a = X.q * s.axis;
    out.push_back(std::sqrt(w2 * (1.0 + m1 * a.dot(C * a))));
    return out;
  }
  const Vec3 rod = (X.q * settle_).normalized();
  const Vec3 d1 = rod.unitOrthogonal(), d2 = rod.cross(d1);
  Eigen::Matrix<double, 3, 2> D;
  D << d1, d2;
  const Eigen::Matrix2d A = Eigen::Matrix2d::Identity() + m1 * D.transpose() * C * D;
  const Eigen::Vector2d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(A).eigenvalues();  // ascending
  // With the bob's own inertia I_b = e m1 L^2 (fuel_tank.h): omega^2 = (a / L) / (e + 1 / lambda),
  // lambda the eigenvalues of A; w2 = (a / L) / (1 + e).
  const double e = kBobInertiaRatio, aL = w2 * (1.0 + e);
  out.push_back(std::sqrt(aL / (e + 1.0 / ev[0])));
  out.push_back(std::sqrt(aL / (e + 1.0 / ev[1])));
  return out;
}

double FuelTank::slosh_potential(const EffectorState& st) const {
  double e = 0.0;
  for (size_t k = 0; k < modes_.size(); ++k)
    if (modes_[k].type == SloshMode::Type::Spring) {
      const double q = plant_.joint_position(modes_[k].link);
      e += 0.5 * slosh_at(k, st.d).stiffness * q * q;
    }
  return e;
}

void FuelTank::declare_channels(Channels& ch, const std::function<EffectorState()>& now) {
  const std::string b = plant_.name() + "." + name_ + ".";
  const ElementKind& T = element_kind("tank");
  const ElementKind& S = element_kind("slosh");
  add_channel(ch, T, "mass", b + "mass", [now] { return now().x[0]; });
  add_channel(ch, T, "burnt", b + "burnt", [now] { return now().x[1]; });
  for (size_t k = 0; k < modes_.size(); ++k) {
    const SloshMode& s = modes_[k];
    const std::string m = b + s.name + ".";
    add_channel(ch, S, "mass", m + "mass", [this, now, k] { return slosh_at(k, now().d).mass; });
    if (s.type == SloshMode::Type::Spring)
      add_channel(ch, S, "k", m + "k", [this, now, k] { return slosh_at(k, now().d).stiffness; });
    else
      add_channel(ch, S, "length", m + "length", [this, now, k] { return slosh_at(k, now().d).length; });
    add_channel(ch, S, "omega_fixed_hub", m + "omega_fixed_hub", [this, now, k] { return fixed_hub_frequency(k, now().d); });
    add_channel(ch, S, "omega_coupled", m + "omega_coupled", [this, now, k] { return coupled_frequencies(k, now().d).front(); });
    if (s.type == SloshMode::Type::Pendulum)
      add_channel(ch, S, "omega_coupled_2", m + "omega_coupled_2",
                  [this, now, k] { return coupled_frequencies(k, now().d).back(); });
  }
}

std::string FuelTank::check_finite(const double* x) const {
  if (!std::isfinite(x[0])) return "fuel mass is not finite";
  if (x[0] < -1e-9 * std::max(capacity_, 1.0)) return fmt::format("fuel mass {} kg is negative", x[0]);
  return {};
}

void FuelTank::drawables(Drawables& out, const EffectorState& st) const {
  const Pose X = plant_.link_pose(link_) * T_;
  Drawables::Container c;
  c.name = plant_.name() + "." + name_;
  c.shape = cylinder_ ? Drawables::Container::Shape::Cylinder : Drawables::Container::Shape::Sphere;
  c.pose = X;
  c.radius = radius_;
  c.length = length_;
  c.fill = capacity_ > 0 ? std::clamp(st.x[0] / capacity_, 0.0, 1.0) : 0.0;
  c.up = -(X.q * settle_).normalized();
  out.containers.push_back(c);
  for (size_t k = 0; k < modes_.size(); ++k) {
    const SloshMode& s = modes_[k];
    const SloshNow n = slosh_at(k, st.d);
    Drawables::Mass m;
    m.name = c.name + "." + s.name;
    const Pose L = plant_.link_pose(s.link);
    m.mass = n.mass;
    m.radius = std::cbrt(3.0 * std::max(n.mass, 0.0) / (4.0 * M_PI * density_));
    if (s.type == SloshMode::Type::Pendulum) {
      m.anchor = L.p;
      m.position = L.apply(n.length * settle_);
    } else {
      m.position = L.p;
      const JointSpec& j = plant_.spec().links[size_t(s.link)].joint;
      m.anchor = plant_.link_pose(link_).apply(j.origin.p);
    }
    out.masses.push_back(m);
  }
}

std::unique_ptr<Effector> make_fuel_tank(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant) {
  if (el.name.empty()) throw InputError(el.loc, "tank", "needs a name");
  auto t = std::make_unique<FuelTank>(el.name, el, plant, spec.physics);
  return t;
}

}  // namespace tvsim
