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
  if (key == "v") return scalar(v(t_));
  if (key == "m") return scalar(m_);
  if (key == "eta") return scalar(eta_);
  return RigidBodyModel::truth(key, value);
}

void SpacecraftPaperModel::declare_channels(Channels& ch) {
  RigidBodyModel::declare_channels(ch);
  ch.add(name_ + ".v", "1", [this] { return v(t_); });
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
  p.reject_unread();
  return model;
}

}  // namespace tvsim
