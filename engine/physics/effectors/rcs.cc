// Commanded thrusters fired by pulse-width modulation: the model is in rcs.h.
#include "engine/physics/effectors/rcs.h"

#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <sstream>

#include <fmt/format.h>

#include "tvsim/error.h"
#include "engine/physics/effectors/effectors.h"

namespace tvsim {

namespace {

constexpr double kG0 = 9.80665;  // [m/s^2] standard gravity (Isp convention)

// Lawson and Hanson's active-set NNLS: min |M x - b| subject to x >= 0.
VecX nnls(const MatX& M, const VecX& b) {
  const Eigen::Index n = M.cols();
  VecX x = VecX::Zero(n);
  std::vector<bool> in_p(size_t(n), false);
  const double tol = 1e-13 * std::max(1.0, M.cwiseAbs().maxCoeff() * b.cwiseAbs().maxCoeff());
  for (int outer = 0; outer < 3 * int(n) + 3; ++outer) {
    const VecX w = M.transpose() * (b - M * x);
    Eigen::Index j = -1;
    double best = tol;
    for (Eigen::Index i = 0; i < n; ++i)
      if (!in_p[size_t(i)] && w[i] > best) { best = w[i]; j = i; }
    if (j < 0) break;
    in_p[size_t(j)] = true;
    for (int inner = 0; inner < 3 * int(n) + 3; ++inner) {
      std::vector<Eigen::Index> idx;
      for (Eigen::Index i = 0; i < n; ++i) if (in_p[size_t(i)]) idx.push_back(i);
      MatX Mp(M.rows(), Eigen::Index(idx.size()));
      for (size_t c = 0; c < idx.size(); ++c) Mp.col(Eigen::Index(c)) = M.col(idx[c]);
      const VecX sp = Mp.colPivHouseholderQr().solve(b);
      VecX s = VecX::Zero(n);
      for (size_t c = 0; c < idx.size(); ++c) s[idx[c]] = sp[Eigen::Index(c)];
      bool positive = true;
      for (Eigen::Index i : idx) positive = positive && s[i] > 0.0;
      if (positive) { x = s; break; }
      double alpha = 1.0;
      for (Eigen::Index i : idx)
        if (s[i] <= 0.0) alpha = std::min(alpha, x[i] / (x[i] - s[i]));
      x += alpha * (s - x);
      for (Eigen::Index i : idx)
        if (x[i] <= 1e-15) { in_p[size_t(i)] = false; x[i] = 0.0; }
    }
  }
  return x;
}

struct Jet {
  std::string name;
  Vec3 pos = Vec3::Zero(), dir = Vec3::UnitX();  // base frame; dir unit
  double thrust = 0.0;                           // [N]
};

class Rcs final : public Effector {
 public:
  // Discrete state: the window's start, whether dumping, the mean torque (3), then per jet
  // (kPerJet numbers) its on-time in the window, carried remainder, totals.
  enum { kStart, kDumping, kTau, kDryReported = kTau + 3, kStarved, kFixed };
  enum { kOn, kRemainder, kOnTotal, kPulses, kPerJet };

  Rcs(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant) : plant_(plant), dt_(spec.physics.dt) {
    const ParamMap& p = el.params;
    name_ = el.name;
    if (name_.empty()) throw InputError(el.loc, "rcs", "needs a name");
    if (!plant.floating_base()) throw InputError(el.loc, "rcs", "needs a floating-base multibody");
    if (!el.link.empty() && el.link != "base") throw InputError(el.loc, "rcs", "the jets are on the base (link '" + el.link + "' given)");
    period_ = p.positive("period");
    if (period_ < dt_ * (1 - 1e-9)) p.fail("period", "must be at least the physics step dt");
    min_impulse_ = p.non_negative("min_impulse", 0.0);
    remainder_ = p.boolean("remainder", false);
    command_ = p.boolean("command", true);
    dump_gain_ = p.non_negative("dump_gain", 0.0);
    dump_start_ = p.non_negative("dump_start", 0.0);
    dump_stop_ = p.non_negative("dump_stop", 0.0);
    if (dump_stop_ > dump_start_) p.fail("dump_stop", "must not exceed dump_start");
    force_scale_ = p.positive("force_scale", 1.0);
    isp_ = p.positive("isp");
    std::istringstream is(p.string("tanks"));
    std::string n;
    while (is >> n) {
      tanks_.push_back(plant.reservoir(n, p.loc_of("tanks"), "rcs"));
      burns_.push_back(plant.burn(tanks_.back()));
    }
    if (tanks_.empty()) p.fail("tanks", "expected the names of the tanks to draw from");
    p.reject_unread();
    for (const ElementSpec& c : el.children) {
      if (c.kind != "jet") throw InputError(c.loc, c.kind, "an <rcs> takes only <jet> children");
      if (c.name.empty()) throw InputError(c.loc, "jet", "needs a name");
      for (const Jet& j : jets_)
        if (j.name == c.name) throw InputError(c.loc, "jet", "a jet named '" + c.name + "' is in this set already");
      const ParamMap& q = c.params;
      Jet j;
      j.name = c.name;
      j.pos = q.vec3("pos");
      j.dir = q.vec3("direction");
      if (!(j.dir.norm() > 1e-12)) q.fail("direction", "must not be zero");
      j.dir.normalize();
      j.thrust = q.positive("thrust");
      q.reject_unread();
      jets_.push_back(j);
    }
    if (jets_.empty()) throw InputError(el.loc, "rcs", "needs at least one <jet>");
  }

  const std::string& name() const override { return name_; }
  int discrete_size() const override { return kFixed + kPerJet * int(jets_.size()) + int(tanks_.size()); }
  void initial_discrete(double* d) const override {
    for (int k = 0; k < discrete_size(); ++k) d[k] = 0.0;
    d[kStart] = -1e300;  // no window yet
  }
  double* jet(double* d, size_t i) const { return d + kFixed + kPerJet * i; }
  const double* jet(const double* d, size_t i) const { return d + kFixed + kPerJet * i; }
  double* share(double* d) const { return d + kFixed + kPerJet * jets_.size(); }
  const double* share(const double* d) const { return d + kFixed + kPerJet * jets_.size(); }

  // Jet i's throttle over the step [t, t + dt]: the fraction of it inside [start, start + on].
  double throttle(const double* d, size_t i, double t) const {
    const double a = d[kStart], b = a + jet(d, i)[kOn];
    return std::clamp((std::min(b, t + dt_) - std::max(a, t)) / dt_, 0.0, 1.0);
  }

  bool map_base_torque(BaseTorque& torque, EffectorRun& run) override {
    double* d = run.d;
    const double t = plant_.time();
    const Mat3 Rb = plant_.base_pose().q.toRotationMatrix();
    // Momentum the effectors carry (reaction wheels), base axes, and the dumping state.
    const Vec3 hw = Rb.transpose() * plant_.effector_angular_momentum();
    if (dump_gain_ > 0) {
      if (d[kDumping] == 0.0 && hw.norm() > dump_start_) d[kDumping] = 1.0;
      else if (d[kDumping] != 0.0 && hw.norm() < dump_stop_) d[kDumping] = 0.0;
    }
    const Vec3 want = (command_ ? torque.remaining : Vec3::Zero()) + (d[kDumping] != 0.0 ? Vec3(-dump_gain_ * hw) : Vec3::Zero());
    // Torques about the system's COM and forces of each jet at full thrust, base axes.
    const Vec3 c = plant_.base_pose().inverse().apply(plant_.composite().com);
    const Eigen::Index n = Eigen::Index(jets_.size());
    // Rows: the torque, the net force over force_scale, and a small multiple of f, which
    // makes the solution unique among those of the same torque and force (the one of least
    // firing: opposed jets do not fire against each other).
    MatX M = MatX::Zero(6 + n, n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const Jet& j = jets_[size_t(i)];
      const Vec3 F = j.thrust * j.dir;
      M.block<3, 1>(0, i) = (j.pos - c).cross(F);
      M.block<3, 1>(3, i) = F / force_scale_;
      M(6 + i, i) = 1e-7 * j.thrust;
    }
    VecX b = VecX::Zero(6 + n);
    b.head<3>() = want;
    VecX f = nnls(M, b);
    if (f.size() > 0 && f.maxCoeff() > 1.0) f /= f.maxCoeff();
    bool fuel = false;
    for (int r : tanks_) fuel = fuel || plant_.reservoir_mass(r) > 0;
    Vec3 mean = Vec3::Zero();
    for (size_t i = 0; i < jets_.size(); ++i) {
      double* s = jet(d, i);
      double on = fuel ? f[Eigen::Index(i)] * period_ : 0.0;
      if (remainder_) on += s[kRemainder];
      s[kRemainder] = 0.0;
      if (jets_[i].thrust * on < min_impulse_) {
        if (remainder_) s[kRemainder] = on;
        on = 0.0;
      }
      on = std::min(on, period_);
      s[kOn] = on;
      if (on > 0) s[kPulses] += 1.0;
      mean += (on / period_) * M.block<3, 1>(0, Eigen::Index(i));
    }
    d[kStart] = t;
    for (int k = 0; k < 3; ++k) d[kTau + k] = mean[k];
    torque.remaining -= mean;  // the next actuators make up the rest of the command
    torque.deliver_internal(mean);
    plan_shares(run);
    return true;
  }

  // Each tank's share of the burn [kg] of the step that starts now. When the tanks cannot
  // feed the whole step the jets stop (the window's on-times end) and starve is recorded.
  void plan_shares(EffectorRun& run) const {
    double* d = run.d;
    const double t = plant_.time();
    double need = 0.0;
    for (size_t i = 0; i < jets_.size(); ++i)
      need += throttle(d, i, t) * jets_[i].thrust / (isp_ * kG0) * dt_;
    const double got = need > 0 ? split_draw(plant_, tanks_, need, share(d)) : 0.0;
    if (need > 0 && got >= need * (1 - 1e-12)) return;
    for (size_t k = 0; k < tanks_.size(); ++k) share(d)[k] = 0.0;
    if (need <= 0) return;
    for (size_t i = 0; i < jets_.size(); ++i) jet(d, i)[kOn] = 0.0;
    d[kStarved] = 1.0;
  }

  void apply(StageState& s) override {
    const double t = plant_.time();  // the step's start: the throttle is constant over the step
    double burn = 0.0;
    for (size_t i = 0; i < jets_.size(); ++i) {
      const double u = throttle(s.d, i, t);
      if (u <= 0.0) continue;
      const Jet& j = jets_[i];
      const Pose X = s.link_pose(-1);
      s.add_force(-1, X.q * (u * j.thrust * j.dir), X.apply(j.pos));
      burn += u;
    }
    if (burn <= 0.0) return;
    const double* sh = share(s.d);
    for (size_t k = 0; k < tanks_.size(); ++k)
      if (sh[k] > 0) s.flow(burns_[k], sh[k] / dt_);
  }

  void after_step(double t, double dt, EffectorRun& run, StepChanges& out) override {
    double* d = run.d;
    if (dt > 0) {
      for (size_t i = 0; i < jets_.size(); ++i) jet(d, i)[kOnTotal] += throttle(d, i, t - dt) * dt;
    }
    plan_shares(run);  // the next step
    if (d[kStarved] != 0.0 && d[kDryReported] == 0.0) {
      d[kDryReported] = 1.0;
      out.event(fmt::format("rcs '{}': its tanks cannot feed the jets any more at t = {:.6f} s", name_, t));
    }
  }

  void declare_channels(Channels& ch, const std::function<EffectorState()>& now) override {
    const std::string b = plant_.name() + "." + name_ + ".";
    const ElementKind& J = element_kind("jet");
    for (size_t i = 0; i < jets_.size(); ++i)
      add_channel(ch, J, "throttle", b + jets_[i].name + ".throttle",
                  [this, now, i] { return throttle(now().d, i, plant_.time()); });
    const ElementKind& K = element_kind("rcs");
    const char* xyz[3] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k)
      add_channel(ch, K, "tau.<c>", b + "tau." + xyz[k], [now, k] { return now().d[kTau + k]; }, false, xyz[k]);
    add_channel(ch, K, "dumping", b + "dumping", [now] { return now().d[kDumping]; });
  }

  void drawables(Drawables& out, const EffectorState& st) const override {
    const Pose X = plant_.base_pose();
    for (size_t i = 0; i < jets_.size(); ++i)
      out.plumes.push_back({plant_.name() + "." + name_ + "." + jets_[i].name, X.apply(jets_[i].pos),
                            -(X.q * jets_[i].dir), throttle(st.d, i, plant_.time()), jets_[i].thrust});
  }

  void finish(Metrics& m, const EffectorState& st) override {
    double impulse = 0.0;
    for (size_t i = 0; i < jets_.size(); ++i) {
      const double* s = jet(st.d, i);
      const std::string b = name_ + "." + jets_[i].name + ".";
      m.set(b + "on_time", s[kOnTotal], "s");
      m.set(b + "impulse", s[kOnTotal] * jets_[i].thrust, "N s");
      m.set(b + "pulses", s[kPulses], "");
      impulse += s[kOnTotal] * jets_[i].thrust;
    }
    m.set(name_ + ".propellant", impulse / (isp_ * kG0), "kg");
  }

 private:
  const PlantView& plant_;
  std::string name_;
  double dt_ = 0, period_ = 0, min_impulse_ = 0, dump_gain_ = 0, dump_start_ = 0, dump_stop_ = 0;
  double force_scale_ = 1, isp_ = 0;
  bool remainder_ = false, command_ = true;
  std::vector<int> tanks_, burns_;
  std::vector<Jet> jets_;
};

}  // namespace

std::unique_ptr<Effector> make_rcs(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant) {
  return std::make_unique<Rcs>(el, spec, plant);
}

}  // namespace tvsim
