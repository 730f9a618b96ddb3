// The effector kinds tvsim ships, by <element> name. Each effector's file provides a
// factory (declared in engine/physics/effectors/effectors.h); add one line here, and the
// kind's declarations to the element catalog (engine/spec/element_catalog.cc).
#include "engine/physics/effector.h"
#include "engine/physics/effectors/effectors.h"
#include "engine/physics/effectors/particles.h"
#include "engine/physics/effectors/imu.h"
#include "engine/physics/effectors/rcs.h"
#include "engine/physics/effectors/reaction_wheels.h"

namespace tvsim {

const std::map<std::string, EffectorFactory>& effector_registry() {
  static const std::map<std::string, EffectorFactory> kinds = {
      {"tank", make_fuel_tank},
      {"thruster", make_thruster},
      {"thruster_couples", make_thruster_couples},
      {"torque_actuator", make_torque_actuator},
      {"pump", make_pump},
      {"reaction_wheels", make_reaction_wheels},
      {"imu", make_imu},
      {"rcs", make_rcs},
      // type="encoder" is a joint encoder (encoder.cc); the other types are base sensors.
      {"sensor",
       [](const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant) {
         return el.params.string("type") == "encoder" ? make_joint_encoder(el, spec, plant)
                                                          : make_sensor(el, spec, plant);
       }},
      // Arms (seed 001): prescribed_motion.cc, joint_dynamics.cc, outflow.cc, particles.cc.
      {"prescribed_motion", make_prescribed_motion},
      {"joint_dynamics", make_joint_dynamics},
      {"outflow", make_outflow},
  };
  return kinds;
}

const std::map<std::string, ContactEffectorFactory>& contact_effector_registry() {
  static const std::map<std::string, ContactEffectorFactory> kinds = {
      {"particles", make_particles},  // particles.cc: rigid spheres in the arm's dynamics world
  };
  return kinds;
}

}  // namespace tvsim
