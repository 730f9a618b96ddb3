// <particles name="water" link="l2" count="200" radius="0.008" density="1000"
//            pos="0.5 0 0" size="0.1 0.1 0.12" friction="0.3" restitution="0"/>:
// a payload of real particles: `count` Bullet rigid spheres in the same
// btMultiBodyDynamicsWorld as the arm, spawned on a lattice inside the container region of
// a link (box of inner size `size`, its bottom centre at `pos`, link axes; the container's
// walls are the link's own <collision> shapes, which the scene must provide), spilling
// under gravity and contact with Bullet's stepping (integrator "bullet"; the scene has
// collision geometry, so "auto" picks it). The payload mass is the mass of the particles
// whose centres are inside the container region; it is measured, not imposed: the arm
// feels the particles through contact only.
// A spilled particle (its centre two radii below the container region's lowest corner)
// has rolling resistance rolling_resistance [-, default 1]: Bullet's rolling and spinning
// friction of radius x that, so drops that land settle near where they land; until then
// (in the container, at its rim, in the stream leaving it) the particles roll freely.
// Sleeping (sleep="true", off by default): a particle slower than sleep_speed [m/s,
// default 0.01] and sleep_rate [rad/s, default 1] for Bullet's deactivation time (2 s)
// stops being integrated until something touches it or its island wakes; particles
// touching the moving container never sleep (their island holds the arm, which cannot).
// Channels: <body>.<name>.inside [-], .mass [kg], .asleep [-] (particles sleeping).
// Truth: "payload.mass", "<name>.inside", "<name>.asleep". Metrics:
// <name>.inside_final, <name>.spilled [kg].
#pragma once

#include <memory>

#include "engine/physics/effector.h"
#include "engine/spec/spec.h"

class btMultiBodyDynamicsWorld;

namespace tvsim {

// The particle effector needs the dynamics world (to add its rigid bodies); the Bullet
// world calls this for every <particles> element. The world must outlive the effector.
// How many rigid bodies the element adds (its count, checked to be 1 to 100000 when the
// effector is built).
long particle_count(const ElementSpec& el);

std::unique_ptr<Effector> make_particles(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant,
                                         btMultiBodyDynamicsWorld& world);

}  // namespace tvsim
