// <outflow name="pour" link="l2" R="0.05" H="0.2" spout_area="1e-4" Cd="0.6" rho="1000"
//          h0="0.12" pos="0.5 0 0" axis="0 0 1"/>: a cylindrical container on a link whose
// liquid leaves through a spout at the rim by Torricelli's law, driven by the fill height
// and the container's tilt (the law and its assumptions: engine/core/torricelli.h,
// TorricelliContainer, shared with the analytic twin "pouring_arm"). `pos` is the centre
// of the container's bottom and `axis` its axis (towards the open top), link frame.
// State: the fill height h [m], integrated with the multibody (RK4 stages see the stage's
// tilt). After every step the link's mass, centre of mass and inertia become the dry
// link's (as in the scene) plus the liquid's (StepChanges::set_mass_properties).
// Discrete state: the fill height and cos(tilt) of the last accepted step.
// Channels: <body>.<name>.mass [kg], .h [m], .head [m], .flow [m^3/s]. Truth:
// "payload.mass", "payload.h". Metrics: <name>.poured [kg], <name>.mass_final [kg].
#include <algorithm>
#include <cmath>

#include "engine/core/torricelli.h"
#include "tvsim/error.h"
#include "engine/physics/effectors/effectors.h"

namespace tvsim {

namespace {

class Outflow final : public Effector {
 public:
  Outflow(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant) : plant_(plant) {
    const ParamMap& p = el.params;
    name_ = el.name.empty() ? "outflow" : el.name;
    link_ = plant.link_index(el.link);
    if (el.link.empty() || link_ < -1) throw InputError(el.loc, "outflow", "needs link= naming the container's link");
    c_.R = p.positive("R", c_.R);
    c_.H = p.positive("H", c_.H);
    c_.spout_area = p.positive("spout_area", c_.spout_area);
    c_.Cd = p.positive("Cd", c_.Cd);
    c_.rho = p.positive("rho", c_.rho);
    h0_ = p.non_negative("h0", 0.5 * c_.H);
    if (h0_ > c_.H) p.fail("h0", "the initial fill must not exceed the container's height H");
    pos_ = p.vec3("pos", Vec3::Zero());
    axis_ = p.vec3("axis", Vec3::UnitZ());
    if (!(axis_.norm() > 1e-12)) p.fail("axis", "must not be zero");
    axis_.normalize();
    p.reject_unread();
    const double gn = spec.physics.gravity.norm();
    g_ = gn;
    up_ = gn > 0.0 ? Vec3(-spec.physics.gravity / gn) : Vec3::UnitZ();
    dry_ = plant.link_mass_properties(link_);
    plant.initial_mass(link_, with_liquid(h0_));
  }

  const std::string& name() const override { return name_; }
  int state_size() const override { return 1; }
  void initial_state(double* x) const override { x[0] = h0_; }
  enum { kH, kCosTilt, kDiscrete };
  int discrete_size() const override { return kDiscrete; }
  void initial_discrete(double* d) const override { d[kH] = h0_; d[kCosTilt] = 1.0; }

  void apply(StageState& s) override {
    const double ct = (s.link_pose(link_).q * axis_).dot(up_);
    s.dx[0] = c_.dh_dt(s.x[0], ct, g_);
  }

  void after_step(double, double, EffectorRun& run, StepChanges& out) override {
    run.d[kH] = run.x[0];
    run.d[kCosTilt] = (plant_.link_pose(link_).q * axis_).dot(up_);
    out.set_mass_properties(link_, with_liquid(run.d[kH]));
  }

  void declare_channels(Channels& ch, const std::function<EffectorState()>& now) override {
    const std::string b = plant_.name() + "." + name_ + ".";
    const ElementKind& K = element_kind("outflow");
    add_channel(ch, K, "mass", b + "mass", [this, now] { return c_.mass(now().d[kH]); });
    add_channel(ch, K, "h", b + "h", [now] { return now().d[kH]; });
    add_channel(ch, K, "head", b + "head", [this, now] { const double* d = now().d; return c_.head(d[kH], d[kCosTilt]); });
    add_channel(ch, K, "flow", b + "flow", [this, now] { const double* d = now().d; return c_.flow(d[kH], d[kCosTilt], g_); });
  }

  bool truth(std::string_view key, VecX& v, const EffectorState& st) const override {
    const double h = st.d[kH];
    if (key == "payload.mass" || key == name_ + ".mass") { v = VecX::Constant(1, c_.mass(h)); return true; }
    if (key == "payload.h") { v = VecX::Constant(1, h); return true; }
    return false;
  }

  std::string check_finite(const double* x) const override {
    return std::isfinite(x[0]) ? std::string() : std::string("fill height is not finite");
  }

  // The cup with its liquid, and while it pours the jet from the lowest point of the rim:
  // leaving along the axis at Torricelli's speed v0 = sqrt(2 g head), falling freely; its
  // radius follows continuity, r = sqrt(Q / (pi |v|)) (at the rim: the contracted spout).
  void drawables(Drawables& out, const EffectorState& st) const override {
    const double h = st.d[kH], cos_tilt = st.d[kCosTilt];
    const Pose X = plant_.link_pose(link_);
    const Vec3 a = X.q * axis_;
    Drawables::Container c;
    c.name = plant_.name() + "." + name_;
    c.shape = Drawables::Container::Shape::Cylinder;
    c.pose.p = X.apply(pos_ + 0.5 * c_.H * axis_);
    c.pose.q = Quat::FromTwoVectors(Vec3::UnitZ(), a) ;
    c.radius = c_.R;
    c.length = c_.H;
    c.fill = std::clamp(h / c_.H, 0.0, 1.0);
    c.up = up_;
    c.open_top = true;
    out.containers.push_back(c);
    const double q = c_.flow(h, cos_tilt, g_);
    if (!(q > 0.0)) return;
    Vec3 down = -(up_ - up_.dot(a) * a);  // in the rim's plane, towards the lowest point
    if (!(down.norm() > 1e-9)) return;
    down.normalize();
    Drawables::Stream s;
    s.name = c.name;
    const Vec3 p0 = X.apply(pos_ + c_.H * axis_) + c_.R * down;
    const Vec3 v0 = std::sqrt(2.0 * g_ * std::max(c_.head(h, cos_tilt), 0.0)) * a;
    const Vec3 gv = -g_ * up_;
    // Fall 2 m below the spout (or 1.5 s of flight), sampled at 24 points.
    const double drop = 2.0, vz = v0.dot(up_);
    const double t_end = std::min(1.5, (vz + std::sqrt(vz * vz + 2.0 * g_ * drop)) / std::max(g_, 1e-9));
    for (int i = 0; i <= 24; ++i) {
      const double t = t_end * i / 24.0;
      const Vec3 v = v0 + gv * t;
      s.points.push_back(p0 + v0 * t + 0.5 * gv * t * t);
      s.radii.push_back(std::min(c_.R, std::sqrt(q / (M_PI * std::max(v.norm(), 1e-6)))));
    }
    out.streams.push_back(std::move(s));
  }

  void finish(Metrics& m, const EffectorState& st) override {
    m.set(name_ + ".poured", c_.mass(h0_) - c_.mass(st.d[kH]), "kg");
    m.set(name_ + ".mass_final", c_.mass(st.d[kH]), "kg");
  }

 private:
  // Dry link plus the liquid: parallel-axis sum in the link frame.
  MassProperties with_liquid(double h) const {
    const double mL = c_.mass(h);
    if (!(mL > 0.0)) return dry_;
    const Vec3 cl = pos_ + 0.5 * std::max(h, 0.0) * axis_;
    const Vec3 d = c_.inertia_diag(h);  // across, across, along
    const Mat3 IL = d[0] * (Mat3::Identity() - axis_ * axis_.transpose()) + d[2] * axis_ * axis_.transpose();
    MassProperties out;
    out.mass = dry_.mass + mL;
    out.com = (dry_.mass * dry_.com + mL * cl) / out.mass;
    auto shift = [](double m, const Vec3& r) { return Mat3(m * (r.squaredNorm() * Mat3::Identity() - r * r.transpose())); };
    out.inertia = dry_.inertia + shift(dry_.mass, dry_.com - out.com) + IL + shift(mL, cl - out.com);
    return out;
  }

  const PlantView& plant_;
  std::string name_;
  int link_ = -1;
  TorricelliContainer c_;
  double h0_ = 0.0, g_ = 9.81;
  Vec3 pos_ = Vec3::Zero(), axis_ = Vec3::UnitZ(), up_ = Vec3::UnitZ();
  MassProperties dry_;
};

}  // namespace

std::unique_ptr<Effector> make_outflow(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant) {
  return std::make_unique<Outflow>(el, spec, plant);
}

}  // namespace tvsim
