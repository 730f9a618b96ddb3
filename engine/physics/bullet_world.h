// SceneSpec -> a World on Bullet's multibody dynamics. One BulletPlant per <multibody>.
//
// Stepping (PhysicsSpec::integrator):
//   rk4     tvsim's classical RK4 (fixed step dt) over Bullet's articulated-body forward
//           dynamics (BulletPlant::derivative): 4th order, 4 evaluations per step.
//   dopri5  adaptive Dormand-Prince 5(4) under rtol/atol, output every dt.
//   bullet  btMultiBodyDynamicsWorld::stepSimulation(dt, 0): semi-implicit Euler (first
//           order), with contact. Loads and friction are evaluated once at the start of the
//           step (explicit), effector states advance by explicit Euler.
//   auto    rk4, unless the scene has collision geometry, statics or particles: bullet.
// Commands that controllers left on the plants are held over the step; loads that are
// functions of time are evaluated at every stage's time.
#pragma once

#include <memory>

#include "engine/spec/spec.h"
#include "engine/core/world.h"

namespace tvsim {

class BulletPlant;

std::unique_ptr<World> make_bullet_world(const SceneSpec& spec);

// The integrator that `auto` resolves to for this scene.
Integrator resolve_integrator(const SceneSpec& spec);

}  // namespace tvsim
