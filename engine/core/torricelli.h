// Torricelli outflow from a cylindrical container, shared by the analytic pouring arm
// (engine/analytic/pouring_arm.h, which documents the law) and the Bullet effector
// <outflow> (engine/physics/effectors/outflow.cc), so the two twins use one law.
#pragma once

#include <algorithm>
#include <cmath>

#include "tvsim/types.h"

namespace tvsim {

struct TorricelliContainer {
  double R = 0.05, H = 0.2;   // [m] inner radius, height
  double spout_area = 1e-4;   // [m^2]
  double Cd = 0.6;            // discharge coefficient
  double rho = 1000.0;        // [kg/m^3]

  double area() const { return M_PI * R * R; }
  // cos_tilt = axis . up (unit vectors).
  double head(double h, double cos_tilt) const {
    const double c = std::clamp(cos_tilt, 0.0, 1.0), s = std::sqrt(1.0 - c * c);
    return (h - H) * c + R * s;
  }
  double flow(double h, double cos_tilt, double g) const {  // [m^3/s]
    const double he = head(h, cos_tilt);
    return (h > 0.0 && he > 0.0 && g > 0.0) ? Cd * spout_area * std::sqrt(2.0 * g * he) : 0.0;
  }
  double dh_dt(double h, double cos_tilt, double g) const { return -flow(h, cos_tilt, g) / area(); }
  double mass(double h) const { return rho * area() * std::max(h, 0.0); }
  // Liquid about its COM, container axes (z = axis): (across, across, along).
  Vec3 inertia_diag(double h) const {
    const double m = mass(h), hh = std::max(h, 0.0);
    const double across = m * (3.0 * R * R + hh * hh) / 12.0;
    return {across, across, 0.5 * m * R * R};
  }
};

}  // namespace tvsim
