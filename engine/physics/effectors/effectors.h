// Factories of the effector kinds (one per effector file); registry.cc lists them by name.
// A factory sees the plant through its build face only (PlantBuild, effector.h).
#pragma once

#include <cmath>

#include "engine/physics/effector.h"
#include "engine/spec/spec.h"

namespace tvsim {

// Orientation from quat="w x y z" or rpy="r p y" parameters of an effector element (the
// identity when neither is given); the fault is reported at the parameter's line.
inline Quat read_orientation(const ParamMap& p) {
  if (p.has("quat") && p.has("rpy")) p.fail("rpy", "give quat or rpy, not both");
  if (p.has("quat")) {
    const VecX q = p.vector("quat", 4);
    if (std::fabs(q.norm() - 1.0) > 1e-3) p.fail("quat", "must be a unit quaternion (w x y z)");
    return Quat(q[0], q[1], q[2], q[3]).normalized();
  }
  if (p.has("rpy")) {
    const Vec3 r = p.vec3("rpy");
    return Quat(Eigen::AngleAxisd(r.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(r.y(), Vec3::UnitY()) *
                Eigen::AngleAxisd(r.x(), Vec3::UnitX()));
  }
  return Quat::Identity();
}


// Spacecraft (fuel_tank.cc, thruster.cc, pump.cc, sensor.cc).
std::unique_ptr<Effector> make_fuel_tank(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant);
std::unique_ptr<Effector> make_thruster(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant);
std::unique_ptr<Effector> make_thruster_couples(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant);
std::unique_ptr<Effector> make_torque_actuator(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant);
std::unique_ptr<Effector> make_pump(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant);
std::unique_ptr<Effector> make_sensor(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant);

// Arms (seed 001): prescribed_motion.cc, encoder.cc (<sensor type="encoder">),
// joint_dynamics.cc, outflow.cc. Particles (particles.cc) need the dynamics world: see
// engine/physics/effectors/particles.h.
std::unique_ptr<Effector> make_prescribed_motion(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant);
std::unique_ptr<Effector> make_joint_encoder(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant);
std::unique_ptr<Effector> make_joint_dynamics(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant);
std::unique_ptr<Effector> make_outflow(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant);

// Splits a step's fuel need [kg] over the reservoirs `tanks` (equal shares, the rest from
// the fuller ones when one holds less; each share at most what its tank holds at the start
// of the step) into share[0..n); returns the mass that could be drawn (thruster.cc).
double split_draw(const PlantView& plant, const std::vector<int>& tanks, double need, double* share);

// The scene with the links that effectors declare (each <slosh> child of a <tank> becomes
// a link "<tank>_<slosh>" of the tank's body). Called by the Bullet world before it builds
// the plants.
SceneSpec expand_slosh_links(const SceneSpec& spec);

}  // namespace tvsim
