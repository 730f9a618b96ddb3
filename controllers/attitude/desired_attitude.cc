#include "controllers/attitude/desired_attitude.h"

#include <cmath>
#include <numbers>

#include "controllers/common/text.h"
#include "tvsim/params.h"

namespace tvsim {

Vec3 DesiredAttitude::value(double t) const {
  Vec3 x = offset;
  for (size_t k = 0; k < amp.size(); ++k)
    for (int i = 0; i < 3; ++i) x[i] += amp[k][i] * std::sin(omega[k][i] * t + phase[k][i]);
  return x;
}

Vec3 DesiredAttitude::rate(double t) const {
  Vec3 x = Vec3::Zero();
  for (size_t k = 0; k < amp.size(); ++k)
    for (int i = 0; i < 3; ++i) x[i] += amp[k][i] * omega[k][i] * std::cos(omega[k][i] * t + phase[k][i]);
  return x;
}

Vec3 DesiredAttitude::accel(double t) const {
  Vec3 x = Vec3::Zero();
  for (size_t k = 0; k < amp.size(); ++k)
    for (int i = 0; i < 3; ++i)
      x[i] -= amp[k][i] * omega[k][i] * omega[k][i] * std::sin(omega[k][i] * t + phase[k][i]);
  return x;
}

DesiredAttitude DesiredAttitude::paper_example() {
  DesiredAttitude d;
  d.amp = {Vec3(0.2, 0.2, 0.1)};
  d.omega = {Vec3(0.5, 0.3, 0.4)};
  d.phase = {Vec3(0.0, 1.0, 0.5 * std::numbers::pi)};
  return d;
}

DesiredAttitude DesiredAttitude::from_params(const ParamMap& p) {
  DesiredAttitude d = paper_example();
  d.offset = p.vec3("xd_offset", Vec3::Zero());
  const bool any = p.has("xd_amp") || p.has("xd_omega") || p.has("xd_phase");
  if (!any) return d;
  if (!p.has("xd_amp")) p.fail("xd_amp", "missing; xd_amp, xd_omega (and optionally xd_phase) go together");
  if (!p.has("xd_omega")) p.fail("xd_omega", "missing; xd_amp and xd_omega go together");
  const VecX a = p.vector("xd_amp");
  const VecX w = p.vector("xd_omega");
  if (a.size() % 3 != 0) p.fail("xd_amp", text::cat("expected 3 numbers per term (x y z), got ", a.size()));
  if (w.size() != a.size()) p.fail("xd_omega", text::cat("expected ", a.size(), " numbers like xd_amp, got ", w.size()));
  const VecX ph = p.has("xd_phase") ? p.vector("xd_phase") : VecX(VecX::Zero(a.size()));
  if (ph.size() != a.size()) p.fail("xd_phase", text::cat("expected ", a.size(), " numbers like xd_amp, got ", ph.size()));
  d.amp.clear();
  d.omega.clear();
  d.phase.clear();
  for (Eigen::Index k = 0; k < a.size() / 3; ++k) {
    d.amp.push_back(a.segment<3>(3 * k));
    d.omega.push_back(w.segment<3>(3 * k));
    d.phase.push_back(ph.segment<3>(3 * k));
  }
  return d;
}

}  // namespace tvsim
