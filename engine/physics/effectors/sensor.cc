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
#include "engine/physics/effectors/effectors.h"

namespace tvsim {

namespace {

class Sensor final : public Effector {
 public:
  Sensor(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant) : plant_(plant) {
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
    rng_ = plant.random_stream("sensor." + plant.name() + "." + name_);
  }

  const std::string& name() const override { return name_; }
  void apply(StageState&) override {}

  // Discrete state: the index of the next sample, whether one was taken, the held sample
  // (rate: w x y z [rad/s] in 0..2; attitude: the quaternion w x y z in 0..3).
  enum { kNext, kSampled, kValue, kDiscrete = kValue + 4 };
  int discrete_size() const override { return kDiscrete; }
  void initial_discrete(double* d) const override {
    for (int k = 0; k < kDiscrete; ++k) d[k] = 0.0;
    d[kValue] = attitude_ ? 1.0 : 0.0;  // identity quaternion
  }

  // Samples the state the next step starts from: after the step's mass changes and the
  // momentum kept with them (a transfer changes the rates).
  void observe(double t, EffectorRun& run) override {
    double* d = run.d;
    // Sample m at step k_m of the period (tvsim/schedule.h: every n-th step when the period
    // is n steps), counted in steps like the world's clock, so no round-off accumulates.
    // The first call (the end of step 1) takes sample 0, due at t = 0.
    const long m = schedule_.last_event(std::lround(t / dt_));
    if (double(m) < d[kNext]) return;
    d[kNext] = double(m + 1);
    Rng& rng = run.random(rng_);
    Vec3 n(rng.normal(), rng.normal(), rng.normal());
    n = bias_ + noise_ * n;
    d[kSampled] = 1.0;
    if (attitude_) {
      const Quat q = plant_.base_pose().q;
      const double a = n.norm();
      const Quat dq = a > 0 ? Quat(Eigen::AngleAxisd(a, n / a)) : Quat::Identity();
      Quat qm = (q * dq).normalized();
      if (qm.w() < 0) qm.coeffs() = -qm.coeffs();
      d[kValue] = qm.w(); d[kValue + 1] = qm.x(); d[kValue + 2] = qm.y(); d[kValue + 3] = qm.z();
    } else {
      const Vec3 w = plant_.base_angular_velocity() + n;
      for (int k = 0; k < 3; ++k) d[kValue + k] = w[k];
    }
  }

  bool truth(std::string_view key, VecX& v, const EffectorState& st) const override {
    const double* d = st.d;
    const bool sampled = d[kSampled] != 0.0;
    if (attitude_ && key == key_q_) {
      if (sampled) v = Vec4(d[kValue], d[kValue + 1], d[kValue + 2], d[kValue + 3]);
      else { const Quat q = plant_.base_pose().q; v = Vec4(q.w(), q.x(), q.y(), q.z()); }
      return true;
    }
    if (!attitude_ && key == key_w_) {
      v = sampled ? Vec3(d[kValue], d[kValue + 1], d[kValue + 2]) : plant_.base_angular_velocity();
      return true;
    }
    return false;
  }

  void declare_channels(Channels& ch, const std::function<EffectorState()>& now) override {
    const std::string b = plant_.name() + "." + name_ + ".";
    const ElementKind& K = element_kind("sensor");
    const char* wxyz[4] = {"w", "x", "y", "z"};
    if (attitude_) {
      for (int c = 0; c < 4; ++c)
        add_channel(ch, K, "q<c>", b + "q" + wxyz[c], [now, c] { return now().d[kValue + c]; }, false, wxyz[c]);
    } else {
      for (int c = 0; c < 3; ++c)
        add_channel(ch, K, "w<c>", b + "w" + wxyz[c + 1], [now, c] { return now().d[kValue + c]; }, false, wxyz[c + 1]);
    }
  }

 private:
  const PlantView& plant_;
  int rng_ = -1;
  std::string name_, key_q_, key_w_;
  bool attitude_ = false;
  double noise_ = 0, period_ = 0, dt_ = 0;
  StepSchedule schedule_;
  Vec3 bias_ = Vec3::Zero();
};

}  // namespace

std::unique_ptr<Effector> make_sensor(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant) {
  return std::make_unique<Sensor>(el, spec, plant);
}

}  // namespace tvsim
