// The plant of seed 000 (docs/math.md section 2): a rigid spacecraft whose inertia grows as
//   H1(t) = H v(t),  v(t) = 1 - m exp(-eta t),  0 <= m < 1, eta > 0,
//   tau = H1 wdot + w x (H1 w)          (hdot_term = false, the seed's model; default)
//   tau = H1 wdot + w x (H1 w) + H1dot w (hdot_term = true, d(H1 w)/dt = tau in body axes)
//
// Parameters: H [kg m^2] (6 or 9 numbers, symmetric positive definite), m [-], eta [1/s],
//   w0 [rad/s] (body), the initial attitude as x0 (Gibbs vector) or quat0 (w x y z),
//   hdot_term (true|false), mass [kg] (only reported), torque_limit [N m] (per axis).
// Truth keys: "H1" (current inertia, 9 numbers row-major), "H" (final), "H1dot", "v", "m",
//   "eta", "hdot_term".
#pragma once

#include "engine/analytic/rigid_body.h"

namespace tvsim {

class SpacecraftPaperModel : public RigidBodyModel {
 public:
  SpacecraftPaperModel(std::string name, const Mat3& H, double m, double eta, const Quat& q0,
                       const Vec3& w0, bool hdot_term);

  Mat3 inertia(double t) const override { return v(t) * inertia_; }
  Mat3 inertia_rate(double t) const override { return vdot(t) * inertia_; }
  bool truth(std::string_view key, VecX& value) const override;
  void declare_channels(Channels& channels) override;

  double v(double t) const;     // 1 - m exp(-eta t)
  double vdot(double t) const;  // m eta exp(-eta t) [1/s]

 private:
  double m_, eta_;
};

}  // namespace tvsim
