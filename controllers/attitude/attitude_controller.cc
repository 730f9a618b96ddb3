#include "controllers/attitude/attitude_controller.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include "controllers/common/text.h"
#include "tvsim/attitude.h"

namespace tvsim {

namespace att = tvsim::attitude;

namespace {

// n x n gain: 1 number (scalar times I), n numbers (diagonal) or n^2 (row-major, symmetric).
// Must be positive definite (or semi-definite when allow_zero).
MatX read_gain(const ParamMap& p, const std::string& name, int n, double fallback, bool allow_zero) {
  p.check_default(name, number_to_string(fallback));
  MatX G = fallback * MatX::Identity(n, n);
  if (p.has(name)) {
    const VecX v = p.vector(name);
    if (v.size() == 1) {
      G = v[0] * MatX::Identity(n, n);
    } else if (v.size() == n) {
      G = v.asDiagonal();
    } else if (v.size() == n * n) {
      for (int r = 0; r < n; ++r)
        for (int c = 0; c < n; ++c) G(r, c) = v[n * r + c];
      if ((G - G.transpose()).cwiseAbs().maxCoeff() > 1e-12 * G.cwiseAbs().maxCoeff())
        p.fail(name, "a full gain matrix must be symmetric");
    } else {
      p.fail(name, text::cat("expected 1 (scalar), ", n, " (diagonal) or ", n * n, " (row-major) numbers, got ", v.size()));
    }
  }
  Eigen::SelfAdjointEigenSolver<MatX> es(G);
  const double lo = es.eigenvalues().minCoeff();
  if (allow_zero ? lo < 0.0 : !(lo > 0.0))
    p.fail(name, allow_zero ? "the gain must be positive semi-definite" : "the gain must be positive definite");
  return G;
}

Mat3 truth_mat3(const VecX& v) {
  Mat3 m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = v[3 * r + c];
  return m;
}

// Final inertia H if the plant knows it, else the current composite inertia.
Mat3 reference_inertia(const Plant& plant) {
  VecX v;
  if (plant.truth("H", v) && v.size() == 9) return truth_mat3(v);
  return plant.composite().inertia;
}

const char* kAxis[3] = {"x", "y", "z"};
const char* kParam[6] = {"H11", "H12", "H13", "H22", "H23", "H33"};

}  // namespace

double sac_kappa(double sigma, double s_squared, double phi) {
  if (!(s_squared > 0.0) || !(sigma > 0.0)) return 0.0;   // kappa = 0 for sigma <= 0 (both laws)
  if (phi <= 0.0) return sigma / s_squared;                // sign law: sigma (1 + sign sigma) / (2 s^T s)
  return sigma * std::min(1.0, sigma / phi) / s_squared;   // boundary layer: sigma_+ sat(sigma_+ / phi) / s^T s
}

void AttitudeController::init(ControllerContext& ctx) {
  name_ = ctx.name;
  const ParamMap& p = *ctx.params;
  Lambda_ = read_gain(p, "Lambda", 3, 1.0, false);
  P_ = read_gain(p, "P", 3, 10.0, false);
  Gamma_ = read_gain(p, "Gamma", 6, 1.0, false);
  ahat0_ = p.vector("ahat0", VecX(VecX::Zero(6)));
  const std::string law = p.string("law", "sign");
  if (law == "sign") law_ = Law::Sign;
  else if (law == "sat") law_ = Law::Sat;
  else p.fail("law", text::cat("expected sign or sat, got '", law, "'"));
  phi_ = p.positive("phi", 1e-2);
  const std::string rep = p.string("representation", "gibbs");
  if (rep == "gibbs") rep_ = att::Representation::Gibbs;
  else if (rep == "mrp") rep_ = att::Representation::Mrp;
  else p.fail("representation", text::cat("expected gibbs or mrp, got '", rep, "'"));
  transient_ = p.non_negative("transient", 10.0);
  const std::string hd = p.string("hdot", "auto");
  if (hd == "auto") hdot_ = HdotMode::Auto;
  else if (hd == "true") hdot_ = HdotMode::On;
  else if (hd == "false") hdot_ = HdotMode::Off;
  else p.fail("hdot", text::cat("expected auto, true or false, got '", hd, "'"));
  xd_ = DesiredAttitude::from_params(p);
  attitude_key_ = rate_key_ = "";
  for (const char* which : {"attitude_sensor", "rate_sensor"}) {
    const std::string s = p.string(which, "truth");
    if (s.empty() || s == "truth") continue;
    const bool is_att = std::string(which) == "attitude_sensor";
    const std::string key = "sensor." + s + (is_att ? ".q" : ".w");
    VecX v;
    if (ctx.plant && !(ctx.plant->truth(key, v) && v.size() == (is_att ? 4 : 3)))
      p.fail(which, text::cat("the plant has no ", is_att ? "attitude" : "rate", " sensor named '", s, "'"));
    (is_att ? attitude_key_ : rate_key_) = key;
  }
  p.reject_unread();

  if (ctx.plant) a_true_ = att::inertia_to_params(reference_inertia(*ctx.plant));

  if (ctx.channels) {
    Channels& ch = *ctx.channels;
    const std::string& n = name_;
    for (int i = 0; i < 3; ++i) {
      ch.add(n + ".err." + kAxis[i], "rad", "attitude error, rotation vector component " + std::string(kAxis[i]) + " (body axes)", [this, i] { return err_[i]; });
      ch.add(n + ".xt." + kAxis[i], "1", "attitude error in the law's coordinates (Gibbs vector or MRP), " + std::string(kAxis[i]), [this, i] { return tr_.xt[i]; });
      ch.add(n + ".rate_err." + kAxis[i], "rad/s", "body rate error, " + std::string(kAxis[i]) + " (body axes)", [this, i] { return rate_err_[i]; });
      ch.add(n + ".s." + kAxis[i], "1/s", "sliding variable s = xt_dot + Lambda xt, " + std::string(kAxis[i]), [this, i] { return tr_.s[i]; });
      ch.add(n + ".tau." + kAxis[i], "N m", "commanded torque F1, " + std::string(kAxis[i]) + " (body axes)", [this, i] { return tau_[i]; });
    }
    ch.add(n + ".err", "rad", "attitude error angle (the rotation from the desired attitude)", [this] { return err_.norm(); });
    ch.add(n + ".V", "J", "Lyapunov function", [this] { return V_; });
    ch.add(n + ".sigma", "W", "adaptation term s^T Y ahat (0 without adaptation)", [this] { return sigma_; });        // s^T Y ahat (0 without adaptation)
    ch.add(n + ".kappa", "N m s", "switching gain (0 without switching)", [this] { return kappa_; });    // switching gain (0 without switching)
    // Every law publishes the inertia parameters it uses, so one scene's plots serve all:
    // the estimate (adaptive laws), the true H1(t) (oracle), zeros (PD, which uses none).
    for (int j = 0; j < 6; ++j) {
      ch.add(n + ".ahat." + kParam[j], "kg m^2", "inertia parameter " + std::string(kParam[j]) + " the law uses (estimate, truth for the oracle, 0 for PD)", [this, j] { return ahat_[j]; });
      ch.add(n + ".aerr." + kParam[j], "kg m^2", "error of the inertia parameter " + std::string(kParam[j]) + " (used less true)", [this, j] { return ahat_[j] - a_true_[j]; });
    }
    declare_law_channels(ch);
  }
  reset();
}

void AttitudeController::reset() {
  ahat_ = adaptive() ? ahat0_ : attitude::Vec6(attitude::Vec6::Zero());
  ahat_rate_.setZero();
  have_prev_ = false;
  t_prev_ = 0.0;
  tr_ = Tracking{};
  err_ = rate_err_ = tau_ = tau_prev_ = Vec3::Zero();
  V_ = kappa_ = sigma_ = 0.0;
  err_sq_sum_ = err_peak_ = tau_sq_sum_ = tau_peak_ = tau_tv_ = 0.0;
  n_after_ = n_all_ = 0;
  t_first_ = t_last_ = t_last_above_ = 0.0;
  kappa_peak_ = 0.0;
  tau_sq_after_ = ks_sq_after_ = ps_sq_after_ = 0.0;
  kappa_on_after_ = 0;
  kappa_after_.clear();
}

void AttitudeController::update(double t, Plant& plant) {
  const Quat q_true = plant.base_pose().q.normalized();
  Quat q = q_true;
  Vec3 w = plant.base_angular_velocity();
  VecX meas;
  if (!attitude_key_.empty() && plant.truth(attitude_key_, meas) && meas.size() == 4)
    q = Quat(meas[0], meas[1], meas[2], meas[3]).normalized();
  if (!rate_key_.empty() && plant.truth(rate_key_, meas) && meas.size() == 3) w = meas;

  Tracking& tr = tr_;
  tr.t = t;
  tr.xd = xd_.value(t);
  tr.xd_dot = xd_.rate(t);
  tr.xd_ddot = xd_.accel(t);
  tr.k = att::kinematic_state(rep_, att::params_from_quat(rep_, q, tr.xd), w);
  tr.xt = tr.k.x - tr.xd;
  tr.xt_dot = tr.k.xdot - tr.xd_dot;
  tr.s = tr.xt_dot + Lambda_ * tr.xt;
  tr.xr_dot = tr.xd_dot - Lambda_ * tr.xt;
  tr.xr_ddot = tr.xd_ddot - Lambda_ * tr.xt_dot;
  tr.Y = att::attitude_regressor(tr.k, tr.xr_dot, tr.xr_ddot);

  // Adaptation, seed 000 eq. (15): explicit Euler over the held interval with the rate
  // computed at the previous update.
  if (adaptive() && have_prev_) ahat_ += (t - t_prev_) * ahat_rate_;
  const Mat3 H_ref = reference_inertia(plant);
  a_true_ = att::inertia_to_params(H_ref);

  tau_ = control(tr, plant);
  plant.set_base_torque(tau_);
  if (adaptive()) ahat_rate_ = -Gamma_ * tr.Y.transpose() * tr.s;

  // Errors for logs and metrics: rotation vector of body relative to desired [rad], and
  // the angular velocity error in body axes [rad/s].
  const Quat qd = att::quat_from_params(rep_, tr.xd);
  const Quat dq = qd.conjugate() * q_true;
  err_ = att::rotvec_from_quat(dq);
  const Vec3 wd = att::kinematics_inverse(rep_, tr.xd) * tr.xd_dot;
  rate_err_ = plant.base_angular_velocity() - dq.conjugate() * wd;

  // Lyapunov function, seed 000 eq. (10): V = 1/2 s^T H* s + 1/2 at^T Gamma^-1 at.
  V_ = 0.5 * tr.s.dot(att::h_star(tr.k, H_ref) * tr.s);
  if (adaptive()) {
    const att::Vec6 at = ahat_ - a_true_;
    V_ += 0.5 * at.dot(Gamma_.llt().solve(at));
  }

  // Metrics.
  const double e = err_.norm();
  if (n_all_ == 0) t_first_ = t;
  t_last_ = t;
  if (e > 1e-4) t_last_above_ = t;
  if (t >= transient_) {
    err_sq_sum_ += e * e;
    err_peak_ = std::max(err_peak_, e);
    ++n_after_;
    tau_sq_after_ += tau_.squaredNorm();
    ks_sq_after_ += kappa_ * kappa_ * tr.s.squaredNorm();
    ps_sq_after_ += (P_ * tr.s).squaredNorm();
    if (kappa_ > 0.0) ++kappa_on_after_;
    kappa_after_.push_back(kappa_);
  }
  tau_sq_sum_ += tau_.squaredNorm();
  tau_peak_ = std::max(tau_peak_, tau_.cwiseAbs().maxCoeff());
  if (n_all_ > 0) tau_tv_ += (tau_ - tau_prev_).cwiseAbs().sum();
  tau_prev_ = tau_;
  kappa_peak_ = std::max(kappa_peak_, kappa_);
  ++n_all_;
  have_prev_ = true;
  t_prev_ = t;
}

void AttitudeController::finish(Metrics& m) {
  const std::string n = name_ + ".";
  const double nan = std::numeric_limits<double>::quiet_NaN();
  m.set(n + "transient", transient_, "s");
  m.set(n + "err_rms", n_after_ ? std::sqrt(err_sq_sum_ / double(n_after_)) : nan, "rad");
  m.set(n + "err_peak", n_after_ ? err_peak_ : nan, "rad");
  m.set(n + "err_final", err_.norm(), "rad");
  m.set(n + "t_last_err_above_1e-4", t_last_above_, "s");  // the last update with |error| > 1e-4 rad
  m.set(n + "tau_rms", n_all_ ? std::sqrt(tau_sq_sum_ / double(n_all_)) : nan, "N m");
  m.set(n + "tau_peak", tau_peak_, "N m");
  const double span = t_last_ - t_first_;
  m.set(n + "tau_tv_rate", span > 0.0 ? tau_tv_ / span : nan, "N m/s");
  if (adaptive()) {
    const double aerr = (ahat_ - a_true_).norm();
    m.set(n + "aerr_final", aerr, "kg m^2");
    m.set(n + "aerr_final_rel", aerr / a_true_.norm(), "1");
  }
  m.set(n + "V_final", V_, "J");
  // A law without the switching gain has no kappa to peak (null with the reason, not 0).
  if (switching()) m.set(n + "kappa_peak", kappa_peak_, "N m s");
  else m.unavailable(n + "kappa_peak", "N m s", "this law has no switching gain (kappa is sac's)");
  // After the transient: the RMS torque, and how much feedback the switching gain adds to P's
  // (RMS |kappa s| / RMS |P s| in the coordinates of F1, the share of updates with kappa > 0,
  // and the median of kappa against the mean of P's eigenvalues); 0 for the laws without kappa.
  m.set(n + "tau_rms_after", n_after_ ? std::sqrt(tau_sq_after_ / double(n_after_)) : nan, "N m");
  m.set(n + "kappa_s_to_P_s", ps_sq_after_ > 0.0 ? std::sqrt(ks_sq_after_ / ps_sq_after_) : nan, "1");
  m.set(n + "kappa_active", n_after_ ? double(kappa_on_after_) / double(n_after_) : nan, "1");
  if (!kappa_after_.empty()) {
    std::vector<double> k = kappa_after_;
    std::nth_element(k.begin(), k.begin() + long(k.size() / 2), k.end());
    m.set(n + "kappa_median_to_P", k[k.size() / 2] / (P_.trace() / 3.0), "1");
  } else {
    m.set(n + "kappa_median_to_P", nan, "1");
  }
}

// ---------------------------------------------------------------- the laws

namespace {

// SAC (switching gain) and Slotine-Li (constant gain): same regressor and adaptation.
class AdaptiveAttitude : public AttitudeController {
 public:
  explicit AdaptiveAttitude(bool switching) : switching_(switching) {}

 protected:
  bool adaptive() const override { return true; }
  bool switching() const override { return switching_; }

  Vec3 control(const Tracking& tr, Plant& plant) override {
    (void)plant;
    const Vec3 Ya = tr.Y * ahat_;
    sigma_ = tr.s.dot(Ya);
    Vec3 F1 = Ya - P_ * tr.s;
    if (switching_) {
      // seed 000 eqs. (29)-(30): kD = P + kappa I
      kappa_ = sac_kappa(sigma_, tr.s.squaredNorm(), law_ == Law::Sat ? phi_ : 0.0);
      F1 -= kappa_ * tr.s;
    }
    return tr.k.J.transpose() * F1;
  }

 private:
  bool switching_;
};

class PdAttitude : public AttitudeController {
 protected:
  Vec3 control(const Tracking& tr, Plant& plant) override {
    (void)plant;
    return tr.k.J.transpose() * (-P_ * tr.s);
  }
};

// Oracle: the true H1(t) (plant.truth("H1"), else the composite inertia) in the regressor.
class ComputedTorqueAttitude : public AttitudeController {
 protected:
  Vec3 control(const Tracking& tr, Plant& plant) override {
    VecX v;
    const Mat3 H1 = plant.truth("H1", v) && v.size() == 9 ? truth_mat3(v) : plant.composite().inertia;
    const Mat3 H1dot = plant.truth("H1dot", v) && v.size() == 9 ? truth_mat3(v) : plant.composite_inertia_rate();
    bool with_hdot = true;  // a physical plant has d(H w)/dt = tau
    if (hdot_ == HdotMode::Off) with_hdot = false;
    else if (hdot_ == HdotMode::Auto && plant.truth("hdot_term", v) && v.size() == 1) with_hdot = v[0] != 0.0;
    ahat_ = att::inertia_to_params(H1);  // what the law uses, for the log
    const Vec3 F1 = tr.Y * ahat_ - P_ * tr.s;
    Vec3 tau = tr.k.J.transpose() * F1;
    if (with_hdot) tau += H1dot * tr.k.w;
    return tau;
  }
};

}  // namespace

std::unique_ptr<Controller> make_sac_controller() { return std::make_unique<AdaptiveAttitude>(true); }
std::unique_ptr<Controller> make_adaptive_slotine_li_controller() { return std::make_unique<AdaptiveAttitude>(false); }
std::unique_ptr<Controller> make_pd_attitude_controller() { return std::make_unique<PdAttitude>(); }
std::unique_ptr<Controller> make_computed_torque_attitude_controller() {
  return std::make_unique<ComputedTorqueAttitude>();
}

ParamDecls attitude_params(const std::string& summary) {
  using enum ParamType;
  return ParamDecls(summary)
      .optional("Lambda", Numbers, "1/s", "1", "s = xt_dot + Lambda xt: 1 number (times I), 3 (diagonal) or 9 (row-major, symmetric)")
      .optional("P", Numbers, "N m s", "10", "gain on s, positive definite: 1, 3 or 9 numbers")
      .optional("Gamma", Numbers, "kg m^2 s^2", "1", "adaptation gain, positive definite: 1, 6 or 36 numbers (adaptive laws)")
      .optional("ahat0", Numbers, "kg m^2", "0 0 0 0 0 0", "initial estimate of H11 H12 H13 H22 H23 H33 (adaptive laws)").count(6)
      .choice("law", {"sign", "sat"}, "sign", "sac's switching gain: the sign law, or a boundary layer of width phi")
      .optional("phi", Number, "W", "0.01", "boundary layer of law=sat: kappa s^T s = sigma_+ sat(sigma_+ / phi), > 0")
      .choice("representation", {"gibbs", "mrp"}, "gibbs", "kinematic coordinates x: Gibbs vector or modified Rodrigues parameters")
      .optional("transient", Number, "s", "10", "error and torque metrics are taken from this time on")
      .choice("hdot", {"auto", "true", "false"}, "auto",
              "computed_torque_attitude: add H1dot w (auto: when the plant's dynamics has the term)")
      .optional("xd_offset", Numbers, "1", "0 0 0", "desired x_d(t) = xd_offset + sum_k xd_amp_k sin(xd_omega_k t + xd_phase_k), per axis").count(3)
      .optional("xd_amp", Numbers, "1", "(the paper's example)", "amplitudes, 3 numbers (x y z) per term; with xd_omega")
      .optional("xd_omega", Numbers, "rad/s", "(the paper's example)", "angular frequencies, as many as xd_amp")
      .optional("xd_phase", Numbers, "rad", "(0 for every term)", "phases, as many as xd_amp")
      .optional("attitude_sensor", String, "", "truth", "a <sensor> (star tracker) whose attitude the law reads, or truth")
      .optional("rate_sensor", String, "", "truth", "a <sensor> (gyro) whose body rates the law reads, or truth");
}

}  // namespace tvsim
