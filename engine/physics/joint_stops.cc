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

}  // namespace tvsim
