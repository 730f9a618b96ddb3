// <pump from="A" to="B">: moves fuel between two tanks of one craft.
//
// Rate laws (mdot [kg/s] from A to B, never negative, zero once A is empty):
//   law="constant"     mdot = rate
//   law="first_order"  mdot = eta (target - m_B)      (time constant 1/eta [s]; `target`
//                      defaults to m_B + m_A at the start: everything moves)
// The flow is part of the ODE (the tanks' masses are integrated with the multibody).
// After each step the two tanks take their new masses; the moved mass declares no exhaust,
// so the engine keeps the system's COM, linear momentum and angular momentum about the COM
// (BulletPlant::finish_step): moving mass changes the rates, H_before w_before = H_after w_after.
//
// fit="true": the pump records the composite inertia about the COM (body axes) after
// every step's changes (observe) and, at the end of the run, fits H(t) = Hinf (1 - m exp(-eta t)) by least
// squares to its trace and to each diagonal entry, publishing "<pump>.fit.<which>.m",
// ".eta", ".Hinf" and ".rel_rms" (RMS residual over the mean of H).
#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "tvsim/error.h"
#include "engine/physics/effectors/effectors.h"

namespace tvsim {

namespace {

struct ExpFit { double Hinf = 0, m = 0, eta = 0, rel_rms = 0; };

// For fixed eta the model a + b exp(-eta t) is linear: solve it, and search eta
// (coarse grid on log eta, then golden section) for the least residual.
ExpFit fit_exponential(const std::vector<double>& t, const std::vector<double>& y) {
  auto solve = [&](double eta, double& a, double& b) {
    double S1 = 0, Se = 0, See = 0, Sy = 0, Sey = 0;
    for (size_t i = 0; i < t.size(); ++i) {
      const double e = std::exp(-eta * t[i]);
      S1 += 1; Se += e; See += e * e; Sy += y[i]; Sey += e * y[i];
    }
    const double det = S1 * See - Se * Se;
    if (std::fabs(det) < 1e-300) { a = Sy / S1; b = 0; }
    else { a = (See * Sy - Se * Sey) / det; b = (S1 * Sey - Se * Sy) / det; }
    double r = 0;
    for (size_t i = 0; i < t.size(); ++i) { const double d = y[i] - a - b * std::exp(-eta * t[i]); r += d * d; }
    return r;
  };
  double a, b, best = 1e300, le = 0;
  for (double l = std::log(1e-4); l <= std::log(1e3); l += 0.05) {
    const double r = solve(std::exp(l), a, b);
    if (r < best) { best = r; le = l; }
  }
  double lo = le - 0.05, hi = le + 0.05;
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  for (int it = 0; it < 100; ++it) {
    const double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
    if (solve(std::exp(x1), a, b) < solve(std::exp(x2), a, b)) hi = x2; else lo = x1;
  }
  ExpFit f;
  f.eta = std::exp(0.5 * (lo + hi));
  const double r = solve(f.eta, a, b);
  f.Hinf = a;
  f.m = -b / a;
  double mean = 0;
  for (double v : y) mean += v;
  mean /= double(y.size());
  f.rel_rms = std::sqrt(r / double(y.size())) / std::fabs(mean);
  return f;
}

class Pump final : public Effector {
 public:
  Pump(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant) : plant_(plant), dt_(spec.physics.dt) {
    const ParamMap& p = el.params;
    name_ = el.name;
    if (name_.empty()) throw InputError(el.loc, "pump", "needs a name");
    a_ = plant.reservoir(p.string("from"), p.loc_of("from"), "pump");
    b_ = plant.reservoir(p.string("to"), p.loc_of("to"), "pump");
    if (p.string("from") == p.string("to")) p.fail("to", "must differ from 'from'");
    flow_ = plant.transfer(a_, b_);
    const std::string law = p.string("law", "first_order");
    if (law == "constant") { constant_ = true; rate_ = p.positive("rate"); }
    else if (law == "first_order") {
      eta_ = p.positive("eta");
      if (p.has("target")) target_ = p.positive("target");
      target_loc_ = p.loc_of("target");
    } else p.fail("law", "expected constant or first_order, got '" + law + "'");
    start_ = p.non_negative("start", 0.0);
    fit_ = p.boolean("fit", false);
    p.reject_unread();
  }

  const std::string& name() const override { return name_; }

  // The tanks are known now: the default target (everything moves) and whether it fits.
  void connect(const PlantView& plant) override {
    if (constant_) return;
    if (!(target_ > 0)) target_ = plant.reservoir_mass(a_) + plant.reservoir_mass(b_);
    if (target_ > plant.reservoir_capacity(b_) * (1 + 1e-12))
      throw InputError(target_loc_, "pump", fmt::format("target: {} kg does not fit in tank '{}' ({} kg)", target_,
                                                        plant.reservoir_name(b_), plant.reservoir_capacity(b_)));
  }

  // Stage record: the flow [kg/s] at the last stage evaluated (the log's .mdot).
  int record_size() const override { return 1; }

  double rate(double t, double m_b) const {
    double mdot = 0.0;
    if (t >= start_ && plant_.reservoir_mass(a_) > 0) {
      mdot = constant_ ? rate_ : std::max(0.0, eta_ * (target_ - m_b));
      mdot = std::min(mdot, plant_.reservoir_mass(a_) / dt_);
      if (!constant_ && m_b >= plant_.reservoir_capacity(b_)) mdot = 0.0;
    }
    return mdot;
  }

  void apply(StageState& s) override {
    const double mdot = rate(s.time(), s.reservoir_mass(b_));
    s.flow(flow_, mdot);
    s.r[0] = mdot;
  }

  void observe(double t, EffectorRun& run) override {
    if (fit_) {
      const Mat3 I = plant_.composite().inertia;
      t_.push_back(t);
      for (int k = 0; k < 3; ++k) h_[k].push_back(I(k, k));
      h_[3].push_back(I.trace());
    }
    (void)run;
  }

  void declare_channels(Channels& ch, const std::function<EffectorState()>& now) override {
    add_channel(ch, element_kind("pump"), "mdot", plant_.name() + "." + name_ + ".mdot", [now] { return now().r[0]; });
  }

  void finish(Metrics& m, const EffectorState&) override {
    if (!fit_ || t_.size() < 4) return;
    const char* names[4] = {"xx", "yy", "zz", "trace"};
    for (int k = 0; k < 4; ++k) {
      const ExpFit f = fit_exponential(t_, h_[k]);
      const std::string b = name_ + ".fit." + names[k] + ".";
      m.set(b + "m", f.m, "");
      m.set(b + "eta", f.eta, "1/s");
      m.set(b + "Hinf", f.Hinf, "kg m^2");
      m.set(b + "rel_rms", f.rel_rms, "");
    }
  }

 private:
  const PlantView& plant_;
  std::string name_;
  int a_ = -1, b_ = -1, flow_ = -1;  // reservoirs from and to, the transfer
  SourceLoc target_loc_;
  bool constant_ = false, fit_ = false;
  double rate_ = 0, eta_ = 0, target_ = 0, start_ = 0, dt_ = 0;
  std::vector<double> t_, h_[4];
};

}  // namespace

std::unique_ptr<Effector> make_pump(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant) {
  return std::make_unique<Pump>(el, spec, plant);
}

}  // namespace tvsim
