#include "dob_controller.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace example {

tvsim::ParamDecls dob_params() {
  using enum tvsim::ParamType;
  return tvsim::ParamDecls("joint tracking with a disturbance observer on a nominal inertia")
      .required("I0", Number, "kg m^2", "nominal inertia of joint 1, > 0")
      .optional("L", Number, "1/s", "200", "observer bandwidth, > 0")
      .required("Kp", Number, "N m/rad", "position gain")
      .required("Kd", Number, "N m s/rad", "rate gain")
      .optional("amplitude", Number, "rad", "0.5", "q_d = amplitude sin(2 pi frequency t)")
      .optional("frequency", Number, "Hz", "0.5", "of q_d")
      .optional("transient", Number, "s", "0.5", "tracking metrics are taken from this time on");
}

void DobController::init(tvsim::ControllerContext& ctx) {
  const tvsim::ParamMap& p = *ctx.params;
  name_ = ctx.name;
  I0_ = p.positive("I0");
  L_ = p.positive("L");  // absent: the declared default, 200
  kp_ = p.number("Kp");
  kd_ = p.number("Kd");
  amp_ = p.number("amplitude");
  freq_ = p.number("frequency");
  transient_ = p.non_negative("transient");
  h_ = ctx.period;
  dof_ = ctx.plant->dof();
  if (dof_ < 1) p.fail("I0", "the plant has no joint to drive");
  // Log channels: name, unit, meaning (log_columns.json), and how to read them. A group is
  // read by one call per logged sample; a single channel takes add(name, unit, meaning, getter).
  ctx.channels->add_group({{name_ + ".e1", "rad", "tracking error q_d - q"},
                           {name_ + ".tau1", "N m", "commanded torque"},
                           {name_ + ".what", "N m", "the observer's estimate of the disturbance"}},
                          [this](double* out) {
                            out[0] = e_;
                            out[1] = tau_;
                            out[2] = what_;
                          });
}

void DobController::reset() {
  z_ = what_ = e_ = tau_ = 0.0;
  started_ = false;
  e_sq_ = e_peak_ = 0.0;
  n_ = 0;
}

void DobController::update(double t, tvsim::Plant& plant) {
  const double q = plant.q()[0], qd = plant.qd()[0];
  if (!started_) {
    z_ = -L_ * I0_ * qd;  // what(0) = 0
    started_ = true;
  } else {
    // One exact step of the observer over the period just held (tau_, and qd taken at its start).
    const double a = std::exp(-L_ * h_);
    z_ = a * z_ - (1.0 - a) * (L_ * I0_ * qd_prev_ + tau_);
  }
  what_ = z_ + L_ * I0_ * qd;
  const double w = 2.0 * std::numbers::pi * freq_;
  const double qdes = amp_ * std::sin(w * t), qddes = amp_ * w * std::cos(w * t);
  const double qdddes = -amp_ * w * w * std::sin(w * t);
  e_ = q - qdes;
  tau_ = I0_ * qdddes - kp_ * e_ - kd_ * (qd - qddes) - what_;
  tvsim::VecX cmd = tvsim::VecX::Zero(dof_);
  cmd[0] = tau_;
  plant.set_joint_torques(cmd);
  qd_prev_ = qd;
  if (t >= transient_ - 1e-12) {
    e_sq_ += e_ * e_;
    e_peak_ = std::max(e_peak_, std::fabs(e_));
    ++n_;
  }
}

void DobController::finish(tvsim::Metrics& m) {
  m.set(name_ + ".e1_rms", n_ ? std::sqrt(e_sq_ / double(n_)) : NAN, "rad");
  m.set(name_ + ".e1_peak", e_peak_, "rad");
}

}  // namespace example
