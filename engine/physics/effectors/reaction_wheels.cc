// Reaction wheels: the model and its equations are in reaction_wheels.h.
#include "engine/physics/effectors/reaction_wheels.h"

#include <Eigen/QR>

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "tvsim/error.h"

namespace tvsim {

namespace {

struct Wheel {
  std::string name;
  Vec3 axis = Vec3::UnitZ();   // g, unit, link frame
  Vec3 pos = Vec3::Zero();     // [m] link frame
  Vec3 m2 = Vec3::UnitX(), m3 = Vec3::UnitY();  // unit, normal to g: the wheel's angle 0 and 90 degrees
  double mass = 0.0;           // [kg]
  double Js = 0.0, Jt = 0.0;   // [kg m^2]
  double max_torque = 0.0;     // [N m], 0 = none
  double max_speed = 0.0;      // [rad/s], 0 = none
  double viscous = 0.0;        // [N m s/rad]
  double coulomb = 0.0;        // [N m]
  double omega_lc = 1e-3;      // [rad/s] Coulomb friction is linear below this speed
  double Us = 0.0, Ud = 0.0;   // [kg m], [kg m^2]
  double dynamic_phase = 0.0;  // [rad] of the dynamic imbalance after the static one
  double speed0 = 0.0, theta0 = 0.0;
  int theta = -1;              // index of its angle state, or -1 (no imbalance)
  SourceLoc loc;
};

class ReactionWheels final : public Effector {
 public:
  // Discrete state per wheel (kPerWheel numbers).
  enum { kCmd, kApplied, kSaturated, kSpeedTime, kTorqueTime, kClipped, kPeak, kPerWheel };

  ReactionWheels(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant) : plant_(plant) {
    const ParamMap& p = el.params;
    name_ = el.name;
    if (name_.empty()) throw InputError(el.loc, "reaction_wheels", "needs a name");
    if (!plant.floating_base()) throw InputError(el.loc, "reaction_wheels", "needs a floating-base multibody");
    link_ = plant.link_index(el.link);
    if (link_ == -2) throw InputError(el.loc, "reaction_wheels", "body '" + plant.name() + "' has no link '" + el.link + "'");
    allocate_ = p.boolean("allocate", true);
    gyro_ = p.boolean("gyro_compensation", true);
    p.reject_unread();
    (void)spec;
    for (const ElementSpec& c : el.children) {
      if (c.kind != "wheel") throw InputError(c.loc, c.kind, "a <reaction_wheels> takes only <wheel> children");
      if (c.name.empty()) throw InputError(c.loc, "wheel", "needs a name");
      for (const Wheel& w : wheels_)
        if (w.name == c.name) throw InputError(c.loc, "wheel", "a wheel named '" + c.name + "' is in this set already");
      const ParamMap& q = c.params;
      Wheel w;
      w.name = c.name;
      w.loc = c.loc;
      w.axis = q.vec3("axis");
      if (!(w.axis.norm() > 1e-12)) q.fail("axis", "must not be zero");
      w.axis.normalize();
      w.m2 = w.axis.unitOrthogonal();
      w.m3 = w.axis.cross(w.m2);
      w.pos = q.vec3("pos", Vec3::Zero());
      w.mass = q.non_negative("mass");
      w.Js = q.positive("spin_inertia");
      w.Jt = q.non_negative("transverse_inertia", 0.5 * w.Js);
      if (w.mass == 0.0 && w.Jt > 0.0 && !q.has("transverse_inertia"))
        q.fail("transverse_inertia", "a massless wheel needs its transverse inertia given (0 when the link carries it)");
      w.max_torque = q.non_negative("max_torque", 0.0);
      w.max_speed = q.non_negative("max_speed", 0.0);
      w.viscous = q.non_negative("viscous", 0.0);
      w.coulomb = q.non_negative("coulomb", 0.0);
      w.omega_lc = q.positive("coulomb_linear_below", 1e-3);
      w.Us = q.non_negative("static_imbalance", 0.0);
      w.Ud = q.non_negative("dynamic_imbalance", 0.0);
      w.dynamic_phase = q.number("dynamic_phase", 0.0);
      w.speed0 = q.number("speed0", 0.0);
      if (w.max_speed > 0 && std::fabs(w.speed0) > w.max_speed) q.fail("speed0", "exceeds max_speed");
      w.theta0 = q.number("theta0", 0.0);
      q.reject_unread();
      wheels_.push_back(w);
    }
    if (wheels_.empty()) throw InputError(el.loc, "reaction_wheels", "needs at least one <wheel>");
    int n_theta = 0;
    for (Wheel& w : wheels_)
      if (w.Us > 0.0 || w.Ud > 0.0) w.theta = int(wheels_.size()) + n_theta++;
    n_states_ = int(wheels_.size()) + n_theta;
    // The wheels' masses and transverse inertias are part of the link (the spin is the
    // wheels' own state): one mass part of the link for the set, from the start.
    MassProperties mp;
    for (const Wheel& w : wheels_) {
      const Mat3 I = w.Jt * (Mat3::Identity() - w.axis * w.axis.transpose());
      const double M = mp.mass + w.mass;
      const Vec3 c = M > 0 ? Vec3((mp.mass * mp.com + w.mass * w.pos) / M) : mp.com;
      auto shift = [](double m, const Vec3& d) { return Mat3(m * (d.squaredNorm() * Mat3::Identity() - d * d.transpose())); };
      mp.inertia = mp.inertia + shift(mp.mass, mp.com - c) + I + shift(w.mass, w.pos - c);
      mp.mass = M;
      mp.com = c;
    }
    plant.mass_part(link_, mp);
  }

  const std::string& name() const override { return name_; }
  int state_size() const override { return n_states_; }
  void initial_state(double* x) const override {
    // h = Js (Omega + g.w) with the link's initial angular velocity.
    const Vec3 w = plant_.link_angular_velocity(link_);
    const Mat3 R = plant_.link_pose(link_).q.toRotationMatrix();
    for (size_t i = 0; i < wheels_.size(); ++i) {
      const Wheel& wh = wheels_[i];
      x[i] = wh.Js * (wh.speed0 + (R * wh.axis).dot(w));
      if (wh.theta >= 0) x[wh.theta] = wh.theta0;
    }
  }
  int discrete_size() const override { return kPerWheel * int(wheels_.size()); }
  int record_size() const override { return int(wheels_.size()); }

  // The wheels' speed relative to the link [rad/s] at a state (h, link attitude and rate).
  static double speed(const Wheel& w, double h, const Mat3& R, const Vec3& w_link) {
    return h / w.Js - (R * w.axis).dot(w_link);
  }
  double friction(const Wheel& w, double omega) const {
    const double c = std::fabs(omega) < w.omega_lc ? w.coulomb * omega / w.omega_lc : w.coulomb * sgn(omega);
    return w.viscous * omega + c;
  }

  void apply(StageState& s) override {
    const Pose X = s.link_pose(link_);
    const Mat3 R = X.q.toRotationMatrix();
    const Vec3 w_link = s.link_angular_velocity(link_);
    Vec3 tq = Vec3::Zero(), h_world = Vec3::Zero();
    for (size_t i = 0; i < wheels_.size(); ++i) {
      const Wheel& w = wheels_[i];
      const double h = s.x[i];
      const Vec3 g = R * w.axis;
      const double omega = h / w.Js - g.dot(w_link);
      const double f = friction(w, omega);
      const double tau = s.d[kPerWheel * i + kApplied] - f;  // on the wheel, about g
      s.dx[i] = tau;
      s.r[i] = f;
      tq -= tau * g;
      h_world += h * g;
      if (w.theta >= 0) {
        s.dx[w.theta] = omega;
        const double th = s.x[w.theta], o2 = omega * omega;
        if (w.Us > 0.0) {
          const Vec3 u = R * (std::cos(th) * w.m2 + std::sin(th) * w.m3);
          s.add_force(link_, w.Us * o2 * u, X.apply(w.pos));
        }
        if (w.Ud > 0.0) {
          const double a = th + w.dynamic_phase;
          tq += w.Ud * o2 * (R * (std::cos(a) * w.m2 + std::sin(a) * w.m3));
        }
      }
    }
    tq -= w_link.cross(h_world);
    s.add_torque(link_, tq);
  }

  // The limits of the step that starts now: the held command, less what would spin a wheel
  // past its speed limit.
  void decide(EffectorRun& run) const {
    const Mat3 R = plant_.link_pose(link_).q.toRotationMatrix();
    const Vec3 w_link = plant_.link_angular_velocity(link_);
    for (size_t i = 0; i < wheels_.size(); ++i) {
      const Wheel& w = wheels_[i];
      double* d = run.d + kPerWheel * i;
      const double omega = speed(w, run.x[i], R, w_link);
      double u = d[kCmd];
      if (w.max_speed > 0 && std::fabs(omega) >= w.max_speed && u * omega > 0) u = 0.0;
      d[kApplied] = u;
    }
  }

  void after_step(double t, double dt, EffectorRun& run, StepChanges& out) override {
    const Mat3 R = plant_.link_pose(link_).q.toRotationMatrix();
    const Vec3 w_link = plant_.link_angular_velocity(link_);
    for (size_t i = 0; i < wheels_.size(); ++i) {
      const Wheel& w = wheels_[i];
      double* d = run.d + kPerWheel * i;
      if (dt > 0 && d[kApplied] != d[kCmd]) d[kSpeedTime] += dt;
      if (dt > 0 && d[kClipped] != 0.0) d[kTorqueTime] += dt;
      const double omega = speed(w, run.x[i], R, w_link);
      d[kPeak] = std::max(d[kPeak], std::fabs(omega));
      if (w.max_speed <= 0) continue;
      if (std::fabs(omega) >= w.max_speed && d[kSaturated] == 0.0) {
        d[kSaturated] = 1.0;
        out.event(fmt::format("reaction wheel '{}' of '{}' saturated: speed {:.6g} rad/s at its limit {:.6g} rad/s at t = {:.6f} s",
                              w.name, name_, omega, w.max_speed, t));
      } else if (std::fabs(omega) < 0.99 * w.max_speed) {
        d[kSaturated] = 0.0;
      }
    }
    decide(run);
  }

  bool map_base_torque(BaseTorque& torque, EffectorRun& run) override {
    if (!allocate_) return false;
    const size_t n = wheels_.size();
    // Wheel axes in base axes at the current state, and the wheels' momentum.
    const Mat3 Rb = plant_.base_pose().q.toRotationMatrix();
    const Mat3 Rl = plant_.link_pose(link_).q.toRotationMatrix();
    const Mat3 B = Rb.transpose() * Rl;  // base_R_link
    MatX G(3, Eigen::Index(n));
    Vec3 h = Vec3::Zero();
    for (size_t i = 0; i < n; ++i) {
      G.col(Eigen::Index(i)) = B * wheels_[i].axis;
      h += run.x[i] * G.col(Eigen::Index(i));
    }
    const Vec3 w = Rb.transpose() * plant_.link_angular_velocity(link_);  // base axes
    const Vec3 gyro = gyro_ ? Vec3(w.cross(h)) : Vec3::Zero();
    const VecX u = -(G.completeOrthogonalDecomposition().pseudoInverse() * (torque.remaining + gyro));
    Vec3 delivered = -gyro;
    for (size_t i = 0; i < n; ++i) {
      double* d = run.d + kPerWheel * i;
      double ui = u[Eigen::Index(i)];
      const double lim = wheels_[i].max_torque;
      d[kClipped] = lim > 0 && std::fabs(ui) > lim ? 1.0 : 0.0;
      if (lim > 0) ui = std::clamp(ui, -lim, lim);
      d[kCmd] = ui;
      delivered -= ui * G.col(Eigen::Index(i));
    }
    torque.remaining -= delivered;
    torque.deliver_internal(delivered);
    decide(run);
    return true;
  }

  bool momentum(const EffectorState& st, Vec3&, Vec3& angular) const override {
    const Mat3 R = plant_.link_pose(link_).q.toRotationMatrix();
    for (size_t i = 0; i < wheels_.size(); ++i) angular += st.x[i] * (R * wheels_[i].axis);
    return true;
  }
  double kinetic_energy(const EffectorState& st) const override {
    double T = 0.0;
    for (size_t i = 0; i < wheels_.size(); ++i) T += 0.5 * st.x[i] * st.x[i] / wheels_[i].Js;
    return T;
  }

  // The set's momentum sum h_i g_i in base axes [N m s].
  Vec3 h_base(const EffectorState& st) const {
    const Mat3 B = plant_.base_pose().q.toRotationMatrix().transpose() * plant_.link_pose(link_).q.toRotationMatrix();
    Vec3 h = Vec3::Zero();
    for (size_t i = 0; i < wheels_.size(); ++i) h += st.x[i] * (B * wheels_[i].axis);
    return h;
  }
  double speed_now(size_t i, const EffectorState& st) const {
    return speed(wheels_[i], st.x[i], plant_.link_pose(link_).q.toRotationMatrix(), plant_.link_angular_velocity(link_));
  }

  void declare_channels(Channels& ch, const std::function<EffectorState()>& now) override {
    const std::string b = plant_.name() + "." + name_ + ".";
    const ElementKind& W = element_kind("wheel");
    for (size_t i = 0; i < wheels_.size(); ++i) {
      const std::string c = b + wheels_[i].name + ".";
      add_channel(ch, W, "speed", c + "speed", [this, now, i] { return speed_now(i, now()); });
      add_channel(ch, W, "h", c + "h", [now, i] { return now().x[i]; });
      add_channel(ch, W, "torque", c + "torque", [now, i] { return now().d[kPerWheel * i + kApplied]; });
      add_channel(ch, W, "friction", c + "friction", [now, i] { return now().r[i]; });
    }
    const ElementKind& K = element_kind("reaction_wheels");
    const char* xyz[3] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k)
      add_channel(ch, K, "h.<c>", b + "h." + xyz[k], [this, now, k] { return h_base(now())[k]; }, false, xyz[k]);
  }

  bool truth(std::string_view key, VecX& v, const EffectorState& st) const override {
    if (key == name_ + ".h") { v = h_base(st); return true; }
    if (key == name_ + ".speeds") {
      v.resize(Eigen::Index(wheels_.size()));
      for (size_t i = 0; i < wheels_.size(); ++i) v[Eigen::Index(i)] = speed_now(i, st);
      return true;
    }
    if (key == name_ + ".torques") {
      v.resize(Eigen::Index(wheels_.size()));
      for (size_t i = 0; i < wheels_.size(); ++i) v[Eigen::Index(i)] = st.d[kPerWheel * i + kApplied];
      return true;
    }
    if (key == name_ + ".momenta") {
      v.resize(Eigen::Index(wheels_.size()));
      for (size_t i = 0; i < wheels_.size(); ++i) v[Eigen::Index(i)] = st.x[i];
      return true;
    }
    return false;
  }

  std::string check_finite(const double* x) const override {
    for (size_t i = 0; i < wheels_.size(); ++i)
      if (!std::isfinite(x[i])) return "momentum of wheel '" + wheels_[i].name + "' is not finite";
    return {};
  }

  void finish(Metrics& m, const EffectorState& st) override {
    for (size_t i = 0; i < wheels_.size(); ++i) {
      const double* d = st.d + kPerWheel * i;
      const std::string b = name_ + "." + wheels_[i].name + ".";
      m.set(b + "peak_speed", d[kPeak], "rad/s");
      m.set(b + "speed_limited_time", d[kSpeedTime], "s");
      m.set(b + "torque_limited_time", d[kTorqueTime], "s");
    }
  }

 private:
  const PlantView& plant_;
  std::string name_;
  int link_ = -1, n_states_ = 0;
  bool allocate_ = true, gyro_ = true;
  std::vector<Wheel> wheels_;
};

}  // namespace

std::unique_ptr<Effector> make_reaction_wheels(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant) {
  return std::make_unique<ReactionWheels>(el, spec, plant);
}

}  // namespace tvsim
