// BulletPlant, joint stops and Coulomb friction as modes with events (joint_events.h):
// the guards, the impact map over every joint at its stop, holds that end bouncing, and
// the acceleration complementarity problem that decides which joints stay stuck or held.
#include "engine/physics/bullet_plant_internal.h"

#include <limits>

#include "engine/physics/box_lcp.h"

namespace tvsim {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

void BulletPlant::count_constrained() {
  constrained_count_ = 0;
  for (const JointMode& m : joint_modes_) constrained_count_ += m.mode != kFree;
}

void BulletPlant::free_accelerations(double t, const double* y, const std::vector<int>& release,
                                     std::vector<double>& acc) {
  const PlantModel& pm = *model_;
  std::vector<JointMode> saved;
  saved.reserve(release.size());
  for (int e : release) {
    saved.push_back(joint_modes_[size_t(e)]);
    joint_modes_[size_t(e)].mode = kFree;
    joint_modes_[size_t(e)].dir = 0;
  }
  count_constrained();
  scratch_->dy.resize(size_t(state_size()));
  bullet_pass_ = true;  // the inverse inertia's columns come from Bullet's cached inertias
  derivative(t, y, scratch_->dy.data());
  bullet_pass_ = false;
  const int vj = pm.joint_rate_offset();
  acc.assign(scratch_->dy.begin() + vj, scratch_->dy.begin() + vj + mb_->getNumDofs());
  for (size_t k = 0; k < release.size(); ++k) {
    const double force = joint_modes_[size_t(release[k])].force;
    joint_modes_[size_t(release[k])] = saved[k];
    joint_modes_[size_t(release[k])].force = force;
  }
  count_constrained();
}

void BulletPlant::inverse_inertia_block(const std::vector<int>& rows, MatX& W, MatX& cols) {
  const PlantModel& pm = *model_;
  const int N = 6 + mb_->getNumDofs();
  const int m = int(rows.size());
  cols.resize(N, m);
  for (int c = 0; c < m; ++c) effective_inverse_column(6 + pm.event_joints[size_t(rows[size_t(c)])].dof, cols.col(c).data());
  W.resize(m, m);
  for (int r = 0; r < m; ++r)
    for (int c = 0; c < m; ++c) W(r, c) = cols(6 + pm.event_joints[size_t(rows[size_t(r)])].dof, c);
  W = 0.5 * (W + W.transpose());
}

namespace {
// Bounds of a constrained joint's generalized force (along +qd).
void force_bounds(const PlantEventJoint& j, int mode, double& lo, double& hi) {
  const double fc = j.coulomb;
  if (mode == BulletPlant::kStuck) { lo = -fc; hi = fc; return; }
  if (j.lower == j.upper) { lo = -kInf; hi = kInf; return; }  // a locked joint
  if (mode == BulletPlant::kAtLower) { lo = -fc; hi = kInf; }
  else { lo = -kInf; hi = fc; }
}
}  // namespace

// Tolerances that keep round-off from switching a mode back and forth: a joint
// penetrates its stop by kGapTol (1 + |stop|) before the crossing counts, and a
// constraint's force leaves its bounds by kForceTol of the plant's largest constraint
// force (or Coulomb bound) before it lets its joint go.
constexpr double kGapTol = 1e-12, kForceTol = 1e-9;

void BulletPlant::guards(double t, const double* y, double* g) {
  const PlantModel& pm = *model_;
  double scale = 0.0;
  if (constrained_count_ > 0) {  // the constraint forces at (t, y)
    scratch_->dy.resize(size_t(state_size()));
    derivative(t, y, scratch_->dy.data());
    for (size_t e = 0; e < pm.event_joints.size(); ++e)
      if (joint_modes_[e].mode != kFree)
        scale = std::max({scale, std::abs(joint_modes_[e].force), pm.event_joints[e].coulomb});
  }
  for (size_t e = 0; e < pm.event_joints.size(); ++e) {
    const PlantEventJoint& j = pm.event_joints[e];
    const JointMode& m = joint_modes_[e];
    double* ge = g + 3 * e;
    ge[0] = ge[1] = ge[2] = kInf;
    if (m.mode == kFree) {
      const double q = y[j.qi];
      if (j.limited)
        ge[0] = std::min(q - j.lower + kGapTol * (1.0 + std::abs(j.lower)), j.upper - q + kGapTol * (1.0 + std::abs(j.upper)));
      if (j.coulomb > 0.0 && m.dir != 0) ge[1] = m.dir * y[j.vi];
    } else {
      double lo, hi;
      force_bounds(j, m.mode, lo, hi);
      ge[2] = std::min(m.force - lo, hi - m.force) + kForceTol * scale;
    }
  }
}

bool BulletPlant::settle_constrained(double t, double* y) {
  const PlantModel& pm = *model_;
  std::vector<int> rows;
  for (size_t e = 0; e < pm.event_joints.size(); ++e)
    if (joint_modes_[e].mode != kFree) rows.push_back(int(e));
  if (rows.empty()) return false;
  std::vector<double> acc;
  free_accelerations(t, y, rows, acc);
  MatX W, cols;
  inverse_inertia_block(rows, W, cols);
  const int m = int(rows.size());
  VecX q(m), lo(m), hi(m), lambda;
  for (int i = 0; i < m; ++i) {
    const PlantEventJoint& j = pm.event_joints[size_t(rows[size_t(i)])];
    q[i] = acc[size_t(j.dof)];
    force_bounds(j, joint_modes_[size_t(rows[size_t(i)])].mode, lo[i], hi[i]);
  }
  const BoxLcpResult r = solve_box_lcp(W, q, lo, hi, lambda);
  if (!r.ok)
    throw RunError(fmt::format("body '{}': the constraint forces of its stuck and held joints at t = {} s have no "
                               "solution (residual {:.3g} after {} iterations)", pm.name, t, r.residual, r.iterations));
  // A force at its bound lets its joint go (it slips, or lifts off its stop) when the
  // joint's acceleration away is more than round-off; at the bound with none it stays.
  const VecX w = W * lambda + q;
  const double atol = kForceTol * q.cwiseAbs().maxCoeff();
  bool changed = false;
  for (int i = 0; i < m; ++i) {
    JointMode& jm = joint_modes_[size_t(rows[size_t(i)])];
    const PlantEventJoint& j = pm.event_joints[size_t(rows[size_t(i)])];
    if ((lambda[i] == lo[i] && w[i] > atol) || (lambda[i] == hi[i] && w[i] < -atol)) {
      jm.mode = kFree;
      jm.dir = j.coulomb > 0.0 ? (lambda[i] == lo[i] ? +1 : -1) : 0;
      jm.force = 0.0;
      y[j.vi] = 0.0;
      changed = true;
    } else {
      jm.force = lambda[i];
    }
  }
  count_constrained();
  return changed;
}

bool BulletPlant::settle_joint_modes(double t, double* y, double /*h*/) {
  const PlantModel& pm = *model_;
  if (pm.event_joints.empty()) return false;
  event_stats_.stepped = true;
  bool changed = false, candidates = false;
  for (size_t e = 0; e < pm.event_joints.size(); ++e) {
    const PlantEventJoint& j = pm.event_joints[e];
    JointMode& m = joint_modes_[e];
    const double q = y[j.qi], qd = y[j.vi];
    if (m.mode != kFree) {
      // Someone moved the state (a reset): the constraint no longer describes it.
      const bool off_stop = (m.mode == kAtLower && q != j.lower) || (m.mode == kAtUpper && q != j.upper);
      if (qd != 0.0 || off_stop) { m.mode = kFree; m.dir = 0; changed = true; }
      else { candidates = true; continue; }
    }
    if (j.coulomb > 0.0) {
      if (qd != 0.0) m.dir = qd > 0.0 ? 1 : -1;
      else if (m.dir == 0) { m.mode = kStuck; candidates = true; }
    }
    if (j.limited && qd == 0.0 && (q == j.lower || q == j.upper) && m.dir == 0) {
      m.mode = q == j.lower ? kAtLower : kAtUpper;
      candidates = true;
    }
  }
  count_constrained();
  if (!candidates) return changed;
  std::vector<JointMode> before = joint_modes_;
  const bool released = settle_constrained(t, y);
  for (size_t e = 0; e < joint_modes_.size(); ++e) {
    if (joint_modes_[e].mode == before[e].mode) continue;
    changed = true;
  }
  return changed || released;
}

double BulletPlant::impact(double t, double* y, const std::vector<int>& contacts, const std::vector<int>& sides,
                           const std::vector<double>* restitution, bool at_stops) {
  const PlantModel& pm = *model_;
  const int m = int(contacts.size());
  if (m == 0) return 0.0;
  for (int i = 0; i < m && at_stops; ++i) {
    const PlantEventJoint& j = pm.event_joints[size_t(contacts[size_t(i)])];
    y[j.qi] = sides[size_t(i)] < 0 ? j.lower : j.upper;
  }
  std::vector<double> acc;
  free_accelerations(t, y, {}, acc);  // caches the articulated inertias of this configuration
  MatX W, cols;
  inverse_inertia_block(contacts, W, cols);
  VecX v(m), lo(m), hi(m), e(m);
  double vmax = 0.0;
  for (int i = 0; i < m; ++i) {
    const int k = contacts[size_t(i)];
    const PlantEventJoint& j = pm.event_joints[size_t(k)];
    v[i] = y[j.vi];
    vmax = std::max(vmax, std::abs(v[i]));
    if (sides[size_t(i)] < 0) { lo[i] = 0.0; hi[i] = kInf; }
    else { lo[i] = -kInf; hi[i] = 0.0; }
    e[i] = restitution ? (*restitution)[size_t(i)]
                       : joint_modes_[size_t(k)].mode == kFree ? j.restitution : 0.0;  // resting on its stop: plastic
  }
  const int vj = pm.joint_rate_offset();
  double dE = 0.0;
  auto apply = [&](const VecX& p) {
    dE += p.dot(v) + 0.5 * p.dot(W * p);
    const VecX dv = cols * p;  // Bullet's order: base angular, base linear (world), joints
    if (pm.floating)
      for (int c = 0; c < 3; ++c) { y[pm.nq + c] += dv[3 + c]; y[pm.nq + 3 + c] += dv[c]; }
    for (int d = 0; d < mb_->getNumDofs(); ++d) y[vj + d] += dv[6 + d];
    v += W * p;
  };
  auto solve = [&](VecX& p) {
    const BoxLcpResult r = solve_box_lcp(W, v, lo, hi, p);
    if (!r.ok)
      throw RunError(fmt::format("body '{}': the impact of {} joints at their stops at t = {} s has no solution "
                                 "(residual {:.3g})", pm.name, m, t, r.residual));
  };
  // Compression: the plastic impact (no contact approaching afterwards, none pulling).
  VecX pc;
  solve(pc);
  apply(pc);
  // Restitution: each joint's share e_i of its compression impulse (Poisson), scaled down
  // where the joints' coupling would let the shares add energy: the kinetic energy the
  // restitution phase gives back, 1/2 pr' W pr, never exceeds what compression took, 1/2 pc' W pc.
  VecX pr = e.cwiseProduct(pc);
  const double Ec = pc.dot(W * pc), Er = pr.dot(W * pr);
  if (Er > Ec && Er > 0.0) pr *= std::sqrt(Ec / Er);
  if (pr.cwiseAbs().maxCoeff() > 0.0) {
    apply(pr);
    // A joint the others' restitution pushed back into its stop: a second plastic impact.
    bool approaching = false;
    for (int i = 0; i < m; ++i) approaching |= sides[size_t(i)] < 0 ? v[i] < 0.0 : v[i] > 0.0;
    if (approaching) {
      VecX p2;
      solve(p2);
      apply(p2);
    }
  }
  // Round-off of the plastic solve: a joint left at its stop is at rest there exactly.
  for (int i = 0; i < m; ++i) {
    const PlantEventJoint& j = pm.event_joints[size_t(contacts[size_t(i)])];
    const bool into = sides[size_t(i)] < 0 ? y[j.vi] < 0.0 : y[j.vi] > 0.0;
    if (into || std::abs(y[j.vi]) <= 1e-13 * vmax) y[j.vi] = 0.0;
  }
  invalidate();
  return dE;
}

void BulletPlant::stop_impacts_for_bullet_step(double t, double dt) {
  const PlantModel& pm = *model_;
  if (pm.stops.empty()) return;
  event_stats_.stepped = true;
  double* y = y_;
  std::vector<int> contacts, sides;
  bool approaching = false;
  for (size_t e = 0; e < pm.event_joints.size(); ++e) {
    const PlantEventJoint& j = pm.event_joints[e];
    if (!j.limited) continue;
    const double q = y[j.qi], qd = y[j.vi];
    const double gl = q - j.lower, gu = j.upper - q;
    int side = 0;
    if (gl + std::min(qd, 0.0) * dt <= 0.0 && gl <= gu) side = -1;  // reaches (or is at) the lower stop
    else if (gu - std::max(qd, 0.0) * dt <= 0.0) side = +1;
    if (side == 0) continue;
    contacts.push_back(int(e));
    sides.push_back(side);
    approaching |= side < 0 ? qd < 0.0 : qd > 0.0;
  }
  if (!approaching) return;
  std::vector<double> acc;
  free_accelerations(t, y, {}, acc);
  std::vector<double> e(contacts.size(), 0.0);
  bool restitution = false;
  for (size_t c = 0; c < contacts.size(); ++c) {
    const PlantEventJoint& j = pm.event_joints[size_t(contacts[c])];
    const double s = (sides[c] < 0 ? 1.0 : -1.0) * y[j.vi];  // separating rate
    if (s < 0.0 && -s > std::abs(acc[size_t(j.dof)]) * dt) { e[c] = j.restitution; restitution |= e[c] > 0.0; }
  }
  if (!restitution) return;  // Bullet's plastic rows do the rest
  const double dE = impact(t, y, contacts, sides, &e, false);
  ++event_stats_.impacts;
  event_stats_.energy_lost -= dE;
  event_stats_.worst_gain = std::max(event_stats_.worst_gain, dE);
}

void BulletPlant::joint_event(double t, double* y, double h, const std::vector<int>& fired) {
  const PlantModel& pm = *model_;
  const std::vector<JointMode> before = joint_modes_;
  std::vector<char> released(pm.event_joints.size(), 0);
  // 1. Constraint forces that left their bounds release their joints; a slip that reached
  // qd = 0 stops there (stuck until the forces say otherwise).
  for (int k : fired) {
    const size_t e = size_t(k / 3);
    const PlantEventJoint& j = pm.event_joints[e];
    JointMode& jm = joint_modes_[e];
    if (k % 3 == 2 && jm.mode != kFree) {
      double lo, hi;
      force_bounds(j, jm.mode, lo, hi);
      // The bound the force reached: its lower one (-coulomb, or the stop's side) sets the
      // joint moving up, its upper one down.
      jm.dir = j.coulomb > 0.0 ? (jm.force - lo <= hi - jm.force ? +1 : -1) : 0;
      jm.mode = kFree;
      jm.force = 0.0;
      released[e] = 1;
    } else if (k % 3 == 1 && jm.mode == kFree) {
      y[j.vi] = 0.0;
      jm.mode = kStuck;
    }
  }
  count_constrained();
  // 2. Every limited joint at (or within the grouping window of) its stop is a contact of
  // one impact: held joints, and free joints within |qd| * window of the stop.
  const double window = 1e-6 * h;
  std::vector<int> contacts, sides;
  bool approaching = false;
  for (size_t e = 0; e < pm.event_joints.size(); ++e) {
    const PlantEventJoint& j = pm.event_joints[e];
    JointMode& jm = joint_modes_[e];
    if (!j.limited) continue;
    if (jm.mode == kAtLower || jm.mode == kAtUpper) {
      contacts.push_back(int(e));
      sides.push_back(jm.mode == kAtLower ? -1 : +1);
      continue;
    }
    const double q = y[j.qi], qd = y[j.vi];
    const double gl = q - j.lower, gu = j.upper - q;
    const double tl = std::max(std::abs(qd) * window, 2.0 * kGapTol * (1.0 + std::abs(j.lower)));
    const double tu = std::max(std::abs(qd) * window, 2.0 * kGapTol * (1.0 + std::abs(j.upper)));
    int side = 0;
    if (gl <= tl && gl <= gu) side = -1;
    else if (gu <= tu) side = +1;
    if (side == 0) continue;
    contacts.push_back(int(e));
    sides.push_back(side);
    y[j.qi] = side < 0 ? j.lower : j.upper;
    approaching |= side < 0 ? qd < 0.0 : qd > 0.0;
  }
  invalidate();
  double dE = 0.0;
  if (approaching) {
    dE = impact(t, y, contacts, sides);
    ++event_stats_.impacts;
    // A joint that was stuck moves after the impulse (friction gives none); a held joint
    // that the impulse lifted off its stop is free.
    for (size_t e = 0; e < pm.event_joints.size(); ++e) {
      const PlantEventJoint& j = pm.event_joints[e];
      JointMode& jm = joint_modes_[e];
      if (jm.mode != kFree && y[j.vi] != 0.0) {
        jm.mode = kFree;
        jm.dir = j.coulomb > 0.0 ? (y[j.vi] > 0.0 ? 1 : -1) : 0;
        jm.force = 0.0;
      }
    }
    count_constrained();
  }
  // 3. Bouncing ends: a free contact whose separating rate s is below the resting speed
  // |a| h / 2 (a its acceleration: pressed into the stop, its rebound would come back
  // within h), or that left the impact at rest, is held at the stop (its rebound taken by
  // the projection onto qd = 0 of it and every held joint, in the inertia's metric, which
  // never adds energy). Step 4 then lets go of those whose acceleration points away.
  std::vector<int> hold, hold_sides;
  if (!contacts.empty()) {
    std::vector<double> acc;
    free_accelerations(t, y, {}, acc);
    for (size_t c = 0; c < contacts.size(); ++c) {
      const int e = contacts[c];
      if (joint_modes_[size_t(e)].mode != kFree || released[size_t(e)]) continue;  // leaving its stop now
      const PlantEventJoint& j = pm.event_joints[size_t(e)];
      const double n = sides[c] < 0 ? 1.0 : -1.0;
      const double s = n * y[j.vi], a = n * acc[size_t(j.dof)];
      if (s < 0.0) continue;  // cannot be: the impact left none approaching
      if (2.0 * s <= std::abs(a) * h) { hold.push_back(e); hold_sides.push_back(sides[c]); }
    }
  }
  if (!hold.empty()) {
    // The projection keeps the joints already held at rest too (rows of the same solve).
    std::vector<int> rows = hold;
    for (size_t e = 0; e < pm.event_joints.size(); ++e)
      if (joint_modes_[e].mode == kAtLower || joint_modes_[e].mode == kAtUpper) rows.push_back(int(e));
    MatX W, cols;
    inverse_inertia_block(rows, W, cols);
    const int m = int(rows.size());
    VecX v(m);
    for (int i = 0; i < m; ++i) v[i] = y[pm.event_joints[size_t(rows[size_t(i)])].vi];
    if (v.cwiseAbs().maxCoeff() > 0.0) {
      const VecX p = -W.llt().solve(v);
      dE += p.dot(v) + 0.5 * p.dot(W * p);
      const VecX dv = cols * p;
      const int vj = pm.joint_rate_offset();
      if (pm.floating)
        for (int c = 0; c < 3; ++c) { y[pm.nq + c] += dv[3 + c]; y[pm.nq + 3 + c] += dv[c]; }
      for (int d = 0; d < mb_->getNumDofs(); ++d) y[vj + d] += dv[6 + d];
    }
    for (int i = 0; i < m; ++i) y[pm.event_joints[size_t(rows[size_t(i)])].vi] = 0.0;
    for (size_t i = 0; i < hold.size(); ++i) {
      JointMode& jm = joint_modes_[size_t(hold[i])];
      jm.mode = hold_sides[i] < 0 ? kAtLower : kAtUpper;
      jm.dir = 0;
    }
    count_constrained();
    invalidate();
  }
  if (approaching || !hold.empty()) {
    event_stats_.energy_lost -= dE;
    event_stats_.worst_gain = std::max(event_stats_.worst_gain, dE);
  }
  // 4. Which constrained joints stay: the acceleration complementarity problem.
  settle_constrained(t, y);
  for (size_t e = 0; e < joint_modes_.size(); ++e) {
    const int now = joint_modes_[e].mode;
    if (now == before[e].mode) continue;
    if (now == kStuck) ++event_stats_.sticks;
    if (now == kAtLower || now == kAtUpper) ++event_stats_.holds;
  }
  invalidate();
}

}  // namespace tvsim
