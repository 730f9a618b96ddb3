#include "controllers/basic/tracking.h"

#include <cmath>

#include "controllers/common/text.h"

namespace tvsim {

ParamDecls joint_selection_params() {
  using enum ParamType;
  return ParamDecls().optional("joints", Numbers, "", "(all joints)",
                               "1-based numbers of the plant joints driven, e.g. \"1\" or \"1 2\"; the others get zero torque");
}

ParamDecls trajectory_params() {
  using enum ParamType;
  return ParamDecls()
      .optional("offset", Numbers, "rad", "0",
                "desired q_d = offset + amplitude sin(2 pi frequency t + phase): offset (1 number or one per joint)")
      .optional("amplitude", Numbers, "rad", "0", "amplitude of q_d (1 number or one per joint)")
      .optional("frequency", Numbers, "Hz", "0", "frequency of q_d (1 number or one per joint)")
      .optional("phase", Numbers, "rad", "0", "phase of q_d (1 number or one per joint)");
}

ParamDecls transient_param() {
  using enum ParamType;
  return ParamDecls().optional("transient", Number, "s", "0.5",
                               "tracking metrics (RMS, peak, chattering) are taken from this time on");
}

VecX param_vector(const ParamMap& pm, const std::string& name, int n, double fallback) {
  pm.check_default(name, number_to_string(fallback));
  if (!pm.has(name)) return VecX::Constant(n, fallback);
  return param_vector(pm, name, n);
}

VecX param_vector_or(const ParamMap& pm, const std::string& name, int n, double derived) {
  if (!pm.has(name)) return VecX::Constant(n, derived);
  return param_vector(pm, name, n);
}

VecX param_vector(const ParamMap& pm, const std::string& name, int n) {
  VecX v = pm.vector(name);
  if (v.size() == 1) return VecX::Constant(n, v[0]);
  if (v.size() != n)
    pm.fail(name, n == 1 ? text::cat("expected 1 number, got ", v.size())
                         : text::cat("expected 1 (for all) or ", n, " numbers, got ", v.size()));
  return v;
}

VecX JointSelection::gather(const VecX& full) const {
  VecX out(size());
  for (int i = 0; i < size(); ++i) out[i] = full[index[size_t(i)]];
  return out;
}

VecX JointSelection::scatter(const VecX& selected) const {
  VecX out = VecX::Zero(plant_dof);
  for (int i = 0; i < size(); ++i) out[index[size_t(i)]] = selected[i];
  return out;
}

JointSelection JointSelection::from_params(const ParamMap& pm, int plant_dof) {
  JointSelection s;
  s.plant_dof = plant_dof;
  if (!pm.has("joints")) {
    for (int i = 0; i < plant_dof; ++i) s.index.push_back(i);
    return s;
  }
  VecX j = pm.vector("joints");
  for (Eigen::Index i = 0; i < j.size(); ++i) {
    const double v = j[i];
    if (v != std::floor(v) || v < 1 || v > plant_dof)
      pm.fail("joints", text::cat("expected joint numbers from 1 to ", plant_dof, " (the plant's joints), got ", v));
    for (int k : s.index)
      if (k == int(v) - 1) pm.fail("joints", text::cat("joint ", v, " is listed twice"));
    s.index.push_back(int(v) - 1);
  }
  return s;
}

void SineTrajectory::eval(double t, VecX& q, VecX& qd, VecX& qdd) const {
  const Eigen::Index n = offset.size();
  q.resize(n), qd.resize(n), qdd.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (amplitude[i] == 0.0) {  // a set point: no sine to evaluate
      q[i] = offset[i], qd[i] = 0.0, qdd[i] = 0.0;
      continue;
    }
    const double w = 2.0 * M_PI * frequency[i], a = w * t + phase[i];
    q[i] = offset[i] + amplitude[i] * std::sin(a);
    qd[i] = amplitude[i] * w * std::cos(a);
    qdd[i] = -amplitude[i] * w * w * std::sin(a);
  }
}

SineTrajectory SineTrajectory::from_params(const ParamMap& pm, int n) {
  SineTrajectory s;
  s.offset = param_vector(pm, "offset", n, 0.0);
  s.amplitude = param_vector(pm, "amplitude", n, 0.0);
  s.frequency = param_vector(pm, "frequency", n, 0.0);
  s.phase = param_vector(pm, "phase", n, 0.0);
  return s;
}

void TrackingStats::configure(std::string ctl, const JointSelection& sel, double transient) {
  ctl_ = std::move(ctl);
  plant_index_ = sel.index;
  transient_ = transient;
  const size_t n = sel.index.size();
  n_ = 0;
  e_sq_.assign(n, 0.0), e_peak_.assign(n, 0.0), tau_sq_.assign(n, 0.0), tau_peak_.assign(n, 0.0);
  tv_.assign(n, 0.0), tau_prev_.assign(n, 0.0);
}

void TrackingStats::add(double t, const VecX& e, const VecX& tau) {
  if (t < transient_ - 1e-12) return;
  for (size_t j = 0; j < e_sq_.size(); ++j) {
    const double ej = e[Eigen::Index(j)], tj = tau[Eigen::Index(j)];
    e_sq_[j] += ej * ej;
    e_peak_[j] = std::max(e_peak_[j], std::fabs(ej));
    tau_sq_[j] += tj * tj;
    tau_peak_[j] = std::max(tau_peak_[j], std::fabs(tj));
    if (n_ > 0) tv_[j] += std::fabs(tj - tau_prev_[j]);
    tau_prev_[j] = tj;
  }
  if (n_ == 0) t_first_ = t;
  t_last_ = t;
  ++n_;
}

// Without samples there is no value (NaN), never a perfect 0.
double TrackingStats::e_rms(int j) const { return n_ ? std::sqrt(e_sq_[size_t(j)] / double(n_)) : NAN; }
double TrackingStats::tau_rms(int j) const { return n_ ? std::sqrt(tau_sq_[size_t(j)] / double(n_)) : NAN; }
double TrackingStats::tv_rate(int j) const {
  return t_last_ > t_first_ ? tv_[size_t(j)] / (t_last_ - t_first_) : NAN;
}

void TrackingStats::publish(Metrics& m) const {
  m.set(ctl_ + ".transient", transient_, "s");
  const std::string none =
      n_ == 0 ? text::cat("no samples after the transient of ", transient_, " s (the run ended before it)") : "";
  const std::string one = n_ < 2 ? text::cat("fewer than two samples after the transient of ", transient_, " s") : "";
  for (size_t j = 0; j < e_sq_.size(); ++j) {
    const std::string p = ctl_ + ".";
    const int k = plant_index_[j] + 1;  // plant joint number
    auto put = [&](const std::string& name, double v, const char* unit, const std::string& missing) {
      if (missing.empty()) m.set(name, v, unit);
      else m.unavailable(name, unit, missing);
    };
    put(text::cat(p, "e", k, "_rms"), e_rms(int(j)), "rad", none);
    put(text::cat(p, "e", k, "_peak"), e_peak(int(j)), "rad", none);
    put(text::cat(p, "tau", k, "_peak"), tau_peak(int(j)), "N m", none);
    put(text::cat(p, "tau", k, "_rms"), tau_rms(int(j)), "N m", none);
    put(text::cat(p, "tau", k, "_tv_rate"), tv_rate(int(j)), "N m/s", n_ == 0 ? none : one);
  }
}

}  // namespace tvsim
