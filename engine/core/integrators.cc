#include "engine/core/integrators.h"

#include <algorithm>
#include <cmath>

#include "tvsim/error.h"

namespace tvsim {

void Rk4::step(OdeSystem& sys, double t, double h, double* y) {
  const int n = int(k1_.size());
  double* tmp = tmp_.data();
  sys.derivative(t, y, k1_.data());
  for (int i = 0; i < n; ++i) tmp[i] = y[i] + 0.5 * h * k1_[i];
  sys.derivative(t + 0.5 * h, tmp, k2_.data());
  for (int i = 0; i < n; ++i) tmp[i] = y[i] + 0.5 * h * k2_[i];
  sys.derivative(t + 0.5 * h, tmp, k3_.data());
  for (int i = 0; i < n; ++i) tmp[i] = y[i] + h * k3_[i];
  sys.derivative(t + h, tmp, k4_.data());
  const double h6 = h / 6.0;
  for (int i = 0; i < n; ++i) y[i] += h6 * (k1_[i] + 2.0 * (k2_[i] + k3_[i]) + k4_[i]);
  sys.normalize(y);
}

Dopri5::Dopri5(int n, double rtol, double atol)
    : n_(n), rtol_(rtol), atol_(atol), k1_(n), k2_(n), k3_(n), k4_(n), k5_(n), k6_(n), k7_(n),
      ytmp_(n), ynew_(n) {}

// Dormand & Prince (1980), the 5(4) pair with the 5th-order solution propagated.
void Dopri5::advance(OdeSystem& sys, double t0, double h_out, double* y) {
  constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
  constexpr double a21 = 1.0 / 5;
  constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
  constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
  constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561,
                   a54 = -212.0 / 729;
  constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247,
                   a64 = 49.0 / 176, a65 = -5103.0 / 18656;
  constexpr double a71 = 35.0 / 384, a73 = 500.0 / 1113, a74 = 125.0 / 192,
                   a75 = -2187.0 / 6784, a76 = 11.0 / 84;
  constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920,
                   e5 = -17253.0 / 339200, e6 = 22.0 / 525, e7 = -1.0 / 40;
  const int n = n_;
  const double t_end = t0 + h_out;
  double t = t0;
  // Commands and mass properties may have changed since the last call: no FSAL across calls.
  sys.derivative(t, y, k1_.data());
  ++evaluations_;
  if (h_ <= 0.0 || h_ > h_out) h_ = h_out;
  double* yt = ytmp_.data();
  bool last = false;
  while (!last) {
    double h = h_;
    if (t + h >= t_end - 1e-12 * h_out) { h = t_end - t; last = true; }
    for (int i = 0; i < n; ++i) yt[i] = y[i] + h * a21 * k1_[i];
    sys.derivative(t + c2 * h, yt, k2_.data());
    for (int i = 0; i < n; ++i) yt[i] = y[i] + h * (a31 * k1_[i] + a32 * k2_[i]);
    sys.derivative(t + c3 * h, yt, k3_.data());
    for (int i = 0; i < n; ++i) yt[i] = y[i] + h * (a41 * k1_[i] + a42 * k2_[i] + a43 * k3_[i]);
    sys.derivative(t + c4 * h, yt, k4_.data());
    for (int i = 0; i < n; ++i)
      yt[i] = y[i] + h * (a51 * k1_[i] + a52 * k2_[i] + a53 * k3_[i] + a54 * k4_[i]);
    sys.derivative(t + c5 * h, yt, k5_.data());
    for (int i = 0; i < n; ++i)
      yt[i] = y[i] + h * (a61 * k1_[i] + a62 * k2_[i] + a63 * k3_[i] + a64 * k4_[i] + a65 * k5_[i]);
    sys.derivative(t + h, yt, k6_.data());
    for (int i = 0; i < n; ++i)
      ynew_[i] = y[i] + h * (a71 * k1_[i] + a73 * k3_[i] + a74 * k4_[i] + a75 * k5_[i] + a76 * k6_[i]);
    sys.derivative(t + h, ynew_.data(), k7_.data());
    evaluations_ += 6;
    double err = 0.0;
    for (int i = 0; i < n; ++i) {
      const double e = h * (e1 * k1_[i] + e3 * k3_[i] + e4 * k4_[i] + e5 * k5_[i] + e6 * k6_[i] + e7 * k7_[i]);
      const double sc = atol_ + rtol_ * std::max(std::fabs(y[i]), std::fabs(ynew_[i]));
      err += (e / sc) * (e / sc);
    }
    err = std::sqrt(err / std::max(n, 1));
    if (!std::isfinite(err)) err = 1e10;  // a step too large to evaluate: shrink it
    if (err <= 1.0) {
      ++accepted_;
      t = last ? t_end : t + h;
      std::copy(ynew_.begin(), ynew_.end(), y);
      sys.normalize(y);
      std::swap(k1_, k7_);  // FSAL (normalisation changes y by round-off only)
      const double fac = err > 0.0 ? std::min(5.0, std::max(0.2, 0.9 * std::pow(err, -0.2))) : 5.0;
      // Keep the step that hit the output time from shrinking the next one.
      if (!last || h >= h_) h_ = h * fac;
      else h_ = std::max(h_, h * fac);
      h_ = std::min(h_, h_out);
    } else {
      ++rejected_;
      last = false;
      h_ = h * std::max(0.2, 0.9 * std::pow(err, -0.2));
      if (h_ < 1e-14 * h_out) throw RunError("dopri5: step size underflow at t = " + std::to_string(t));
    }
  }
}

}  // namespace tvsim
