#include "engine/physics/joint_stops.h"

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "tvsim/error.h"
#include "engine/physics/bullet_plant.h"

namespace tvsim {

namespace {

// Bullet's joint-limit rows with a restitution coefficient and speculative activation.
class JointStopConstraint final : public btMultiBodyJointLimitConstraint {
 public:
  JointStopConstraint(btMultiBody* mb, int link, double lower, double upper, double e)
      : btMultiBodyJointLimitConstraint(mb, link, lower, upper), e_(e) {
    setMaxAppliedImpulse(1e30);
  }

  void createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                            const btContactSolverInfo& info) override {
    if (m_numDofsFinalized != m_jacSizeBoth) finalizeMultiDof();
    const double q = m_bodyA->getJointPos(m_linkA), qd = m_bodyA->getJointVel(m_linkA);
    const double dt = info.m_timeStep;
    for (int row = 0; row < 2; ++row) {
      // Distance inside the stop and the separating rate (positive: moving away).
      const double gap = row == 0 ? q - m_lowerBound : m_upperBound - q;
      const double rel = row == 0 ? qd : -qd;
      if (gap + rel * dt > 0.0) continue;  // the step does not reach the stop
      double target;
      if (gap > 0.0) target = e_ > 0.0 ? -e_ * rel : -gap / dt;  // reaches it inside the step
      else target = -e_ * std::min(rel, 0.0);                     // at or beyond it: ERP adds the rest
      btMultiBodySolverConstraint& c = rows.expandNonInitializing();
      c.m_orgConstraint = this;
      c.m_orgDofIndex = row;
      c.m_multiBodyA = m_bodyA;
      c.m_multiBodyB = m_bodyB;
      const btVector3 zero(0, 0, 0);
      fillMultiBodyConstraint(c, data, jacobianA(row), jacobianB(row), zero, zero, zero, zero,
                              std::min(gap, 0.0), info, 0.0, m_maxAppliedImpulse, false, 1.0, false, target);
      const btMultibodyLink& L = m_bodyA->getLink(m_linkA);
      const double dir = row == 0 ? 1.0 : -1.0;
      const btQuaternion rot = L.m_cachedWorldTransform.getRotation();
      if (L.m_jointType == btMultibodyLink::eRevolute) {
        const btVector3 axis = dir * quatRotate(rot, L.m_axes[0].m_topVec);
        c.m_contactNormal1.setZero();
        c.m_contactNormal2.setZero();
        c.m_relpos1CrossNormal = axis;
        c.m_relpos2CrossNormal = -axis;
      } else {
        const btVector3 axis = dir * quatRotate(rot, L.m_axes[0].m_bottomVec);
        c.m_contactNormal1 = axis;
        c.m_contactNormal2 = -axis;
        c.m_relpos1CrossNormal.setZero();
        c.m_relpos2CrossNormal.setZero();
      }
    }
  }

 private:
  double e_;
};

}  // namespace

std::unique_ptr<btMultiBodyConstraint> make_joint_stop_constraint(btMultiBody* mb, int link, double lower,
                                                                   double upper, double restitution) {
  auto c = std::make_unique<JointStopConstraint>(mb, link, lower, upper, restitution);
  c->finalizeMultiDof();
  return c;
}

StopStepper::StopStepper(std::vector<StopPlant> plants, int n) : n_(n) {
  for (const StopPlant& p : plants)
    if (!p.plant->stops().empty()) plants_.push_back(p);
  y0_.resize(size_t(n)); ylo_.resize(size_t(n)); ytry_.resize(size_t(n));
}

bool StopStepper::collect_violations(const double* y) {
  watch_.clear();
  for (size_t p = 0; p < plants_.size(); ++p) {
    const auto& stops = plants_[p].plant->stops();
    const double* yp = y + plants_[p].offset;
    for (size_t k = 0; k < stops.size(); ++k) {
      if (plants_[p].plant->stop_held(int(k)) != 0) continue;
      const auto& s = stops[k];
      const double q = yp[s.qi];
      if (q < s.lower) watch_.push_back({int(p), int(k), -1});
      else if (q > s.upper) watch_.push_back({int(p), int(k), +1});
    }
  }
  return !watch_.empty();
}

double StopStepper::distance(const double* y) const {
  double g = std::numeric_limits<double>::infinity();
  for (const Watch& w : watch_) {
    const auto& s = plants_[size_t(w.plant)].plant->stops()[size_t(w.stop)];
    const double q = y[plants_[size_t(w.plant)].offset + s.qi];
    g = std::min(g, w.side < 0 ? q - s.lower : s.upper - q);
  }
  return g;
}

bool StopStepper::step(double t, double h, double* y, const Integrate& integrate) {
  bool changed = false;
  for (const StopPlant& p : plants_) changed |= p.plant->release_stops(t, y + p.offset);
  std::copy(y, y + n_, y0_.begin());
  double ts = t;
  const double te = t + h;
  integrate(ts, te - ts, y);
  for (int event = 0; collect_violations(y); ++event) {
    if (event > 1000) throw RunError("joint stops: more than 1000 impacts in one step at t = " + std::to_string(t));
    // Bracket [lo, hi] of the first crossing after ts: distance(lo) >= 0 > distance(hi).
    double lo = 0.0, hi = te - ts;
    double glo = std::max(distance(y0_.data()), 0.0), ghi = distance(y);
    std::copy(y0_.begin(), y0_.end(), ylo_.begin());
    int last = 0;
    for (int it = 0; it < 200 && hi - lo > 1e-12 * h; ++it) {
      double s = hi - ghi * (hi - lo) / (ghi - glo);
      if (!(s > lo && s < hi)) s = 0.5 * (lo + hi);
      std::copy(y0_.begin(), y0_.end(), ytry_.begin());
      integrate(ts, s, ytry_.data());
      const double g = distance(ytry_.data());
      if (g < 0.0) {
        hi = s; ghi = g;
        if (last == -1) glo *= 0.5;  // Illinois: the same end twice
        last = -1;
      } else {
        lo = s; glo = g;
        std::swap(ylo_, ytry_);
        if (last == +1) ghi *= 0.5;
        last = +1;
        if (g == 0.0) break;
      }
    }
    // The stop that is beyond at hi and nearest at lo is the one reached.
    const Watch* hit = nullptr;
    double best = std::numeric_limits<double>::infinity();
    for (const Watch& w : watch_) {
      const auto& s = plants_[size_t(w.plant)].plant->stops()[size_t(w.stop)];
      const double q = ylo_[size_t(plants_[size_t(w.plant)].offset + s.qi)];
      const double g = w.side < 0 ? q - s.lower : s.upper - q;
      if (g < best) { best = g; hit = &w; }
    }
    ts += lo;
    std::copy(ylo_.begin(), ylo_.end(), y);
    const StopPlant& P = plants_[size_t(hit->plant)];
    P.plant->stop_impact(ts, y + P.offset, hit->stop, hit->side, h);
    ++impacts_;
    changed = true;
    std::copy(y, y + n_, y0_.begin());
    if (te - ts > 0.0) integrate(ts, te - ts, y);
  }
  return changed;
}

}  // namespace tvsim
