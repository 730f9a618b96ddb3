// The effector kinds tvsim ships, by <element> name. Each effector's file provides a
// factory (declared in engine/physics/effectors/effectors.h); add one line here.
#include "engine/physics/effector.h"
#include "engine/physics/effectors/effectors.h"

namespace tvsim {

const std::map<std::string, EffectorFactory>& effector_registry() {
  static const std::map<std::string, EffectorFactory> kinds = {
      {"tank", make_fuel_tank},
      {"thruster", make_thruster},
      {"thruster_couples", make_thruster_couples},
      {"torque_actuator", make_torque_actuator},
      {"pump", make_pump},
      {"sensor", make_sensor},
  };
  return kinds;
}

}  // namespace tvsim
