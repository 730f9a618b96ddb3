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
#include "engine/physics/bullet_plant.h"
#include "engine/physics/effectors/effectors.h"
#include "engine/physics/effectors/fuel_tank.h"

namespace tvsim {

namespace {

constexpr double kG0 = 9.80665;  // [m/s^2] standard gravity (Isp convention)

std::vector<FuelTank*> read_tanks(const ElementSpec& el, BulletPlant& plant, bool required) {
  const ParamMap& p = el.params;
  std::vector<FuelTank*> out;
  if (!p.has("tanks")) {
    if (required) p.fail("tanks", "missing; expected the names of the tanks to draw from");
    return out;
  }
  std::istringstream is(p.string("tanks"));
  std::string n;
  while (is >> n) out.push_back(&find_tank(plant, n, p.loc_of("tanks"), el.kind));
  if (out.empty()) p.fail("tanks", "expected at least one tank name");
  return out;
}

// Splits a step's fuel need over the tanks (equal shares, the rest from the fuller ones
// when one holds less); returns the mass that could be drawn.
double split_draw(const std::vector<FuelTank*>& tanks, double need, std::vector<double>& share) {
  share.assign(tanks.size(), 0.0);
  double left = need;
  std::vector<size_t> open;
  for (size_t i = 0; i < tanks.size(); ++i) if (tanks[i]->state_mass() > 0) open.push_back(i);
  while (left > 0 && !open.empty()) {
    const double each = left / double(open.size());
    std::vector<size_t> still;
    for (size_t i : open) {
      const double avail = tanks[i]->state_mass() - share[i];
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

Vec3 per_axis(const ParamMap& p, const std::string& name, double fallback) {
  if (!p.has(name)) return Vec3::Constant(fallback);
  const VecX v = p.vector(name);
  if (v.size() == 1) return Vec3::Constant(v[0]);
  if (v.size() != 3) p.fail(name, "expected 1 or 3 numbers");
  return v;
}

class Thruster final : public Effector {
 public:
  Thruster(const ElementSpec& el, const SceneSpec& spec, BulletPlant& plant) : plant_(plant), dt_(spec.physics.dt) {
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

  void apply(StageState& s) override {
    if (u_ <= 0 || share_.size() != tanks_.size()) return;
    const Pose X = s.link_pose(link_);
    s.add_force(link_, X.q * (u_ * thrust_ * dir_), X.apply(pos_));
    for (size_t i = 0; i < tanks_.size(); ++i)
      if (share_[i] > 0) tanks_[i]->add_outflow_burn(share_[i] / dt_);
  }

  // Decides the throttle of the step [t, t + dt].
  void after_step(double t, double, const double*, StepChanges& out) override {
    double on = 0.0;
    for (const auto& w : on_) on += std::max(0.0, std::min(w.second, t + dt_) - std::max(w.first, t));
    double u = throttle_ * std::min(1.0, on / dt_);
    const double need = u * thrust_ / (isp_ * kG0) * dt_;
    const double got = need > 0 ? split_draw(tanks_, need, share_) : (share_.assign(tanks_.size(), 0.0), 0.0);
    if (need > 0 && got < need * (1 - 1e-12)) {
      u *= got / need;
      if (!dry_reported_) {
        dry_reported_ = true;
        out.event(fmt::format("thruster '{}': its tanks run dry at t = {:.6f} s", name_, t + dt_ * got / need));
      }
    }
    u_ = u;
  }

  void declare_channels(Channels& ch, const std::function<const double*()>&) override {
    const std::string b = plant_.name() + "." + name_ + ".";
    const ElementKind& K = element_kind("thruster");
    add_channel(ch, K, "throttle", b + "throttle", [this] { return u_; });
    add_channel(ch, K, "thrust", b + "thrust", [this] { return u_ * thrust_; });
    add_channel(ch, K, "mdot", b + "mdot", [this] { return u_ * thrust_ / (isp_ * kG0); });
  }

  void drawables(Drawables& out) const override {
    const Pose X = plant_.link_pose(link_);
    out.plumes.push_back({plant_.name() + "." + name_, X.apply(pos_), -(X.q * dir_), u_, thrust_});
  }

 private:
  BulletPlant& plant_;
  std::string name_;
  int link_ = -1;
  Vec3 pos_, dir_;
  double thrust_ = 0, isp_ = 0, throttle_ = 1, dt_ = 0;
  std::vector<FuelTank*> tanks_;
  std::vector<std::pair<double, double>> on_;
  std::vector<double> share_;
  double u_ = 0.0;
  bool dry_reported_ = false;
};

class ThrusterCouples final : public Effector {
 public:
  ThrusterCouples(const ElementSpec& el, const SceneSpec& spec, BulletPlant& plant) : plant_(plant), dt_(spec.physics.dt) {
    const ParamMap& p = el.params;
    name_ = el.name.empty() ? "couples" : el.name;
    if (!plant.floating_base()) throw InputError(el.loc, el.kind, "needs a floating-base multibody");
    limit_ = per_axis(p, "torque_limit", 1e300);
    for (int k = 0; k < 3; ++k) if (!(limit_[k] > 0)) p.fail("torque_limit", "must be > 0");
    mib_ = per_axis(p, "min_impulse", 0.0);
    for (int k = 0; k < 3; ++k) if (mib_[k] < 0) p.fail("min_impulse", "must be >= 0");
    period_ = p.positive("period", spec.physics.dt);
    tanks_ = read_tanks(el, plant, false);
    if (!tanks_.empty()) {
      isp_ = p.positive("isp");
      arm_ = per_axis(p, "arm", 1.0);
      for (int k = 0; k < 3; ++k) if (!(arm_[k] > 0)) p.fail("arm", "must be > 0");
    }
    p.reject_unread();
  }

  const std::string& name() const override { return name_; }

  bool map_base_torque(const Vec3& cmd, Vec3& out) const override {
    bool fuel = tanks_.empty();
    for (const FuelTank* t : tanks_) if (t->state_mass() > 0) fuel = true;
    for (int k = 0; k < 3; ++k) {
      double v = std::clamp(cmd[k], -limit_[k], limit_[k]);
      if (std::fabs(v) * period_ < mib_[k]) v = 0.0;
      out[k] = fuel ? v : 0.0;
    }
    return true;
  }

  // The torque of the current step (held over it) sets the flow; each tank gives at most
  // what it held at the start of the step.
  void apply(StageState&) override {
    if (tanks_.empty()) return;
    const Vec3 tau = plant_.applied_base_torque();
    double mdot = 0.0;
    for (int k = 0; k < 3; ++k) mdot += 2.0 * std::fabs(tau[k]) / (arm_[k] * isp_ * kG0);
    int open = 0;
    for (const FuelTank* t : tanks_) if (t->state_mass() > 0) ++open;
    mdot_ = 0.0;
    for (FuelTank* t : tanks_) {
      if (t->state_mass() <= 0) continue;
      const double m = std::min(mdot / open, t->state_mass() / dt_);
      t->add_outflow_burn(m);
      mdot_ += m;
    }
  }

  void declare_channels(Channels& ch, const std::function<const double*()>&) override {
    if (!tanks_.empty())
      add_channel(ch, element_kind("thruster_couples"), "mdot", plant_.name() + "." + name_ + ".mdot", [this] { return mdot_; });
  }

  // Per axis k, the couple as two thrusters of force |tau_k| / arm_k at +-arm_k/2 along
  // the next axis, firing along the one after (e_j x e_l = e_k): six plumes, the delivered
  // torque's share of the limit as the throttle.
  void drawables(Drawables& out) const override {
    const Pose X = plant_.base_pose();
    const Vec3 tau = plant_.applied_base_torque();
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
  BulletPlant& plant_;
  std::string name_;
  Vec3 limit_, mib_, arm_ = Vec3::Ones();
  double period_ = 0, isp_ = 0, dt_ = 0, mdot_ = 0;
  std::vector<FuelTank*> tanks_;
};

class TorqueActuator final : public Effector {
 public:
  TorqueActuator(const ElementSpec& el, BulletPlant& plant) {
    const ParamMap& p = el.params;
    name_ = el.name.empty() ? "torque" : el.name;
    if (!plant.floating_base()) throw InputError(el.loc, el.kind, "needs a floating-base multibody");
    limit_ = per_axis(p, "limit", 1e300);
    for (int k = 0; k < 3; ++k) if (!(limit_[k] > 0)) p.fail("limit", "must be > 0");
    p.reject_unread();
  }
  const std::string& name() const override { return name_; }
  void apply(StageState&) override {}
  bool map_base_torque(const Vec3& cmd, Vec3& out) const override {
    for (int k = 0; k < 3; ++k) out[k] = std::clamp(cmd[k], -limit_[k], limit_[k]);
    return true;
  }

 private:
  std::string name_;
  Vec3 limit_;
};

}  // namespace

std::unique_ptr<Effector> make_thruster(const ElementSpec& el, const SceneSpec& spec, BulletPlant& plant) {
  return std::make_unique<Thruster>(el, spec, plant);
}
std::unique_ptr<Effector> make_thruster_couples(const ElementSpec& el, const SceneSpec& spec, BulletPlant& plant) {
  return std::make_unique<ThrusterCouples>(el, spec, plant);
}
std::unique_ptr<Effector> make_torque_actuator(const ElementSpec& el, const SceneSpec&, BulletPlant& plant) {
  return std::make_unique<TorqueActuator>(el, plant);
}

}  // namespace tvsim
