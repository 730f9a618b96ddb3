#include "engine/physics/effectors/prescribed_motion.h"

#include <algorithm>
#include <cmath>

#include "tvsim/error.h"
#include "engine/physics/effectors/effectors.h"

namespace tvsim {

namespace {

class PrescribedMotion final : public Effector {
 public:
  PrescribedMotion(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant) : plant_(plant) {
    const ParamMap& p = el.params;
    name_ = el.name.empty() ? "prescribed" : el.name;
    link_ = plant.link_index(el.link);
    if (el.link.empty() || link_ < 0)
      throw InputError(el.loc, "prescribed_motion", "needs link= naming the slider's link (a prismatic joint)");
    const LinkSpec& ls = plant.spec().links[size_t(link_)];
    if (ls.joint.type != JointType::Prismatic)
      throw InputError(el.loc, "prescribed_motion", "the joint of link '" + el.link + "' must be prismatic");
    if (ls.joint.actuated)
      throw InputError(ls.joint.loc, "joint",
                       "joint of link '" + el.link + "' is driven by <prescribed_motion>: give it actuated=\"false\"");
    for (const auto& l : plant.spec().links)
      if (l.parent == link_)
        throw InputError(el.loc, "prescribed_motion", "the slider link '" + el.link + "' must be a leaf (no children)");
    parent_ = ls.parent;
    axis_ = ls.joint.axis.normalized();
    com_ = ls.inertial.com;
    mass_ = ls.inertial.mass;
    fv_ = ls.joint.viscous;
    fc_ = ls.joint.coulomb;
    gravity_ = spec.physics.gravity;
    const std::string path = p.string("path");
    if (path == "sine") {
      inertia_path_ = false;
      offset_ = p.number("offset", 0.0);
      amp_ = p.number("amplitude", 0.0);
      w_ = 2.0 * M_PI * p.non_negative("frequency", 0.0);
      phase_ = p.number("phase", 0.0);
    } else if (path == "inertia") {
      inertia_path_ = true;
      I0_ = p.positive("I0");
      I1_ = p.number("I1", 0.0);
      w_ = p.number("w_I", 0.0);
      phase_ = p.number("I_phase", 0.0);
      I_rest_ = p.non_negative("I_rest", 0.0);
      if (!(I0_ - std::fabs(I1_) - I_rest_ > 0.0))
        p.fail("I_rest", "I0 - |I1| - I_rest must be > 0 (the slider's m r^2 makes up the rest of I(t))");
    } else {
      p.fail("path", "expected 'sine' or 'inertia', got '" + path + "'");
    }
    kp_ = p.non_negative("kp", 4e4);
    kd_ = p.non_negative("kd", 400.0);
    p.reject_unread();
    // Put the joint on the path.
    double r, rd, rdd;
    eval(0.0, r, rd, rdd);
    plant.initial_joint(link_, r, rd);
  }

  const std::string& name() const override { return name_; }

  // Discrete state: the path and its error at the last accepted step, and their maxima.
  // Stage record: the joint force [N] of the last stage evaluated.
  enum { kRDes, kRErr, kPathErrMax, kRateErrMax, kDiscrete };
  int discrete_size() const override { return kDiscrete; }
  int record_size() const override { return 1; }

  // r_des and its derivatives at t.
  void eval(double t, double& r, double& rd, double& rdd) const {
    if (!inertia_path_) {
      const double a = w_ * t + phase_;
      r = offset_ + amp_ * std::sin(a);
      rd = amp_ * w_ * std::cos(a);
      rdd = -amp_ * w_ * w_ * std::sin(a);
      return;
    }
    const double a = w_ * t + phase_;
    const double u = I0_ + I1_ * std::sin(a) - I_rest_;  // m r^2
    const double ud = I1_ * w_ * std::cos(a), udd = -I1_ * w_ * w_ * std::sin(a);
    r = std::sqrt(u / mass_);
    rd = ud / (2.0 * mass_ * r);
    rdd = (udd / (2.0 * mass_) - rd * rd) / r;
  }

  void apply(StageState& s) override {
    double r_des, rd_des, rdd_des;
    eval(s.time(), r_des, rd_des, rdd_des);
    const double r = s.joint_position(link_), rd = s.joint_rate(link_);
    const double a = rdd_des - kd_ * (rd - rd_des) - kp_ * (r - r_des);
    const Pose X = s.link_pose(link_);
    const Vec3 e = X.q * axis_;
    const Vec3 c = X.apply(com_);
    double centripetal = 0.0;
    if (parent_ >= 0 || plant_.floating_base()) {
      const Vec3 w = s.link_angular_velocity(parent_);
      const Vec3 rho = c - s.link_pose(parent_).p;
      centripetal = e.dot(w.cross(w.cross(rho)));
    }
    const double force = mass_ * (a + centripetal - e.dot(gravity_)) + fv_ * rd + fc_ * sgn(rd);
    s.r[0] = force;
    s.add_joint_torque(link_, force);
  }

  void after_step(double t, double, EffectorRun& run, StepChanges&) override {
    double* d = run.d;
    double rd_des, rdd;
    eval(t, d[kRDes], rd_des, rdd);
    d[kRErr] = plant_.joint_position(link_) - d[kRDes];
    d[kPathErrMax] = std::max(d[kPathErrMax], std::fabs(d[kRErr]));
    d[kRateErrMax] = std::max(d[kRateErrMax], std::fabs(plant_.joint_rate(link_) - rd_des));
  }

  void declare_channels(Channels& ch, const std::function<EffectorState()>& now) override {
    const std::string b = plant_.name() + "." + name_ + ".";
    const ElementKind& K = element_kind("prescribed_motion");
    add_channel(ch, K, "r_des", b + "r_des", [now] { return now().d[kRDes]; });
    add_channel(ch, K, "r_err", b + "r_err", [now] { return now().d[kRErr]; });
    add_channel(ch, K, "F", b + "F", [now] { return now().r[0]; });
  }

  bool truth(std::string_view key, VecX& v, const EffectorState&) const override {
    if (inertia_path_ && key == name_ + ".I") {
      v = VecX::Constant(1, I0_ + I1_ * std::sin(w_ * plant_.time() + phase_));
      return true;
    }
    return false;
  }

  void finish(Metrics& m, const EffectorState& st) override {
    m.set(name_ + ".path_err_max", st.d[kPathErrMax], "m");
    m.set(name_ + ".rate_err_max", st.d[kRateErrMax], "m/s");
  }

 private:
  const PlantView& plant_;
  std::string name_;
  int link_ = -1, parent_ = -1;
  Vec3 axis_ = Vec3::UnitX(), com_ = Vec3::Zero(), gravity_ = Vec3::Zero();
  double mass_ = 1.0, fv_ = 0.0, fc_ = 0.0;
  bool inertia_path_ = false;
  double offset_ = 0, amp_ = 0, w_ = 0, phase_ = 0;      // sine [m], [rad/s], [rad]
  double I0_ = 0, I1_ = 0, I_rest_ = 0;                 // inertia path [kg m^2]
  double kp_ = 0, kd_ = 0;
};

}  // namespace

std::unique_ptr<Effector> make_prescribed_motion(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant) {
  return std::make_unique<PrescribedMotion>(el, spec, plant);
}

}  // namespace tvsim
