// Thrusters and attitude actuators.
//
// <thruster>: a force `thrust` [N] along `direction` (link frame) at `pos` (link frame),
// throttled by an on/off schedule. Its mass flow mdot = throttle F / (Isp g0) is drawn
// from the named tanks. The throttle is constant over each physics step: it is the
// fraction of the step [t, t + dt] that the schedule is on, so the burnt mass equals the
// integral of the scheduled flow at every step boundary; when the tanks hold less than
// a step's worth, the last step's throttle is scaled so that they end exactly empty, and
// the thruster then stays off (an event says so).
//
// <thruster_couples>: three thruster couples along the body axes (seed 000's actuator).
// It intercepts the controller's base torque: per axis, |tau| is limited to
// `torque_limit`, and a command whose impulse over one control period would be below
// `min_impulse` [N m s] is not delivered (dead band of the minimum impulse bit). With
// `isp` and `tanks` it draws fuel: axis i uses two thrusters of force |tau_i| / arm_i,
// mdot = sum_i 2 |tau_i| / (arm_i Isp g0); with the tanks empty it delivers nothing.
//
// <torque_actuator>: a pure body torque (the paper's idealised actuator), optionally
// limited per axis.
#include <algorithm>
#include <cmath>
#include <sstream>

#include <fmt/format.h>

#include "tvsim/error.h"
#include "engine/physics/effectors/effectors.h"

namespace tvsim {

namespace {

constexpr double kG0 = 9.80665;  // [m/s^2] standard gravity (Isp convention)

// The tanks an element draws from (reservoirs of the plant, by name) and a burn from each.
struct TankDraw {
  std::vector<int> tanks;   // reservoir handles
  std::vector<int> burns;   // flow handles, one per tank
  size_t size() const { return tanks.size(); }
};

TankDraw read_tanks(const ElementSpec& el, PlantBuild& plant, bool required) {
  const ParamMap& p = el.params;
  TankDraw out;
  if (!p.has("tanks")) {
    if (required) p.fail("tanks", "missing; expected the names of the tanks to draw from");
    return out;
  }
  std::istringstream is(p.string("tanks"));
  std::string n;
  while (is >> n) {
    out.tanks.push_back(plant.reservoir(n, p.loc_of("tanks"), el.kind));
    out.burns.push_back(plant.burn(out.tanks.back()));
  }
  if (out.tanks.empty()) p.fail("tanks", "expected at least one tank name");
  return out;
}

}  // namespace

// Splits a step's fuel need over the tanks (equal shares, the rest from the fuller ones
// when one holds less); returns the mass that could be drawn.
double split_draw(const PlantView& plant, const std::vector<int>& tanks, double need, double* share) {
  for (size_t i = 0; i < tanks.size(); ++i) share[i] = 0.0;
  double left = need;
  std::vector<size_t> open;
  for (size_t i = 0; i < tanks.size(); ++i) if (plant.reservoir_mass(tanks[i]) > 0) open.push_back(i);
  while (left > 0 && !open.empty()) {
    const double each = left / double(open.size());
    std::vector<size_t> still;
    for (size_t i : open) {
      const double avail = plant.reservoir_mass(tanks[i]) - share[i];
      const double take = std::min(each, avail);
      share[i] += take;
      left -= take;
      if (avail - take > 0) still.push_back(i);
    }
    if (still.size() == open.size()) break;
    open = still;
  }
  return need - std::max(left, 0.0);
}

namespace {

Vec3 per_axis(const ParamMap& p, const std::string& name, double fallback) {
  if (!p.has(name)) return Vec3::Constant(fallback);
  const VecX v = p.vector(name);
  if (v.size() == 1) return Vec3::Constant(v[0]);
  if (v.size() != 3) p.fail(name, "expected 1 or 3 numbers");
  return v;
}

class Thruster final : public Effector {
 public:
  Thruster(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant) : plant_(plant), dt_(spec.physics.dt) {
    const ParamMap& p = el.params;
    name_ = el.name;
    if (name_.empty()) throw InputError(el.loc, "thruster", "needs a name");
    link_ = plant.link_index(el.link);
    if (link_ == -2) throw InputError(el.loc, "thruster", "body '" + plant.name() + "' has no link '" + el.link + "'");
    pos_ = p.vec3("pos", Vec3::Zero());
    dir_ = p.vec3("direction");
    if (!(dir_.norm() > 1e-12)) p.fail("direction", "must not be zero");
    dir_.normalize();
    thrust_ = p.positive("thrust");
    isp_ = p.positive("isp");
    tanks_ = read_tanks(el, plant, true);
    throttle_ = p.number("throttle", 1.0);
    if (throttle_ < 0 || throttle_ > 1) p.fail("throttle", "must be in [0, 1]");
    if (p.has("schedule")) {
      const VecX s = p.vector("schedule");
      if (s.size() % 2 != 0) p.fail("schedule", "expected pairs of on and off times [s]");
      for (int i = 0; i < s.size(); ++i)
        if (i > 0 && !(s[i] > s[i - 1])) p.fail("schedule", "times must be strictly increasing");
      for (int i = 0; i + 1 < s.size(); i += 2) on_.push_back({s[i], s[i + 1]});
    } else {
      on_.push_back({0.0, 1e300});
    }
    p.reject_unread();
  }

  const std::string& name() const override { return name_; }

  // Discrete state: the throttle of the current step, whether the tanks' running dry was
  // reported, whether the shares below are decided, then each tank's share of the step's
  // burn [kg].
  enum { kThrottle, kDryReported, kDecided, kShare, kFixed = kShare };
  int discrete_size() const override { return kFixed + int(tanks_.size()); }

  void apply(StageState& s) override {
    const double u = s.d[kThrottle];
    if (u <= 0 || s.d[kDecided] == 0.0) return;
    const Pose X = s.link_pose(link_);
    s.add_force(link_, X.q * (u * thrust_ * dir_), X.apply(pos_));
    for (size_t i = 0; i < tanks_.size(); ++i)
      if (s.d[kShare + i] > 0) s.flow(tanks_.burns[i], s.d[kShare + i] / dt_);
  }

  // Decides the throttle of the step [t, t + dt].
  void after_step(double t, double, EffectorRun& run, StepChanges& out) override {
    double* d = run.d;
    double on = 0.0;
    for (const auto& w : on_) on += std::max(0.0, std::min(w.second, t + dt_) - std::max(w.first, t));
    double u = throttle_ * std::min(1.0, on / dt_);
    const double need = u * thrust_ / (isp_ * kG0) * dt_;
    double got = 0.0;
    if (need > 0) got = split_draw(plant_, tanks_.tanks, need, d + kShare);
    else for (size_t i = 0; i < tanks_.size(); ++i) d[kShare + i] = 0.0;
    d[kDecided] = 1.0;
    if (need > 0 && got < need * (1 - 1e-12)) {
      u *= got / need;
      if (d[kDryReported] == 0.0) {
        d[kDryReported] = 1.0;
        out.event(fmt::format("thruster '{}': its tanks run dry at t = {:.6f} s", name_, t + dt_ * got / need));
      }
    }
    d[kThrottle] = u;
  }

  void declare_channels(Channels& ch, const std::function<EffectorState()>& now) override {
    const std::string b = plant_.name() + "." + name_ + ".";
    const ElementKind& K = element_kind("thruster");
    add_channel(ch, K, "throttle", b + "throttle", [now] { return now().d[kThrottle]; });
    add_channel(ch, K, "thrust", b + "thrust", [this, now] { return now().d[kThrottle] * thrust_; });
    add_channel(ch, K, "mdot", b + "mdot", [this, now] { return now().d[kThrottle] * thrust_ / (isp_ * kG0); });
  }

  void drawables(Drawables& out, const EffectorState& st) const override {
    const Pose X = plant_.link_pose(link_);
    out.plumes.push_back({plant_.name() + "." + name_, X.apply(pos_), -(X.q * dir_), st.d[kThrottle], thrust_});
  }

 private:
  const PlantView& plant_;
  std::string name_;
  int link_ = -1;
  Vec3 pos_, dir_;
  double thrust_ = 0, isp_ = 0, throttle_ = 1, dt_ = 0;
  TankDraw tanks_;
  std::vector<std::pair<double, double>> on_;
};

class ThrusterCouples final : public Effector {
 public:
  ThrusterCouples(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant) : plant_(plant), dt_(spec.physics.dt) {
    const ParamMap& p = el.params;
    name_ = el.name.empty() ? "couples" : el.name;
    if (!plant.floating_base()) throw InputError(el.loc, el.kind, "needs a floating-base multibody");
    limit_ = per_axis(p, "torque_limit", 1e300);
    for (int k = 0; k < 3; ++k) if (!(limit_[k] > 0)) p.fail("torque_limit", "must be > 0");
    mib_ = per_axis(p, "min_impulse", 0.0);
    for (int k = 0; k < 3; ++k) if (mib_[k] < 0) p.fail("min_impulse", "must be >= 0");
    period_ = p.positive("period", spec.physics.dt);
    tanks_ = read_tanks(el, plant, false);
    if (tanks_.size() > 0) {
      isp_ = p.positive("isp");
      arm_ = per_axis(p, "arm", 1.0);
      for (int k = 0; k < 3; ++k) if (!(arm_[k] > 0)) p.fail("arm", "must be > 0");
    }
    p.reject_unread();
  }

  const std::string& name() const override { return name_; }

  // Discrete state: the torque delivered (body axes, held until the next command).
  // Stage record: the total flow [kg/s] at the last stage evaluated.
  int discrete_size() const override { return 3; }
  int record_size() const override { return 1; }

  bool map_base_torque(BaseTorque& torque, EffectorRun& run) override {
    bool fuel = tanks_.size() == 0;
    for (int r : tanks_.tanks) if (plant_.reservoir_mass(r) > 0) fuel = true;
    Vec3 out;
    for (int k = 0; k < 3; ++k) {
      double v = std::clamp(torque.remaining[k], -limit_[k], limit_[k]);
      if (std::fabs(v) * period_ < mib_[k]) v = 0.0;
      out[k] = fuel ? v : 0.0;
    }
    torque.remaining.setZero();  // the couples take the whole command
    torque.deliver_external(out);
    for (int k = 0; k < 3; ++k) run.d[k] = out[k];
    return true;
  }

  // The torque of the current step (held over it) sets the flow; each tank gives at most
  // what it held at the start of the step.
  void apply(StageState& s) override {
    if (tanks_.size() == 0) return;
    double mdot = 0.0;
    for (int k = 0; k < 3; ++k) mdot += 2.0 * std::fabs(s.d[k]) / (arm_[k] * isp_ * kG0);
    int open = 0;
    for (int r : tanks_.tanks) if (plant_.reservoir_mass(r) > 0) ++open;
    s.r[0] = 0.0;
    for (size_t i = 0; i < tanks_.size(); ++i) {
      const double held = plant_.reservoir_mass(tanks_.tanks[i]);
      if (held <= 0) continue;
      const double m = std::min(mdot / open, held / dt_);
      s.flow(tanks_.burns[i], m);
      s.r[0] += m;
    }
  }

  void declare_channels(Channels& ch, const std::function<EffectorState()>& now) override {
    if (tanks_.size() > 0)
      add_channel(ch, element_kind("thruster_couples"), "mdot", plant_.name() + "." + name_ + ".mdot",
                  [now] { return now().r[0]; });
  }

  // Per axis k, the couple as two thrusters of force |tau_k| / arm_k at +-arm_k/2 along
  // the next axis, firing along the one after (e_j x e_l = e_k): six plumes, the delivered
  // torque's share of the limit as the throttle.
  void drawables(Drawables& out, const EffectorState& st) const override {
    const Pose X = plant_.base_pose();
    const Vec3 tau(st.d[0], st.d[1], st.d[2]);
    for (int k = 0; k < 3; ++k) {
      const int j = (k + 1) % 3, l = (k + 2) % 3;
      const bool limited = limit_[k] < 1e299;
      const double f_max = (limited ? limit_[k] : std::fabs(tau[k])) / arm_[k];
      const double u = limited ? std::min(1.0, std::fabs(tau[k]) / limit_[k]) : (tau[k] != 0.0 ? 1.0 : 0.0);
      const double sgn = tau[k] < 0 ? -1.0 : 1.0;
      for (int side = -1; side <= 1; side += 2) {
        const Vec3 at = 0.5 * arm_[k] * side * Vec3::Unit(j);
        const Vec3 exhaust = -sgn * side * Vec3::Unit(l);
        out.plumes.push_back({fmt::format("{}.{}.{}{}", plant_.name(), name_, "xyz"[k], side < 0 ? '-' : '+'),
                              X.apply(at), X.q * exhaust, u, f_max});
      }
    }
  }

 private:
  const PlantView& plant_;
  std::string name_;
  Vec3 limit_, mib_, arm_ = Vec3::Ones();
  double period_ = 0, isp_ = 0, dt_ = 0;
  TankDraw tanks_;
};

class TorqueActuator final : public Effector {
 public:
  TorqueActuator(const ElementSpec& el, PlantBuild& plant) {
    const ParamMap& p = el.params;
    name_ = el.name.empty() ? "torque" : el.name;
    if (!plant.floating_base()) throw InputError(el.loc, el.kind, "needs a floating-base multibody");
    limit_ = per_axis(p, "limit", 1e300);
    for (int k = 0; k < 3; ++k) if (!(limit_[k] > 0)) p.fail("limit", "must be > 0");
    p.reject_unread();
  }
  const std::string& name() const override { return name_; }
  void apply(StageState&) override {}
  bool map_base_torque(BaseTorque& torque, EffectorRun&) override {
    Vec3 out;
    for (int k = 0; k < 3; ++k) out[k] = std::clamp(torque.remaining[k], -limit_[k], limit_[k]);
    torque.remaining.setZero();
    torque.deliver_external(out);
    return true;
  }

 private:
  std::string name_;
  Vec3 limit_;
};

}  // namespace

std::unique_ptr<Effector> make_thruster(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant) {
  return std::make_unique<Thruster>(el, spec, plant);
}
std::unique_ptr<Effector> make_thruster_couples(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant) {
  return std::make_unique<ThrusterCouples>(el, spec, plant);
}
std::unique_ptr<Effector> make_torque_actuator(const ElementSpec& el, const SceneSpec&, PlantBuild& plant) {
  return std::make_unique<TorqueActuator>(el, plant);
}

}  // namespace tvsim
