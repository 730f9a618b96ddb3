#include "controllers/manipulator/projection.h"

#include <cmath>
#include <stdexcept>

namespace tvsim {

SmoothProjection::SmoothProjection(VecX rho, VecX sigma, double q, double eps)
    : bounded_(true), rho_(std::move(rho)), sigma_(std::move(sigma)), q_(q), eps_(eps) {
  if (rho_.size() != sigma_.size()) throw std::invalid_argument("projection: rho and sigma differ in size");
  if (!(q_ >= 2.0)) throw std::invalid_argument("projection: q must be >= 2");
  if (!(eps_ > 0.0 && eps_ < 1.0)) throw std::invalid_argument("projection: eps must be in (0, 1)");
  for (Eigen::Index j = 0; j < sigma_.size(); ++j)
    if (!(sigma_[j] > 0.0)) throw std::invalid_argument("projection: sigma must be > 0");
}

double SmoothProjection::P(const VecX& k) const {
  if (!bounded_) return -1.0 / eps_;
  double s = 0.0;
  for (Eigen::Index j = 0; j < k.size(); ++j) s += std::pow(std::fabs((k[j] - rho_[j]) / sigma_[j]), q_);
  return (s - 1.0) / eps_;
}

VecX SmoothProjection::gradient(const VecX& k) const {
  VecX g = VecX::Zero(k.size());
  if (!bounded_) return g;
  for (Eigen::Index j = 0; j < k.size(); ++j) {
    const double x = (k[j] - rho_[j]) / sigma_[j];
    // d/dk |x|^q = q |x|^(q-1) sgn(x) / sigma
    g[j] = q_ * std::pow(std::fabs(x), q_ - 1.0) * ((x > 0) - (x < 0)) / (sigma_[j] * eps_);
  }
  return g;
}

VecX SmoothProjection::apply(const VecX& k, const VecX& y, const VecX& gain) const {
  if (!bounded_) return y;
  const double p = P(k);
  if (p <= 0.0) return y;
  const VecX g = gradient(k);
  const double gy = g.dot(y);
  if (gy <= 0.0) return y;
  const VecX Gg = gain.cwiseProduct(g);
  return y - p * Gg * (gy / g.dot(Gg));
}

void SmoothProjection::contain(VecX& k) const {
  if (!bounded_) return;
  double s = 0.0;
  for (Eigen::Index j = 0; j < k.size(); ++j) s += std::pow(std::fabs((k[j] - rho_[j]) / sigma_[j]), q_);
  const double limit = 1.0 + eps_;  // P(k) = 1
  if (s <= limit) return;
  const double scale = std::pow(limit / s, 1.0 / q_);
  for (Eigen::Index j = 0; j < k.size(); ++j) k[j] = rho_[j] + (k[j] - rho_[j]) * scale;
}

}  // namespace tvsim
