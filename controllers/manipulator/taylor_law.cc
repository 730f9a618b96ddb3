#include "controllers/manipulator/taylor_law.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tvsim {

namespace {
double ipow(double x, int k) {  // x^k for k >= 0, with 0^0 = 1
  double r = 1.0;
  for (int i = 0; i < k; ++i) r *= x;
  return r;
}
}  // namespace

double binomial(int n, int k) {
  double c = 1.0;
  for (int i = 1; i <= k; ++i) c = c * double(n - k + i) / double(i);
  return c;
}

TaylorAdaptiveLaw::TaylorAdaptiveLaw(std::shared_ptr<const RegressorModel> model, TaylorSettings s)
    : model_(std::move(model)), s_(std::move(s)), n_(model_->dof()), m_(model_->num_params()) {
  if (s_.p < 1 || s_.r < 0) throw std::invalid_argument("taylor law: need p >= 1 and r >= 0");
  if (int(s_.gamma_k.size()) != s_.p || int(s_.gamma_l.size()) != s_.r)
    throw std::invalid_argument("taylor law: one gain block per polynomial term");
  s_.proj_k.resize(size_t(s_.p));
  s_.proj_l.resize(size_t(s_.r));
  if (s_.K3.size() == 0) s_.K3 = VecX::Zero(n_);
}

void TaylorAdaptiveLaw::eval(double s, const VecX& q, const VecX& qd, const VecX& q_des, const VecX& qd_des,
                             const VecX& qdd_des, const VecX& theta, TaylorEval& out) const {
  out.e = q - q_des;
  const VecX e_dot = qd - qd_des;
  out.ev = e_dot + s_.Lambda.cwiseProduct(out.e);
  const VecX qr_dot = qd_des - s_.Lambda.cwiseProduct(out.e);
  const VecX qr_ddot = qdd_des - s_.Lambda.cwiseProduct(e_dot);
  const MatX Y1 = model_->Y1(q, qd, qr_dot, qr_ddot);
  const MatX Y2h = 0.5 * model_->Y2(q, qd + qr_dot);  // 1/2 Y2(q, qd + qr_dot)

  out.tau = model_->known_torque(q, qd, qr_dot) - s_.Kv.cwiseProduct(out.ev);
  out.theta_dot.resize(theta_size());
  for (int i = 0; i < s_.p; ++i) {
    // W_0 = Y1; W_i = s^i Y1 + i s^(i-1) 1/2 Y2
    MatX W = ipow(s, i) * Y1;
    if (i >= 1) W += double(i) * ipow(s, i - 1) * Y2h;
    const VecX k = theta.segment(k_offset(i), m_);
    out.tau += W * k;
    const VecX y = -s_.gamma_k[size_t(i)].cwiseProduct(W.transpose() * out.ev);
    out.theta_dot.segment(k_offset(i), m_) = s_.proj_k[size_t(i)].apply(k, y, s_.gamma_k[size_t(i)]);
  }
  for (int j = 0; j < s_.r; ++j) {
    const VecX l = theta.segment(l_offset(j), n_);
    const double sj = ipow(s, j);
    out.tau -= sj * l;
    const VecX y = s_.gamma_l[size_t(j)].cwiseProduct(sj * out.ev);
    out.theta_dot.segment(l_offset(j), n_) = s_.proj_l[size_t(j)].apply(l, y, s_.gamma_l[size_t(j)]);
  }
  // The residue bounds at s (eq. 10) or at T (eq. 28): K(s) = K (s/T)^k.
  double f1 = 1.0, f2 = 1.0, f3 = 1.0;
  if (s_.bounds == ResidueBounds::WindowTime) {
    const double x = std::clamp(s / s_.T, 0.0, 1.0);
    f1 = ipow(x, s_.p), f2 = ipow(x, s_.p - 1), f3 = ipow(x, s_.r);
  }
  out.U.resize(n_);
  for (int a = 0; a < n_; ++a) {
    out.U[a] = f1 * s_.K1 * Y1.row(a).cwiseAbs().sum() + f2 * s_.K2 * Y2h.row(a).cwiseAbs().sum() + f3 * s_.K3[a];
    const double w = s_.sw == SwitchKind::Sgn ? sgn(out.ev[a]) : std::clamp(out.ev[a] / s_.boundary, -1.0, 1.0);
    out.tau[a] -= out.U[a] * w;
  }
}

MatX TaylorAdaptiveLaw::regressor(double s, const VecX& q, const VecX& qd, const VecX& q_des, const VecX& qd_des,
                                  const VecX& qdd_des) const {
  const VecX e = q - q_des, e_dot = qd - qd_des;
  const VecX qr_dot = qd_des - s_.Lambda.cwiseProduct(e);
  const VecX qr_ddot = qdd_des - s_.Lambda.cwiseProduct(e_dot);
  const MatX Y1 = model_->Y1(q, qd, qr_dot, qr_ddot);
  const MatX Y2h = 0.5 * model_->Y2(q, qd + qr_dot);
  MatX R = MatX::Zero(n_, theta_size());
  for (int i = 0; i < s_.p; ++i) {
    MatX W = ipow(s, i) * Y1;
    if (i >= 1) W += double(i) * ipow(s, i - 1) * Y2h;
    R.middleCols(k_offset(i), m_) = W;
  }
  for (int j = 0; j < s_.r; ++j) R.middleCols(l_offset(j), n_) = -ipow(s, j) * MatX::Identity(n_, n_);
  return R;
}

void TaylorAdaptiveLaw::rebase(VecX& theta, double shift) const {
  const VecX old = theta;
  for (int i = 0; i < s_.p; ++i) {
    VecX acc = VecX::Zero(m_);
    for (int mm = i; mm < s_.p; ++mm) acc += binomial(mm, i) * ipow(shift, mm - i) * old.segment(k_offset(mm), m_);
    theta.segment(k_offset(i), m_) = acc;
  }
  for (int j = 0; j < s_.r; ++j) {
    VecX acc = VecX::Zero(n_);
    for (int mm = j; mm < s_.r; ++mm) acc += binomial(mm, j) * ipow(shift, mm - j) * old.segment(l_offset(mm), n_);
    theta.segment(l_offset(j), n_) = acc;
  }
}

void TaylorAdaptiveLaw::contain(VecX& theta) const {
  for (int i = 0; i < s_.p; ++i) {
    VecX k = theta.segment(k_offset(i), m_);
    s_.proj_k[size_t(i)].contain(k);
    theta.segment(k_offset(i), m_) = k;
  }
  for (int j = 0; j < s_.r; ++j) {
    VecX l = theta.segment(l_offset(j), n_);
    s_.proj_l[size_t(j)].contain(l);
    theta.segment(l_offset(j), n_) = l;
  }
}

VecX TaylorAdaptiveLaw::phi_hat(double s, const VecX& theta) const {
  VecX v = VecX::Zero(m_);
  for (int i = 0; i < s_.p; ++i) v += ipow(s, i) * theta.segment(k_offset(i), m_);
  return v;
}

VecX TaylorAdaptiveLaw::phi_rate_hat(double s, const VecX& theta) const {
  VecX v = VecX::Zero(m_);
  for (int i = 1; i < s_.p; ++i) v += double(i) * ipow(s, i - 1) * theta.segment(k_offset(i), m_);
  return v;
}

VecX TaylorAdaptiveLaw::d_hat(double s, const VecX& theta) const {
  VecX v = VecX::Zero(n_);
  for (int j = 0; j < s_.r; ++j) v += ipow(s, j) * theta.segment(l_offset(j), n_);
  return v;
}

double TaylorAdaptiveLaw::estimate_energy(const VecX& err) const {
  double V = 0.0;
  for (int i = 0; i < s_.p; ++i) {
    const VecX e = err.segment(k_offset(i), m_);
    const VecX& g = s_.gamma_k[size_t(i)];
    for (int k = 0; k < m_; ++k)
      if (g[k] > 0.0) V += 0.5 * e[k] * e[k] / g[k];  // a zero gain freezes an entry: not in V
  }
  for (int j = 0; j < s_.r; ++j) {
    const VecX e = err.segment(l_offset(j), n_);
    V += 0.5 * e.cwiseProduct(e).cwiseQuotient(s_.gamma_l[size_t(j)]).sum();
  }
  return V;
}

}  // namespace tvsim
