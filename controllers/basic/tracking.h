// Pieces every joint-space tracking controller shares: which joints it drives, the desired
// trajectory q_d(t) = offset + amplitude sin(2 pi f t + phase) with its derivatives, vector
// parameters that accept one number for all joints, and the tracking metrics of finish().
#pragma once

#include <string>
#include <vector>

#include "tvsim/types.h"
#include "tvsim/controller.h"

namespace tvsim {

// A vector parameter of size n: one number (applied to every entry) or n numbers.
VecX param_vector(const ParamMap& pm, const std::string& name, int n);  // required
VecX param_vector(const ParamMap& pm, const std::string& name, int n, double fallback);  // the declared default
// The same for a parameter whose default is derived from other parameters (declared "(...)").
VecX param_vector_or(const ParamMap& pm, const std::string& name, int n, double derived);

// Declarations of the shared parameters: `joints`, the trajectory (offset, amplitude,
// frequency, phase) and `transient`.
ParamDecls joint_selection_params();
ParamDecls trajectory_params();
ParamDecls transient_param();

// Joints the controller drives: parameter `joints` (1-based indices into the plant's q,
// e.g. "1" or "1 2"); default all joints. The controller writes zero torque on the others.
struct JointSelection {
  std::vector<int> index;  // 0-based plant joint indices
  int plant_dof = 0;
  int size() const { return int(index.size()); }
  VecX gather(const VecX& full) const;                 // plant vector -> selected
  VecX scatter(const VecX& selected) const;            // selected -> plant vector, zeros elsewhere
  static JointSelection from_params(const ParamMap& pm, int plant_dof);
};

// q_d(t) per selected joint; parameters offset [rad], amplitude [rad], frequency [Hz],
// phase [rad] (each one number or one per joint; defaults 0).
struct SineTrajectory {
  VecX offset, amplitude, frequency, phase;
  void eval(double t, VecX& q, VecX& qd, VecX& qdd) const;
  static SineTrajectory from_params(const ParamMap& pm, int n);
};

// Tracking metrics from the samples a controller sees at its updates, after a transient
// (parameter `transient` [s], default 0.5): RMS and peak |e|, peak and RMS |tau|, and the
// chattering index = total variation of tau per second, sum_k |tau_k - tau_{k-1}| / (t_N - t_0)
// over the samples after the transient. Metric names: <ctl>.e<j>_rms [rad], <ctl>.e<j>_peak,
// <ctl>.tau<j>_peak [N m], <ctl>.tau<j>_rms, <ctl>.tau<j>_tv_rate [N m/s] (j = the plant's
// joint number, for each selected joint; the attitude controllers publish the same index
// summed over the three axes as <ctl>.tau_tv_rate).
class TrackingStats {
 public:
  void configure(std::string ctl, const JointSelection& sel, double transient);
  void add(double t, const VecX& e, const VecX& tau);
  void publish(Metrics& m) const;
  double transient() const { return transient_; }

  // Accessors for tests (index j over the selected joints, 0-based).
  double e_rms(int j) const;
  double e_peak(int j) const { return e_peak_[size_t(j)]; }
  double tau_peak(int j) const { return tau_peak_[size_t(j)]; }
  double tau_rms(int j) const;
  double tv_rate(int j) const;  // [N m/s]

 private:
  std::string ctl_;
  std::vector<int> plant_index_;
  double transient_ = 0.5;
  long n_ = 0;
  double t_first_ = 0.0, t_last_ = 0.0;
  std::vector<double> e_sq_, e_peak_, tau_sq_, tau_peak_, tv_, tau_prev_;
};

}  // namespace tvsim
