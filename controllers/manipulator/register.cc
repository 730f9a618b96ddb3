#include "controllers/builtin.h"
#include "controllers/manipulator/manipulator.h"

namespace tvsim {

void register_manipulator_controllers(ControllerRegistry& r) {
  r.add("taylor_adaptive", make_taylor_adaptive_controller);
  r.add("robust_switching", make_robust_switching_controller);
  r.add("computed_torque", make_computed_torque_controller);
}

}  // namespace tvsim
