#include "engine/analytic/spacecraft_paper.h"

#include <cmath>

#include "engine/analytic/models.h"
#include "tvsim/attitude.h"
#include "engine/spec/spec.h"
#include "tvsim/params.h"

namespace tvsim {

SpacecraftPaperModel::SpacecraftPaperModel(std::string name, const Mat3& H, double m, double eta,
                                           const Quat& q0, const Vec3& w0, bool hdot_term)
    : RigidBodyModel(std::move(name), H, q0, w0), m_(m), eta_(eta) {
  hdot_term_ = hdot_term;
}

double SpacecraftPaperModel::v(double t) const { return 1.0 - m_ * std::exp(-eta_ * t); }

double SpacecraftPaperModel::vdot(double t) const { return m_ * eta_ * std::exp(-eta_ * t); }

bool SpacecraftPaperModel::truth(std::string_view key, VecX& value) const {
  auto scalar = [&](double s) {
    value = VecX::Constant(1, s);
    return true;
  };
  if (key == "v") return scalar(v(time()));
  if (key == "m") return scalar(m_);
  if (key == "eta") return scalar(eta_);
  return RigidBodyModel::truth(key, value);
}

void SpacecraftPaperModel::declare_channels(Channels& ch) {
  RigidBodyModel::declare_channels(ch);
  ch.add(name_ + ".v", "1", "inertia factor v(t) = 1 - m exp(-eta t): H1 = H v", [this] { return v(time()); });
}

ParamDecls spacecraft_paper_params() {
  using enum ParamType;
  return ParamDecls("seed 000's spacecraft: H1(t) = H (1 - m exp(-eta t)), H1 wdot + w x (H1 w) [+ H1dot w] = tau")
      .required("H", Numbers, "kg m^2", "final inertia, body axes: 6 numbers (xx xy xz yy yz zz) or 9, positive definite")
      .optional("m", Number, "1", "0", "fraction of H missing at t = 0, 0 <= m < 1")
      .required("eta", Number, "1/s", "rate at which the inertia approaches H, > 0")
      .optional("w0", Numbers, "rad/s", "0 0 0", "initial body rates").count(3)
      .optional("quat0", Numbers, "1", "1 0 0 0", "initial attitude world_R_body, w x y z (or x0)").count(4)
      .optional("x0", Numbers, "1", "(from quat0)", "initial attitude as a Gibbs vector (or quat0)").count(3)
      .optional("hdot_term", Boolean, "", "false", "include H1dot w in the dynamics (d(H1 w)/dt = tau); the seed omits it")
      .optional("mass", Number, "kg", "1", "mass (reported only), > 0")
      .optional("torque_limit", Numbers, "N m", "0", "per-axis saturation of the applied torque: 1 or 3 numbers, 0 = none")
      .optional("dist_bias", Numbers, "N m", "0 0 0", "disturbance torque d = dist_bias + dist_amp sin(dist_omega t + dist_phase), body axes, per axis").count(3)
      .optional("dist_amp", Numbers, "N m", "0 0 0", "disturbance: amplitude per axis").count(3)
      .optional("dist_omega", Numbers, "rad/s", "0 0 0", "disturbance: angular frequency per axis").count(3)
      .optional("dist_phase", Numbers, "rad", "0 0 0", "disturbance: phase per axis").count(3);
}

std::unique_ptr<AnalyticModel> make_spacecraft_paper_model(const AnalyticSpec& spec, const SceneSpec& scene) {
  (void)scene;
  const ParamMap& p = spec.params;
  const Mat3 H = read_inertia_param(p, "H");
  const double m = p.non_negative("m", 0.0);
  if (m >= 1.0) p.fail("m", "expected 0 <= m < 1 (H1(0) = H (1 - m) must stay positive definite)");
  const double eta = p.positive("eta");
  const Vec3 w0 = p.vec3("w0", Vec3::Zero());
  if (p.has("x0") && p.has("quat0")) p.fail("quat0", "give the initial attitude as x0 (Gibbs) or quat0, not both");
  Quat q0 = read_quat_param(p, "quat0", Quat::Identity());
  if (p.has("x0")) q0 = attitude::quat_from_gibbs(p.vec3("x0"));
  const bool hdot = p.boolean("hdot_term", false);
  auto model = std::make_unique<SpacecraftPaperModel>(spec.name, H, m, eta, q0, w0, hdot);
  model->set_mass(p.positive("mass", 1.0));
  model->set_torque_limit(read_torque_limit_param(p));
  model->set_disturbance(p.vec3("dist_bias", Vec3::Zero()), p.vec3("dist_amp", Vec3::Zero()),
                         p.vec3("dist_omega", Vec3::Zero()), p.vec3("dist_phase", Vec3::Zero()));
  p.reject_unread();
  return model;
}

}  // namespace tvsim
