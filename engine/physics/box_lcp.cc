#include "engine/physics/box_lcp.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <vector>

namespace tvsim {

namespace {

enum : char { kFree = 0, kLower = 1, kUpper = 2 };

// x for the given sets: the bound on L and U, the exact solve of the free block on F.
void solve_sets(const MatX& W, const VecX& q, const VecX& lo, const VecX& hi, const std::vector<char>& s, VecX& x) {
  const int m = int(q.size());
  std::vector<int> F;
  for (int i = 0; i < m; ++i) {
    if (s[size_t(i)] == kLower) x[i] = lo[i];
    else if (s[size_t(i)] == kUpper) x[i] = hi[i];
    else F.push_back(i);
  }
  if (F.empty()) return;
  const int f = int(F.size());
  MatX A(f, f);
  VecX b(f);
  for (int r = 0; r < f; ++r) {
    double v = -q[F[size_t(r)]];
    for (int c = 0; c < m; ++c)
      if (s[size_t(c)] != kFree) v -= W(F[size_t(r)], c) * x[c];
    b[r] = v;
    for (int c = 0; c < f; ++c) A(r, c) = W(F[size_t(r)], F[size_t(c)]);
  }
  const VecX xf = A.llt().solve(b);
  for (int r = 0; r < f; ++r) x[F[size_t(r)]] = xf[r];
}

// Largest violation of the conditions at x with the sets s.
double violation(const VecX& x, const VecX& w, const VecX& lo, const VecX& hi, const std::vector<char>& s) {
  double r = 0.0;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double d = std::max(lo[i] - x[i], x[i] - hi[i]);
    if (d > 0.0) r = std::max(r, d);
    if (s[size_t(i)] == kLower) r = std::max(r, -w[i]);
    else if (s[size_t(i)] == kUpper) r = std::max(r, w[i]);
    else r = std::max(r, std::abs(w[i]));
  }
  return r;
}

// Primal-dual active-set iteration from the sets s; true when the sets settle.
bool active_set(const MatX& W, const VecX& q, const VecX& lo, const VecX& hi, std::vector<char>& s, VecX& x,
                int& iterations) {
  const int m = int(q.size());
  std::vector<char> next(static_cast<size_t>(m));
  for (int it = 0; it < 4 * m + 8; ++it) {
    ++iterations;
    solve_sets(W, q, lo, hi, s, x);
    const VecX w = W * x + q;
    for (int i = 0; i < m; ++i) {
      const double v = x[i] - w[i] / W(i, i);
      next[size_t(i)] = v < lo[i] ? kLower : v > hi[i] ? kUpper : kFree;
    }
    if (next == s) return true;
    s.swap(next);
  }
  return false;
}

}  // namespace

BoxLcpResult solve_box_lcp(const MatX& W, const VecX& q, const VecX& lo, const VecX& hi, VecX& x) {
  BoxLcpResult out;
  const int m = int(q.size());
  x = VecX::Zero(m);
  if (m == 0) { out.ok = true; return out; }
  std::vector<char> s(size_t(m), kFree);
  bool settled = active_set(W, q, lo, hi, s, x, out.iterations);
  if (!settled) {
    // Projected Gauss-Seidel from the last iterate (clamped) finds the sets; the active-set
    // iteration then makes the answer exact.
    for (int i = 0; i < m; ++i) x[i] = std::clamp(x[i], lo[i], hi[i]);
    const double scale = std::max(1.0, q.cwiseAbs().maxCoeff());
    for (int sweep = 0; sweep < 20000; ++sweep) {
      double change = 0.0;
      for (int i = 0; i < m; ++i) {
        const double wi = W.row(i).dot(x) + q[i];
        const double xi = std::clamp(x[i] - wi / W(i, i), lo[i], hi[i]);
        change = std::max(change, std::abs(xi - x[i]) * W(i, i));
        x[i] = xi;
      }
      if (change < 1e-15 * scale) break;
    }
    for (int i = 0; i < m; ++i) {
      const double tol = 1e-12 * (1.0 + std::abs(x[i]));
      s[size_t(i)] = x[i] <= lo[i] + tol ? kLower : x[i] >= hi[i] - tol ? kUpper : kFree;
    }
    settled = active_set(W, q, lo, hi, s, x, out.iterations);
    solve_sets(W, q, lo, hi, s, x);
  }
  const VecX w = W * x + q;
  out.residual = violation(x, w, lo, hi, s);
  const double scale = q.cwiseAbs().maxCoeff() + (W * x).cwiseAbs().maxCoeff();
  out.ok = out.residual <= 1e-9 * std::max(scale, 1e-300) || out.residual == 0.0;
  return out;
}

}  // namespace tvsim
