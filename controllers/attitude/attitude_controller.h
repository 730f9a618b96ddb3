// Attitude tracking controllers of seed 000 and their baselines (docs/math.md section 3), all in
// the kinematic coordinates x (Gibbs vector by default, MRP as an option):
//   xt = x - x_d, s = xt_dot + Lambda xt, xr_dot = xd_dot - Lambda xt, xr_ddot = xd_ddot - Lambda xt_dot
// and tau = J^T F1 sent to plant.set_base_torque (held until the next update).
//
//   sac                       F1 = Y ahat - kD s, kD = P + kappa I (seed 000, eq. 29; kappa: sac_kappa below),
//                             ahat_dot = -Gamma Y^T s (eq. 15)
//   adaptive_slotine_li       F1 = Y ahat - P s, same adaptation (constant gain)
//   pd_attitude               F1 = -P s
//   computed_torque_attitude  F1 = Y(a1(t)) - P s with the true H1(t) (oracle), plus
//                             H1dot w when the plant's dynamics has that term
//
// All four read the same parameters, so one scene switches between them by type:
//   Lambda [1/s] (1, 3 or 9 numbers), P [N m s] (1, 3 or 9), Gamma (1, 6 or 36),
//   ahat0 [kg m^2] (6: H11 H12 H13 H22 H23 H33, default 0), law = sign|sat, phi [W]
//   (width of the boundary layer 0 < sigma < phi of the sat law), representation = gibbs|mrp, transient [s]
//   (metrics are taken after it, default 10), hdot = auto|true|false (oracle only),
//   xd_offset, xd_amp, xd_omega, xd_phase (desired_attitude.h),
//   attitude_sensor, rate_sensor (names of <sensor> elements; default or "truth": the truth).
//
// Attitude from plant.base_pose().q (world_R_body), rates from plant.base_angular_velocity()
// (body axes), or, with attitude_sensor / rate_sensor, the measured ones:
// plant.truth("sensor.<name>.q") (w x y z) and plant.truth("sensor.<name>.w") [rad/s].
// Errors in logs and metrics are always against the true attitude. The "truth" a (final
// inertia) for V and the parameter error is plant.truth("H") when the plant knows it, else
// plant.composite().inertia (current).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "controllers/attitude/desired_attitude.h"
#include "controllers/common/attitude_regressor.h"
#include "tvsim/controller.h"

namespace tvsim {

class AttitudeController : public Controller {
 public:
  void init(ControllerContext& ctx) override;
  void reset() override;
  void update(double t, Plant& plant) override;
  void finish(Metrics& metrics) override;

  // What one update computed (also what the tests look at).
  struct Tracking {
    double t = 0.0;
    attitude::KinematicState k;
    Vec3 xd = Vec3::Zero(), xd_dot = Vec3::Zero(), xd_ddot = Vec3::Zero();
    Vec3 xt = Vec3::Zero(), xt_dot = Vec3::Zero(), s = Vec3::Zero();
    Vec3 xr_dot = Vec3::Zero(), xr_ddot = Vec3::Zero();
    attitude::Mat36 Y = attitude::Mat36::Zero();
  };
  const Tracking& tracking() const { return tr_; }
  const attitude::Vec6& ahat() const { return ahat_; }
  double lyapunov() const { return V_; }        // [J], NaN when no truth is known
  double error_angle() const { return err_.norm(); }  // [rad]
  const Vec3& torque() const { return tau_; }   // commanded [N m]
  double kappa() const { return kappa_; }

 protected:
  // The law: body torque [N m] from the tracking state; may read the plant (oracle).
  virtual Vec3 control(const Tracking& tr, Plant& plant) = 0;
  virtual bool adaptive() const { return false; }
  virtual bool switching() const { return false; }  // has SAC's switching gain kappa
  virtual void declare_law_channels(Channels& ch) { (void)ch; }

  enum class Law { Sign, Sat };
  enum class HdotMode { Auto, On, Off };

  std::string name_;
  Mat3 Lambda_ = Mat3::Identity(), P_ = Mat3::Identity();
  attitude::Mat6 Gamma_ = attitude::Mat6::Identity();
  attitude::Vec6 ahat0_ = attitude::Vec6::Zero();
  Law law_ = Law::Sign;
  double phi_ = 1e-2;
  attitude::Representation rep_ = attitude::Representation::Gibbs;
  double transient_ = 10.0;
  HdotMode hdot_ = HdotMode::Auto;
  DesiredAttitude xd_;
  std::string attitude_key_, rate_key_;  // "" = truth, else "sensor.<name>.q" / ".w"

  // state
  attitude::Vec6 ahat_ = attitude::Vec6::Zero();  // estimate of a (adaptive), true H1(t) (oracle), 0 (PD)
  attitude::Vec6 ahat_rate_ = attitude::Vec6::Zero();  // from the previous update
  attitude::Vec6 a_true_ = attitude::Vec6::Zero();
  bool have_prev_ = false;
  double t_prev_ = 0.0;
  Tracking tr_;
  Vec3 err_ = Vec3::Zero(), rate_err_ = Vec3::Zero(), tau_ = Vec3::Zero(), tau_prev_ = Vec3::Zero();
  double V_ = 0.0, kappa_ = 0.0, sigma_ = 0.0;

  // metrics
  double err_sq_sum_ = 0.0, err_peak_ = 0.0, tau_sq_sum_ = 0.0, tau_peak_ = 0.0, tau_tv_ = 0.0;
  long n_after_ = 0, n_all_ = 0;
  double t_first_ = 0.0, t_last_ = 0.0, t_last_above_ = 0.0;
  double kappa_peak_ = 0.0;
  // After the transient: the torque, and SAC's switching feedback kappa s against P s (in F1).
  double tau_sq_after_ = 0.0, ks_sq_after_ = 0.0, ps_sq_after_ = 0.0;
  long kappa_on_after_ = 0;
  std::vector<double> kappa_after_;
};

std::unique_ptr<Controller> make_sac_controller();
std::unique_ptr<Controller> make_adaptive_slotine_li_controller();
std::unique_ptr<Controller> make_pd_attitude_controller();
std::unique_ptr<Controller> make_computed_torque_attitude_controller();
// The parameters all four read (one scene switches between them by type).
ParamDecls attitude_params(const std::string& summary);

// The switching gain kappa of SAC, kD = P + kappa I, with sigma = s^T Y ahat [W]:
//
//   sign law (seed 000, eq. 29):  kappa s^T s = sigma (1 + sign sigma) / 2 = max(sigma, 0)
//   boundary layer (law = sat):   kappa s^T s = sigma_+ sat(sigma_+ / phi),  sigma_+ = max(sigma, 0)
//                                 (= 0 for sigma <= 0, sigma^2 / phi on 0 < sigma < phi, sigma above)
//
// With v = 1 - m exp(-eta t) and 0 <= 1 - v <= m < 1, the Lyapunov function of eq. (10) has
//   v Vdot = (1 - v) sigma - s^T P s - kappa s^T s,
// so both laws give Vdot <= -s^T P s / v wherever sigma <= 0 or sigma >= phi (for the
// sign law: everywhere), and inside the layer 0 < sigma < phi the boundary layer gives
//   v Vdot <= -s^T P s + max_sigma [(1 - v) sigma - sigma^2 / phi] = -s^T P s + (1 - v)^2 phi / 4,
// at most m^2 phi / 4: s is ultimately bounded by s^T P s <= m^2 phi / 4 instead of going
// to 0, the price of a continuous control. kappa >= 0 always, so kD >= P.
//
// Why not the seed's sat form sigma (1 + sat(sigma / phi)) / 2: it is negative on
// -phi < sigma < 0 and, divided by s^T s -> 0, makes kappa arbitrarily negative (kD
// indefinite, V rising by up to phi / 8 / v). Why the control is continuous here: inside
// the layer |kappa s| = sigma^2 / (phi |s|) <= |Y ahat|^2 |s| / phi -> 0 as s -> 0, while the
// sign law keeps |kappa s| = sigma / |s| up to |Y ahat| and switches with the direction of s
// (the chattering the layer removes). phi <= 0 selects the sign law.
double sac_kappa(double sigma, double s_squared, double phi);

}  // namespace tvsim
