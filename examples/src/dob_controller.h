// A controller plugin written against tvsim's installed SDK: joint tracking with a
// disturbance observer (DOB) on a nominal model.
//
// The plant is taken to be I0 qdd = tau + w, where w lumps everything the nominal model
// misses (the true inertia's variation, its rate, friction, external torques). The
// observer estimates w without measuring qdd: with z = what - L I0 qd,
//   z_dot = -L (z + L I0 qd + tau),   what = z + L I0 qd,
// which gives what_dot = L (w - what): what follows w with a first-order lag of bandwidth
// L [1/s]. It is discretised exactly for the held (zero-order hold) inputs over one control
// period h: z <- e^(-L h) z - (1 - e^(-L h)) (L I0 qd + tau). The control is the
// PD-with-feed-forward law minus the estimate:
//   tau = I0 qdd_d - Kp e - Kd e_dot - what,   e = q - q_d,  q_d = amplitude sin(2 pi frequency t)
// Joint 1 of the plant; the other joints (if any) get zero torque.
#pragma once

#include <memory>
#include <string>

#include <tvsim/controller.h>

namespace example {

class DobController : public tvsim::Controller {
 public:
  void init(tvsim::ControllerContext& ctx) override;
  void reset() override;
  void update(double t, tvsim::Plant& plant) override;
  void finish(tvsim::Metrics& metrics) override;

 private:
  std::string name_;
  double I0_ = 0, L_ = 0, kp_ = 0, kd_ = 0, amp_ = 0, freq_ = 0, transient_ = 0, h_ = 0;
  int dof_ = 1;
  double z_ = 0, what_ = 0, e_ = 0, tau_ = 0, qd_prev_ = 0;
  bool started_ = false;
  // tracking metrics after the transient
  double e_sq_ = 0, e_peak_ = 0;
  long n_ = 0;
};

// The parameters it accepts (tvsim checks a scene's values against them and
// `tvsim describe` would print them for a built-in).
tvsim::ParamDecls dob_params();

inline std::unique_ptr<tvsim::Controller> make_dob_controller() { return std::make_unique<DobController>(); }

}  // namespace example
