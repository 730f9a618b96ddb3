// <sensor type="attitude|rate" noise="" bias="" period="">: a measurement of the base's
// attitude or body rate, for logs and for controllers that ask for it through
// Plant::truth("sensor.<name>.q") (w x y z) or Plant::truth("sensor.<name>.w") [rad/s].
// The plant's base_pose() / base_angular_velocity() stay the truth.
//
//   rate:      w_meas = w_B + bias + n,                 n ~ N(0, noise^2) per axis [rad/s]
//   attitude:  q_meas = q (x) exp((bias + n) / 2),      a small rotation in body axes [rad]
// Samples are taken every `period` [s] (default: every step; at the step nearest to each
// multiple when the period is not a whole number of steps) and held in between. The
// noise comes from tvsim::Rng seeded with stream_seed(scene seed, "sensor.<body>.<name>"),
// so adding a sensor does not change what another one sees. Before its first sample (at
// the end of the first step) a sensor reads the truth.
#include <cmath>

#include <fmt/format.h>

#include "tvsim/error.h"
#include "tvsim/schedule.h"
#include "engine/core/rng.h"
#include "engine/physics/bullet_plant.h"
#include "engine/physics/effectors/effectors.h"

namespace tvsim {

namespace {

class Sensor final : public Effector {
 public:
  Sensor(const ElementSpec& el, const SceneSpec& spec, BulletPlant& plant)
      : plant_(plant), rng_(stream_seed(spec.physics.seed, "sensor." + plant.name() + "." + el.name)) {
    const ParamMap& p = el.params;
    name_ = el.name;
    if (name_.empty()) throw InputError(el.loc, "sensor", "needs a name");
    if (!el.link.empty() && el.link != "base")
      throw InputError(el.loc, "sensor", "attitude and rate sensors measure the base (link '" + el.link + "' given)");
    const std::string type = p.string("type");
    if (type == "attitude") attitude_ = true;
    else if (type != "rate") p.fail("type", "expected attitude or rate, got '" + type + "'");
    noise_ = p.non_negative("noise", 0.0);
    bias_ = p.vec3("bias", Vec3::Zero());
    period_ = p.positive("period", spec.physics.dt);
    dt_ = spec.physics.dt;
    try {
      schedule_ = StepSchedule::period(period_, dt_);  // the one rule: whole steps, or the nearest step
    } catch (const std::invalid_argument&) {
      p.fail("period", fmt::format("{} s is shorter than the time step dt = {} s", period_, dt_));
    }
    p.reject_unread();
    key_q_ = "sensor." + name_ + ".q";
    key_w_ = "sensor." + name_ + ".w";
  }

  const std::string& name() const override { return name_; }
  void apply(StageState&) override {}

  // Samples the state the next step starts from: after the step's mass changes and the
  // momentum kept with them (a transfer changes the rates).
  void observe(double t) override {
    // Sample m at step k_m of the period (tvsim/schedule.h: every n-th step when the period
    // is n steps), counted in steps like the world's clock, so no round-off accumulates.
    // The first call (the end of step 1) takes sample 0, due at t = 0.
    const long m = schedule_.last_event(std::lround(t / dt_));
    if (m < next_) return;
    next_ = m + 1;
    Vec3 n(rng_.normal(), rng_.normal(), rng_.normal());
    n = bias_ + noise_ * n;
    sampled_ = true;
    if (attitude_) {
      const Quat q = plant_.base_pose().q;
      const double a = n.norm();
      const Quat dq = a > 0 ? Quat(Eigen::AngleAxisd(a, n / a)) : Quat::Identity();
      q_ = (q * dq).normalized();
      if (q_.w() < 0) q_.coeffs() = -q_.coeffs();
    } else {
      w_ = plant_.base_angular_velocity() + n;
    }
  }

  bool truth(std::string_view key, VecX& v) const override {
    if (attitude_ && key == key_q_) {
      const Quat q = sampled_ ? q_ : plant_.base_pose().q;
      v = Vec4(q.w(), q.x(), q.y(), q.z());
      return true;
    }
    if (!attitude_ && key == key_w_) { v = sampled_ ? w_ : plant_.base_angular_velocity(); return true; }
    return false;
  }

  void declare_channels(Channels& ch, const std::function<const double*()>&) override {
    const std::string b = plant_.name() + "." + name_ + ".";
    const ElementKind& K = element_kind("sensor");
    const char* wxyz[4] = {"w", "x", "y", "z"};
    if (attitude_) {
      for (int c = 0; c < 4; ++c)
        add_channel(ch, K, "q<c>", b + "q" + wxyz[c], [this, c] { return c == 0 ? q_.w() : q_.vec()[c - 1]; }, false,
                    wxyz[c]);
    } else {
      for (int c = 0; c < 3; ++c)
        add_channel(ch, K, "w<c>", b + "w" + wxyz[c + 1], [this, c] { return w_[c]; }, false, wxyz[c + 1]);
    }
  }

 private:
  BulletPlant& plant_;
  Rng rng_;
  std::string name_, key_q_, key_w_;
  bool attitude_ = false, sampled_ = false;
  double noise_ = 0, period_ = 0, dt_ = 0;
  StepSchedule schedule_;
  long next_ = 0;  // index of the next sample
  Vec3 bias_ = Vec3::Zero(), w_ = Vec3::Zero();
  Quat q_ = Quat::Identity();
};

}  // namespace

std::unique_ptr<Effector> make_sensor(const ElementSpec& el, const SceneSpec& spec, BulletPlant& plant) {
  return std::make_unique<Sensor>(el, spec, plant);
}

}  // namespace tvsim
