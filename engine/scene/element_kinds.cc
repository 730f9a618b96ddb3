#include "engine/scene/element_kinds.h"

#include <algorithm>

namespace tvsim {

const std::vector<std::string>& element_kinds() {
  static const std::vector<std::string> kinds{
      "tank",      "slosh",  "thruster", "thruster_couples", "torque_actuator",
      "pump",      "sensor", "payload",  "outflow",          "particles",
      "container", "prescribed_motion", "joint_dynamics", "reaction_wheels", "wheel", "imu", "rcs", "jet",
  };
  return kinds;
}

bool is_element_kind(const std::string& name) {
  const auto& k = element_kinds();
  return std::find(k.begin(), k.end(), name) != k.end();
}

}  // namespace tvsim
