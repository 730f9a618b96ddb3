// The effector kinds tvsim ships, by <element> name. Each effector's file provides a
// factory (declared in engine/physics/effectors/effectors.h); add one line here.
#include "engine/physics/effector.h"
#include "engine/physics/effectors/effectors.h"

namespace tvsim {

const std::map<std::string, EffectorFactory>& effector_registry() {
  static const std::map<std::string, EffectorFactory> kinds = {
      // {"tank", make_fuel_tank},
  };
  return kinds;
}

}  // namespace tvsim
