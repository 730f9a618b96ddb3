// Analytic plants: the papers' equations as ODEs x' = f(t, x, u), with a Plant face so
// controllers run on them unchanged. AnalyticWorld integrates one of them with RK4.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>

#include "tvsim/types.h"
#include "tvsim/controller.h"
#include "tvsim/plant.h"
#include "engine/core/clock.h"
#include "engine/core/integrators.h"

namespace tvsim {

struct AnalyticSpec;
struct SceneSpec;

class AnalyticModel : public Plant {
 public:
  // The model's time [s]: the clock of the world that steps it (AnalyticWorld binds its
  // StepClock), the run's only time; a model stepped on its own (rk4_step, tests) reads the
  // t of its last set_state.
  double time() const override { return clock_ ? clock_->time() : t_; }
  void set_clock(const StepClock* clock) { clock_ = clock; }

  // State vector layout is the model's own; inputs are the held Plant commands.
  virtual int state_size() const = 0;
  virtual VecX state() const = 0;
  virtual void set_state(double t, const VecX& x) = 0;
  // dx = f(t, x, held inputs). Must not change the model's visible state.
  virtual void derivative(double t, const VecX& x, VecX& dx) const = 0;
  // Project the state back onto its manifold after a step (unit quaternions).
  virtual void normalize(VecX& x) const { (void)x; }
  virtual void declare_channels(Channels& channels) = 0;
  // "" when the state is finite, else what is not.
  virtual std::string check_finite() const;

 protected:
  double t_ = 0.0;  // [s] the t of the last set_state (read only without a clock)

 private:
  const StepClock* clock_ = nullptr;
};

using AnalyticFactory =
    std::function<std::unique_ptr<AnalyticModel>(const AnalyticSpec&, const SceneSpec&)>;

// Every analytic model by name ("two_link", "rigid_body", ...). Built explicitly in
// registry.cc (no static-initialisation tricks, which static libraries drop).
const std::map<std::string, AnalyticFactory>& analytic_models();
// Their parameter declarations, by the same names (build_world checks a scene's
// <analytic> parameters against them before the factory reads them).
const std::map<std::string, std::shared_ptr<const ParamDecls>>& analytic_model_params();

// An AnalyticModel as an ODE for the integrators of engine/core: y is the model's state
// vector; derivative() leaves the model's visible state alone. Allocation-free after
// construction (two scratch vectors).
class AnalyticOde final : public OdeSystem {
 public:
  explicit AnalyticOde(AnalyticModel& model)
      : model_(model), x_(model.state_size()), dx_(model.state_size()) {}
  int size() const override { return model_.state_size(); }
  void derivative(double t, const double* y, double* dy) override;
  void normalize(double* y) override;

 private:
  AnalyticModel& model_;
  VecX x_, dx_;
};

// One classical RK4 step (engine/core's Rk4) of an AnalyticModel by h [s] from its
// current state; the model is left at t + h.
void rk4_step(AnalyticModel& model, double t, double h);

}  // namespace tvsim
