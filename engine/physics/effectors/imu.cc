// The inertial measurement unit: the model is in imu.h.
#include "engine/physics/effectors/imu.h"

#include <cmath>

#include "tvsim/error.h"
#include "engine/physics/effectors/effectors.h"

namespace tvsim {

namespace {

class Imu final : public Effector {
 public:
  // Discrete state: the next sample index of each instrument, the held outputs, the
  // Gauss-Markov and random-walk biases, the sensor point's velocity at the last
  // accelerometer sample, whether each instrument has sampled.
  enum {
    kGyroNext, kAccelNext, kGyro, kAccel = kGyro + 3, kGauss = kAccel + 3, kWalk = kGauss + 3,
    kAccelWalk = kWalk + 3, kVPrev = kAccelWalk + 3, kHaveV = kVPrev + 3, kGyroSampled, kDiscrete
  };

  Imu(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant) : plant_(plant), gravity_(spec.physics.gravity) {
    const ParamMap& p = el.params;
    name_ = el.name;
    if (name_.empty()) throw InputError(el.loc, "imu", "needs a name");
    link_ = plant.link_index(el.link);
    if (link_ == -2) throw InputError(el.loc, "imu", "body '" + plant.name() + "' has no link '" + el.link + "'");
    frame_.p = p.vec3("pos", Vec3::Zero());
    frame_.q = read_orientation(p);
    gyro_T_ = 1.0 / p.positive("gyro_rate", 1.0 / spec.physics.dt);
    accel_T_ = 1.0 / p.positive("accel_rate", 1.0 / spec.physics.dt);
    for (const char* r : {"gyro_rate", "accel_rate"})
      if (p.has(r) && p.number(r) > 1.0 / spec.physics.dt * (1 + 1e-9))
        p.fail(r, "exceeds the physics rate 1/dt: an instrument samples at most once per step");
    arw_ = p.non_negative("gyro_arw", 0.0);
    bias_inst_ = p.non_negative("gyro_bias_instability", 0.0);
    bias_time_ = p.positive("gyro_bias_time", 100.0);
    rrw_ = p.non_negative("gyro_rrw", 0.0);
    gyro_bias_ = p.vec3("gyro_bias", Vec3::Zero());
    vrw_ = p.non_negative("accel_noise", 0.0);
    accel_bias_ = p.vec3("accel_bias", Vec3::Zero());
    accel_walk_ = p.non_negative("accel_bias_walk", 0.0);
    p.reject_unread();
    gyro_rng_ = plant.random_stream("imu." + plant.name() + "." + name_ + ".gyro");
    accel_rng_ = plant.random_stream("imu." + plant.name() + "." + name_ + ".accel");
    key_w_ = "imu." + name_ + ".w";
    key_sensor_w_ = "sensor." + name_ + ".w";
    key_f_ = "imu." + name_ + ".f";
  }

  const std::string& name() const override { return name_; }
  int discrete_size() const override { return kDiscrete; }
  void apply(StageState&) override {}

  // The stationary Gauss-Markov bias starts from its distribution: drawn at the first sample.
  double gm_sigma() const { return bias_inst_ / kGaussMarkovAdevPeak; }

  void observe(double t, EffectorRun& run) override {
    double* d = run.d;
    const Pose X = plant_.link_pose(link_) * frame_;   // world_T_sensor
    const Mat3 RsT = X.q.toRotationMatrix().transpose();
    // Samples at n * T (products, as the world's clock).
    if (t + 1e-9 * gyro_T_ >= d[kGyroNext] * gyro_T_) {
      Rng& rng = run.random(gyro_rng_);
      const bool first = d[kGyroSampled] == 0.0;
      d[kGyroNext] = double(long(std::floor(t / gyro_T_ + 1e-9)) + 1);
      const double a = std::exp(-gyro_T_ / bias_time_), s = gm_sigma();
      const Vec3 w = RsT * plant_.link_angular_velocity(link_);
      for (int k = 0; k < 3; ++k) {
        const double n = rng.normal(), e = rng.normal(), r = rng.normal();
        double& gm = d[kGauss + k];
        gm = first ? s * e : a * gm + s * std::sqrt(1.0 - a * a) * e;
        if (!first) d[kWalk + k] += rrw_ * std::sqrt(gyro_T_) * r;
        d[kGyro + k] = w[k] + gyro_bias_[k] + gm + d[kWalk + k] + arw_ / std::sqrt(gyro_T_) * n;
      }
      d[kGyroSampled] = 1.0;
    }
    if (t + 1e-9 * accel_T_ >= d[kAccelNext] * accel_T_) {
      Rng& rng = run.random(accel_rng_);
      d[kAccelNext] = double(long(std::floor(t / accel_T_ + 1e-9)) + 1);
      const Vec3 v = plant_.link_point_velocity(link_, frame_.p);
      if (d[kHaveV] != 0.0) {
        const Vec3 f = RsT * Vec3((v - Vec3(d[kVPrev], d[kVPrev + 1], d[kVPrev + 2])) / accel_T_ - gravity_);
        for (int k = 0; k < 3; ++k) {
          const double n = rng.normal(), r = rng.normal();
          d[kAccelWalk + k] += accel_walk_ * std::sqrt(accel_T_) * r;
          d[kAccel + k] = f[k] + accel_bias_[k] + d[kAccelWalk + k] + vrw_ / std::sqrt(accel_T_) * n;
        }
      }
      for (int k = 0; k < 3; ++k) d[kVPrev + k] = v[k];
      d[kHaveV] = 1.0;
    }
  }

  bool truth(std::string_view key, VecX& v, const EffectorState& st) const override {
    if (key == key_w_ || key == key_sensor_w_) { v = Vec3(st.d[kGyro], st.d[kGyro + 1], st.d[kGyro + 2]); return true; }
    if (key == key_f_) { v = Vec3(st.d[kAccel], st.d[kAccel + 1], st.d[kAccel + 2]); return true; }
    return false;
  }

  void declare_channels(Channels& ch, const std::function<EffectorState()>& now) override {
    const std::string b = plant_.name() + "." + name_ + ".";
    const char* xyz[3] = {"x", "y", "z"};
    const ElementKind& K = element_kind("imu");
    for (int k = 0; k < 3; ++k) {
      add_channel(ch, K, "gyro.<c>", b + "gyro." + xyz[k], [now, k] { return now().d[kGyro + k]; }, false, xyz[k]);
      add_channel(ch, K, "accel.<c>", b + "accel." + xyz[k], [now, k] { return now().d[kAccel + k]; }, false, xyz[k]);
    }
  }

 private:
  const PlantView& plant_;
  std::string name_, key_w_, key_sensor_w_, key_f_;
  int link_ = -1, gyro_rng_ = -1, accel_rng_ = -1;
  Pose frame_;                 // sensor frame in the link frame
  Vec3 gravity_ = Vec3::Zero();
  double gyro_T_ = 0, accel_T_ = 0;
  double arw_ = 0, bias_inst_ = 0, bias_time_ = 100, rrw_ = 0, vrw_ = 0, accel_walk_ = 0;
  Vec3 gyro_bias_ = Vec3::Zero(), accel_bias_ = Vec3::Zero();
};

}  // namespace

std::unique_ptr<Effector> make_imu(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant) {
  return std::make_unique<Imu>(el, spec, plant);
}

}  // namespace tvsim
