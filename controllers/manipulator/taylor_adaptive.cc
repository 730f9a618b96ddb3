#include "controllers/manipulator/taylor_adaptive.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include "controllers/common/text.h"
#include "controllers/manipulator/manipulator.h"

namespace tvsim {

namespace {

// The unit of a Taylor coefficient of order i of a quantity in unit u: phi = sum k_i s^i,
// s in seconds, so k_i is in u / s^i ("kg m^2", "kg m^2/s", "kg m^2/s^2"; "1/s" for u = "1").
std::string coefficient_unit(const std::string& u, int i) {
  const std::string base = u.empty() ? "1" : u;
  if (i == 0) return base;
  const std::string per = i == 1 ? "s" : text::cat("s^", i);
  return base == "1" ? "1/" + per : base + "/" + per;
}

double factorial(int k) {
  double f = 1.0;
  for (int i = 2; i <= k; ++i) f *= double(i);
  return f;
}

// A projection box from <prefix>_rho / <prefix>_sigma, or none when sigma is absent.
SmoothProjection read_box(const ParamMap& pm, const std::string& prefix, int size, double q, double eps) {
  if (!pm.has(prefix + "_sigma")) {
    if (pm.has(prefix + "_rho")) pm.fail(prefix + "_rho", "needs " + prefix + "_sigma as well");
    return {};
  }
  VecX sigma = param_vector(pm, prefix + "_sigma", size);
  for (Eigen::Index k = 0; k < sigma.size(); ++k)
    if (!(sigma[k] > 0.0)) pm.fail(prefix + "_sigma", "expected half-widths > 0");
  return SmoothProjection(param_vector(pm, prefix + "_rho", size, 0.0), sigma, q, eps);
}

}  // namespace

void TaylorAdaptiveController::init(ControllerContext& ctx) {
  const ParamMap& pm = *ctx.params;
  name_ = ctx.name;
  std::shared_ptr<const RegressorModel> model = models_->make(pm);
  sel_ = JointSelection::from_params(pm, ctx.plant->dof());
  const int n = sel_.size(), m = model->num_params();
  if (n != model->dof())
    pm.fail(pm.has("joints") ? "joints" : "model",
            text::cat("model '", pm.string("model"), "' describes ", model->dof(), " joint(s) but the controller drives ", n));
  traj_ = SineTrajectory::from_params(pm, n);

  TaylorSettings s;
  s.p = int(pm.integer("p", 2));
  s.r = int(pm.integer("r", 2));
  if (s.p < 1 || s.p > 8) pm.fail("p", "expected 1 to 8 polynomial terms");
  if (s.r < 0 || s.r > 8) pm.fail("r", "expected 0 to 8 polynomial terms");
  s.T = pm.positive("T", 0.002);
  s.Kv = param_vector(pm, "Kv", n);
  s.Lambda = param_vector(pm, "Lambda", n);
  for (Eigen::Index a = 0; a < n; ++a) {
    if (!(s.Kv[a] > 0.0)) pm.fail("Kv", "expected gains > 0");
    if (!(s.Lambda[a] > 0.0)) pm.fail("Lambda", "expected gains > 0");
  }
  VecX gamma = param_vector(pm, "gamma", s.p, 1.0);
  VecX gamma_d = s.r == 0 ? VecX() : param_vector(pm, "gamma_d", s.r, 1.0);
  const double pq = pm.number("proj_q", 4.0), peps = pm.number("proj_eps", 0.1);
  if (!(pq >= 2.0)) pm.fail("proj_q", "expected q >= 2");
  if (!(peps > 0.0 && peps < 1.0)) pm.fail("proj_eps", "expected 0 < eps < 1");

  theta0_ = VecX::Zero(s.p * m + s.r * n);
  const std::vector<bool> constant = model->constant_params();
  const auto names = model->param_names();
  for (int i = 0; i < s.p; ++i) {
    const std::string key = "khat" + std::to_string(i);
    VecX g = param_vector_or(pm, key + "_gamma", m, gamma[i]);
    s.proj_k.push_back(read_box(pm, key, m, pq, peps));
    VecX k0 = param_vector_or(pm, key, m, 0.0) + (pm.has(key) || !s.proj_k.back().bounded() ? VecX::Zero(m) : s.proj_k.back().rho());
    // A constant parameter (friction) has no Taylor terms beyond khat_0: gain 0, estimate 0.
    for (int k = 0; k < m && i >= 1; ++k) {
      if (!constant[size_t(k)]) continue;
      if (pm.has(key + "_gamma") && g[k] != 0.0)
        pm.fail(key + "_gamma", "entry " + std::to_string(k + 1) + " ('" + names[size_t(k)] +
                                    "') is a constant parameter without Taylor terms beyond khat0: its gain must be 0");
      if (pm.has(key) && k0[k] != 0.0)
        pm.fail(key, "entry " + std::to_string(k + 1) + " ('" + names[size_t(k)] + "') is a constant parameter: must be 0");
      g[k] = 0.0;
      k0[k] = 0.0;
    }
    for (int k = 0; k < m; ++k)
      if (!(g[k] > 0.0) && !(i >= 1 && constant[size_t(k)])) pm.fail(pm.has(key + "_gamma") ? key + "_gamma" : "gamma", "expected adaptation gains > 0");
    s.gamma_k.push_back(g);
    theta0_.segment(Eigen::Index(i) * m, m) = k0;
  }
  for (int j = 0; j < s.r; ++j) {
    const std::string key = text::cat("lhat", j);
    s.gamma_l.push_back(param_vector_or(pm, key + "_gamma", n, gamma_d[j]));
    s.proj_l.push_back(read_box(pm, key, n, pq, peps));
    theta0_.segment(Eigen::Index(s.p) * m + Eigen::Index(j) * n, n) =
        param_vector_or(pm, key, n, 0.0) + (pm.has(key) || !s.proj_l.back().bounded() ? VecX::Zero(n) : s.proj_l.back().rho());
  }
  for (const auto& g : s.gamma_l)
    if ((g.array() <= 0.0).any()) pm.fail("gamma_d", "expected adaptation gains > 0");

  const bool from_bounds = pm.has("cp") || pm.has("cd");
  if (from_bounds && (pm.has("K1") || pm.has("K2") || pm.has("K3")))
    pm.fail(pm.has("cp") ? "cp" : "cd", "give either cp/cd or K1/K2/K3, not both");
  if (from_bounds) {
    const double cp = pm.non_negative("cp", 0.0), cd = pm.non_negative("cd", 0.0);
    s.K1 = cp * std::pow(s.T, s.p) / factorial(s.p);
    s.K2 = cp * std::pow(s.T, s.p - 1) / factorial(s.p - 1);
    s.K3 = VecX::Constant(n, cd * std::pow(s.T, s.r) / factorial(s.r));
  } else {
    s.K1 = pm.non_negative("K1", 0.0);
    s.K2 = pm.non_negative("K2", 0.0);
    s.K3 = param_vector(pm, "K3", n, 0.0);
    if ((s.K3.array() < 0.0).any()) pm.fail("K3", "expected bounds >= 0");
  }
  const std::string rb = pm.string("robustness", "eq10");
  if (rb == "eq10") s.bounds = ResidueBounds::WindowTime;
  else if (rb == "eq28") s.bounds = ResidueBounds::WindowEnd;
  else pm.fail("robustness", text::cat("expected 'eq10' or 'eq28', got '", rb, "'"));
  const std::string sw = pm.string("switch", "sgn");
  if (sw == "sgn") {
    s.sw = SwitchKind::Sgn;
  } else if (sw == "sat") {
    s.sw = SwitchKind::Sat;
    s.boundary = pm.positive("boundary");
  } else {
    pm.fail("switch", text::cat("expected 'sgn' or 'sat', got '", sw, "'"));
  }
  stats_.configure(name_, sel_, pm.non_negative("transient", 0.5));
  gram_memory_ = pm.non_negative("gram_memory", 0.0);
  pm.reject_unread();

  h_ = ctx.period > 0.0 ? ctx.period : ctx.dt;
  // The true inertia of the driven joint, when the model estimates one joint's inertia
  // ("Ihat") and the plant knows it: "link<j>.I" (joint-space truth), or "I" for a
  // one-joint plant.
  inertia_key_.clear();
  if (n == 1 && names.front() == "Ihat" && ctx.plant) {
    VecX v;
    const std::string k = "link" + std::to_string(sel_.index.front() + 1) + ".I";
    if (ctx.plant->truth(k, v)) inertia_key_ = k;
    else if (ctx.plant->dof() == 1 && ctx.plant->truth("I", v)) inertia_key_ = "I";
  }
  try {
    clock_ = IntervalClock(h_, s.T);
  } catch (const std::invalid_argument& e) {
    pm.fail("T", text::cat(e.what(), " (T = ", s.T, " s, period = ", h_, " s)"));
  }
  law_ = std::make_unique<TaylorAdaptiveLaw>(model, std::move(s));
  adapted_.clear();
  for (int i = 0; i < law_->settings().p; ++i)
    for (int k = 0; k < m; ++k)
      if (law_->settings().gamma_k[size_t(i)][k] > 0.0) adapted_.push_back(int(law_->k_offset(i)) + k);
  for (int j = 0; j < law_->settings().r; ++j)
    for (int a = 0; a < n; ++a) adapted_.push_back(int(law_->l_offset(j)) + a);
  reset();

  // Channels
  Channels& c = *ctx.channels;
  for (int a = 0; a < n; ++a) {
    const int k = sel_.index[size_t(a)] + 1;
    c.add(text::cat(name_, ".e", k), "rad", text::cat("tracking error q_d - q, joint ", k), [this, a] { return last_.e.size() ? last_.e[a] : 0.0; });
    c.add(text::cat(name_, ".ev", k), "rad/s", text::cat("sliding variable ev = e_dot + Lambda e, joint ", k), [this, a] { return last_.ev.size() ? last_.ev[a] : 0.0; });
    c.add(text::cat(name_, ".tau", k), "N m", text::cat("commanded torque, joint ", k), [this, a] { return last_.tau.size() ? last_.tau[a] : 0.0; });
    const std::string suffix = n > 1 ? std::to_string(k) : std::string();
    c.add(text::cat(name_, ".U", suffix), "N m", text::cat("robustness gain U = K1 |Y1| + K2/2 |Y2| + K3, joint ", k), [this, a] { return last_.U.size() ? last_.U[a] : 0.0; });
    c.add(text::cat(name_, ".dhat", suffix), "N m", text::cat("estimated disturbance d(t) from the lhat polynomial, joint ", k), [this, a] { return d_now_[a]; });
  }
  const auto units = law_->model().param_units();
  for (int k = 0; k < m; ++k) {
    const std::string& u = units[size_t(k)];
    c.add(text::cat(name_, ".", names[size_t(k)]), u, text::cat("estimated ", names[size_t(k)], " from the khat polynomial at the update"), [this, k] { return phi_now_[k]; });
    c.add(text::cat(name_, ".", names[size_t(k)], "_rate"), u.empty() ? "1/s" : u + "/s", text::cat("rate of the estimated ", names[size_t(k)], " (the polynomial's slope)"),
          [this, k] { return phi_rate_now_[k]; });
  }
  for (int i = 0; i < law_->settings().p; ++i)
    for (int k = 0; k < m; ++k)
      c.add(text::cat(name_, ".khat", i, "_", k), coefficient_unit(units[size_t(k)], i), text::cat("Taylor coefficient ", i, " of the estimate of parameter ", k), [this, i, k] { return theta_[law_->k_offset(i) + k]; });
  for (int j = 0; j < law_->settings().r; ++j)
    for (int a = 0; a < n; ++a)
      c.add(text::cat(name_, ".lhat", j, "_", a), coefficient_unit("N m", j), text::cat("Taylor coefficient ", j, " of the disturbance estimate, joint ", a + 1), [this, j, a] { return theta_[law_->l_offset(j) + a]; });
  c.add(name_ + ".gram_cond", "1", "condition number of the regressor's Gram matrix over the run (0 before the first update)",
        [this] { return gram_n_ ? gram_cond(gram_, true) : 0.0; });
  if (gram_memory_ > 0.0)
    c.add(name_ + ".gram_cond_windowed", "1", "condition number of the regressor's Gram matrix over gram_memory",
          [this] { return gram_n_ ? gram_cond(gram_w_, true) : 0.0; });
}

void TaylorAdaptiveController::reset() {
  theta_ = theta0_;
  law_->contain(theta_);
  clock_.restart();
  interval_ = 0;
  resets_ = 0;
  reset_jump_max_ = 0.0;
  inertia_err_sq_ = 0.0;
  inertia_err_n_ = 0;
  phi_n_ = 0;
  U_peak_ = 0.0;
  gram_ = MatX::Zero(theta0_.size(), theta0_.size());
  gram_w_ = gram_;
  gram_n_ = 0;
  cond_w_.clear();
  vif_w_.assign(size_t(law_->m()), {});
  phi_now_ = law_->phi_hat(0.0, theta_);
  phi_rate_now_ = law_->phi_rate_hat(0.0, theta_);
  d_now_ = law_->d_hat(0.0, theta_);
}

void TaylorAdaptiveController::update(double t, Plant& plant) {
  const IntervalClock::Position pos = clock_.at(t);
  const double s = pos.s;
  if (pos.interval != interval_) {
    // One or more intervals have ended: re-base by the whole number of intervals passed.
    const std::int64_t shifts = pos.interval - interval_;
    const double shift = double(shifts) * law_->settings().T;
    const VecX phi_before = law_->phi_hat(s + shift, theta_), d_before = law_->d_hat(s + shift, theta_);
    law_->rebase(theta_, shift);
    interval_ = pos.interval;
    const VecX phi_after = law_->phi_hat(s, theta_), d_after = law_->d_hat(s, theta_);
    double jump = (phi_after - phi_before).cwiseAbs().maxCoeff();
    if (d_after.size()) jump = std::max(jump, (d_after - d_before).cwiseAbs().maxCoeff());
    reset_jump_max_ = std::max(reset_jump_max_, jump);
    resets_ += long(shifts);
  }
  VecX q_des, qd_des, qdd_des;
  traj_.eval(t, q_des, qd_des, qdd_des);
  law_->eval(s, sel_.gather(plant.q()), sel_.gather(plant.qd()), q_des, qd_des, qdd_des, theta_, last_);
  plant.set_joint_torques(sel_.scatter(last_.tau));
  phi_now_ = law_->phi_hat(s, theta_);
  phi_rate_now_ = law_->phi_rate_hat(s, theta_);
  d_now_ = law_->d_hat(s, theta_);
  U_peak_ = std::max(U_peak_, last_.U.maxCoeff());
  stats_.add(t, last_.e, last_.tau);
  if (t >= stats_.transient() - 1e-12) {
    if (phi_n_ == 0) phi_min_ = phi_max_ = phi_now_, phi_sum_ = VecX::Zero(phi_now_.size());
    phi_min_ = phi_min_.cwiseMin(phi_now_);
    phi_max_ = phi_max_.cwiseMax(phi_now_);
    phi_sum_ += phi_now_;
    ++phi_n_;
  }
  if (t >= stats_.transient() - 1e-12) {
    const MatX R = law_->regressor(s, sel_.gather(plant.q()), sel_.gather(plant.qd()), q_des, qd_des, qdd_des);
    gram_.noalias() += h_ * R.transpose() * R;
    ++gram_n_;
    if (gram_memory_ > 0.0) {
      // The Gram matrix over the estimator's memory: exponential forgetting with time constant
      // gram_memory, sampled once the window is full.
      gram_w_ *= std::exp(-h_ / gram_memory_);
      gram_w_.noalias() += h_ * R.transpose() * R;
      if (t >= stats_.transient() + 3.0 * gram_memory_) {
        cond_w_.push_back(gram_cond(gram_w_, true));
        for (int k = 0; k < law_->m(); ++k)
          if (std::find(adapted_.begin(), adapted_.end(), k) != adapted_.end()) vif_w_[size_t(k)].push_back(vif(gram_w_, k));
      }
    }
  }
  if (!inertia_key_.empty() && t >= stats_.transient() - 1e-12) {
    VecX I;
    if (plant.truth(inertia_key_, I) && I.size() == 1) {
      const double e = phi_now_[0] - I[0];
      inertia_err_sq_ += e * e;
      ++inertia_err_n_;
    }
  }
  // Estimates for the next call: one Euler step of the adaptation laws.
  theta_ += h_ * last_.theta_dot;
  law_->contain(theta_);
}

namespace {
constexpr double kCondCap = 1e16;

// The normalised Gram matrix of the entries `idx` (unit diagonal; a column that never moved
// is left out).
MatX normalised(const MatX& G, const std::vector<int>& idx) {
  std::vector<int> keep;
  for (int i : idx)
    if (G(i, i) > 0.0) keep.push_back(i);
  MatX N(keep.size(), keep.size());
  for (size_t a = 0; a < keep.size(); ++a)
    for (size_t b = 0; b < keep.size(); ++b)
      N(Eigen::Index(a), Eigen::Index(b)) = G(keep[a], keep[b]) / std::sqrt(G(keep[a], keep[a]) * G(keep[b], keep[b]));
  return N;
}
}  // namespace

double TaylorAdaptiveController::gram_cond(const MatX& gram, bool with_friction) const {
  std::vector<int> idx;
  const auto constant = law_->model().constant_params();
  for (int i : adapted_) {
    const bool friction = i < law_->settings().p * law_->m() && constant[size_t(i % law_->m())];
    if (with_friction || !friction) idx.push_back(i);
  }
  const MatX N = normalised(gram, idx);
  if (N.rows() == 0) return std::nan("");
  Eigen::SelfAdjointEigenSolver<MatX> es(N, Eigen::EigenvaluesOnly);
  const double hi = es.eigenvalues().maxCoeff(), lo = es.eigenvalues().minCoeff();
  return lo > hi / kCondCap ? hi / lo : kCondCap;
}

double TaylorAdaptiveController::vif(const MatX& gram, int entry) const {
  std::vector<int> others;
  for (int i : adapted_)
    if (i != entry) others.push_back(i);
  if (!(gram(entry, entry) > 0.0)) return std::nan("");
  // 1 - R^2 of column `entry` on the others = (g_ee - g_eo G_oo^-1 g_oe) / g_ee.
  const MatX N = normalised(gram, others);
  std::vector<int> kept;
  for (int i : others)
    if (gram(i, i) > 0.0) kept.push_back(i);
  VecX g(kept.size());
  for (size_t a = 0; a < kept.size(); ++a)
    g[Eigen::Index(a)] = gram(entry, kept[a]) / std::sqrt(gram(entry, entry) * gram(kept[a], kept[a]));
  const double explained = kept.empty() ? 0.0 : g.dot(N.completeOrthogonalDecomposition().solve(g));
  const double rest = 1.0 - explained;
  return rest > 1.0 / kCondCap ? 1.0 / rest : kCondCap;
}

void TaylorAdaptiveController::finish(Metrics& m) {
  stats_.publish(m);
  if (gram_n_ > 0) {
    m.set(name_ + ".gram_cond", gram_cond(gram_, true), "1");
    const auto constant = law_->model().constant_params();
    if (std::find(constant.begin(), constant.end(), true) != constant.end())
      m.set(name_ + ".gram_cond_no_friction", gram_cond(gram_, false), "1");
    const auto names = law_->model().param_names();
    for (int k = 0; k < law_->m(); ++k)
      if (std::find(adapted_.begin(), adapted_.end(), k) != adapted_.end())
        m.set(name_ + "." + names[size_t(k)] + "_vif", vif(gram_, k), "1");
    auto median = [](std::vector<double> v) {
      if (v.empty()) return std::nan("");
      std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
      return v[v.size() / 2];
    };
    if (gram_memory_ > 0.0) {
      m.set(name_ + ".gram_cond_windowed", median(cond_w_), "1");
      for (int k = 0; k < law_->m(); ++k)
        if (!vif_w_[size_t(k)].empty()) m.set(name_ + "." + names[size_t(k)] + "_vif_windowed", median(vif_w_[size_t(k)]), "1");
    }
  }
  m.set(name_ + ".U_peak", U_peak_, "N m");
  m.set(name_ + ".resets", double(resets_), "");
  m.set(name_ + ".reset_jump_max", reset_jump_max_, "");
  if (inertia_err_n_ > 0) m.set(name_ + ".Ihat_err_rms", std::sqrt(inertia_err_sq_ / double(inertia_err_n_)), "kg m^2");
  // The estimated functions at the last update, e.g. <ctl>.Ihat_final, <ctl>.fchat_final.
  const auto names = law_->model().param_names();
  const auto units = law_->model().param_units();
  for (size_t k = 0; k < names.size(); ++k) {
    const Eigen::Index i = Eigen::Index(k);
    m.set(name_ + "." + names[k] + "_final", phi_now_[i], units[k]);
    if (phi_n_ == 0) continue;
    m.set(name_ + "." + names[k] + "_mean", phi_sum_[i] / double(phi_n_), units[k]);
    m.set(name_ + "." + names[k] + "_min", phi_min_[i], units[k]);
    m.set(name_ + "." + names[k] + "_max", phi_max_[i], units[k]);
  }
}

std::unique_ptr<Controller> make_taylor_adaptive_controller(std::shared_ptr<const RegressorRegistry> models) {
  return std::make_unique<TaylorAdaptiveController>(std::move(models));
}

ParamDecls taylor_adaptive_params() {
  using enum ParamType;
  return ParamDecls("Taylor-series adaptive law (seed 001, eqs. 10-17, 25-28): phi(t), d(t) as polynomials on intervals of T")
      .required("model", String, "", "regressor model: single_link (1 joint, phi = I) or two_link_payload (2 joints, phi = p1 p2 p3)")
      .optional("fv", Numbers, "N m s/rad", "0", "friction=known: viscous friction compensated (1 number, or one per joint)")
      .optional("fc", Numbers, "N m", "0", "friction=known: Coulomb friction compensated (1 number, or one per joint)")
      .choice("friction", {"known", "adapted"}, "known",
              "the model's friction: known (fv, fc compensated) or adapted (estimated as constant parameters of khat0)")
      .choice("friction_sign", {"qr", "q"}, "qr", "Coulomb term fc sgn(qr_dot) or fc sgn(qd)")
      .required("Kv", Numbers, "N m s/rad", "gain on ev = e_dot + Lambda e, > 0 (1 number, or one per joint)")
      .required("Lambda", Numbers, "1/s", "sliding-variable slope, > 0 (1 number, or one per joint)")
      .optional("p", Integer, "", "2", "terms of phi's polynomial, khat0..khat<p-1> (1 to 8)")
      .optional("r", Integer, "", "2", "terms of d's polynomial, lhat0..lhat<r-1> (0 to 8)")
      .optional("T", Number, "s", "0.002", "interval length: the polynomials are re-based every T")
      .optional("gamma", Numbers, "", "1", "adaptation gains of khat0..khat<p-1> (1 number, or p)")
      .optional("gamma_d", Numbers, "", "1", "adaptation gains of lhat0..lhat<r-1> (1 number, or r)")
      .optional("khat<i>", Numbers, "(model)", "(khat<i>_rho, or 0)", "initial estimate of phi's i-th Taylor coefficient (m numbers)")
      .optional("khat<i>_gamma", Numbers, "", "(gamma's entry i)", "adaptation gains of khat<i>, per entry (1 or m)")
      .optional("khat<i>_rho", Numbers, "(model)", "0", "centre of khat<i>'s projection box (1 or m)")
      .optional("khat<i>_sigma", Numbers, "(model)", "", "half-widths of khat<i>'s projection box, > 0 (none: unbounded)")
      .optional("lhat<j>", Numbers, "N m", "(lhat<j>_rho, or 0)", "initial estimate of d's j-th Taylor coefficient (1 or n)")
      .optional("lhat<j>_gamma", Numbers, "", "(gamma_d's entry j)", "adaptation gains of lhat<j>, per joint (1 or n)")
      .optional("lhat<j>_rho", Numbers, "N m", "0", "centre of lhat<j>'s projection box (1 or n)")
      .optional("lhat<j>_sigma", Numbers, "N m", "", "half-widths of lhat<j>'s projection box, > 0 (none: unbounded)")
      .optional("proj_q", Number, "", "4", "exponent q >= 2 of the smooth projection's box norm")
      .optional("proj_eps", Number, "", "0.1", "projection boundary layer eps in (0, 1)")
      .optional("K1", Number, "", "0", "robustness U = K1 |Y1| + K2/2 |Y2| + K3 at s = T: coefficient of |Y1| (or give cp, cd)")
      .optional("K2", Number, "", "0", "robustness at s = T: coefficient of |Y2|/2")
      .optional("K3", Numbers, "N m", "0", "robustness at s = T: constant term (1 number, or one per joint)")
      .choice("robustness", {"eq10", "eq28"}, "eq10",
              "eq10: the residue bounds at s = t - t0, K1 (s/T)^p, K2 (s/T)^(p-1), K3 (s/T)^r (U = 0 at each window's "
              "start, the seed's eq. 10); eq28: held at their values at s = T (the constant U of the seed's eq. 28)")
      .optional("cp", Number, "", "0", "bound on phi's p-th derivative: K1 = cp T^p/p!, K2 = cp T^(p-1)/(p-1)! (instead of K1, K2)")
      .optional("cd", Number, "", "0", "bound on d's r-th derivative: K3 = cd T^r/r! (instead of K3)")
      .choice("switch", {"sgn", "sat"}, "sgn", "robustness term U sgn(ev), or U sat(ev / boundary)")
      .optional("gram_memory", Number, "s", "0",
                "> 0: also the regressor's Gram matrix over this memory (exponential forgetting): metrics "
                "gram_cond_windowed, <name>_vif_windowed (medians over the run), channel gram_cond_windowed")
      .optional("boundary", Number, "rad/s", "", "boundary-layer width of sat (required with switch=sat)")
      .include(joint_selection_params())
      .include(trajectory_params())
      .include(transient_param());
}

}  // namespace tvsim
