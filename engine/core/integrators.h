// tvsim's integrators over an ODE y' = f(t, y): classical RK4 (fixed step) and the
// embedded Dormand-Prince 5(4) pair with step-size control (FSAL), both allocation-free
// after construction. The system renormalises its quaternions after every accepted step.
// The one implementation of each: the Bullet plants (engine/physics) and the analytic
// plants (engine/analytic) are both stepped through these.
#pragma once

#include <functional>
#include <vector>

namespace tvsim {

class OdeSystem {
 public:
  virtual ~OdeSystem() = default;
  virtual int size() const = 0;
  virtual void derivative(double t, const double* y, double* dy) = 0;
  virtual void normalize(double* y) { (void)y; }
};

class Rk4 {
 public:
  explicit Rk4(int n) : k1_(n), k2_(n), k3_(n), k4_(n), tmp_(n) {}
  // y(t) -> y(t + h) in place.
  void step(OdeSystem& sys, double t, double h, double* y);

 private:
  std::vector<double> k1_, k2_, k3_, k4_, tmp_;
};

class Dopri5 {
 public:
  Dopri5(int n, double rtol, double atol);
  // y(t) -> y(t + h) in place, with as many internal steps as the tolerances need; the
  // internal step size carries over between calls. Throws RunError if the step size
  // falls below 1e-14 h (a singularity).
  void advance(OdeSystem& sys, double t, double h, double* y);
  // Forget the derivative carried over from the last call (FSAL): call it when the state
  // or the system changed between calls (an impact, new mass properties).
  void reset() { fsal_valid_ = false; }
  long steps() const { return accepted_; }
  long rejected() const { return rejected_; }
  long evaluations() const { return evaluations_; }

 private:
  int n_;
  double rtol_, atol_;
  double h_ = 0.0;           // next internal step (0 = choose)
  bool fsal_valid_ = false;  // k1_ holds f(t, y) of the current point
  long accepted_ = 0, rejected_ = 0, evaluations_ = 0;
  std::vector<double> k1_, k2_, k3_, k4_, k5_, k6_, k7_, ytmp_, ynew_;
};

}  // namespace tvsim
