#include "controllers/builtin.h"
#include "controllers/manipulator/manipulator.h"

namespace tvsim {

void register_manipulator_controllers(ControllerRegistry& r) {
  r.add("taylor_adaptive", make_taylor_adaptive_controller, taylor_adaptive_params());
  r.add("robust_switching", make_robust_switching_controller, robust_switching_params());
  r.add("computed_torque", make_computed_torque_controller, computed_torque_params());
}

}  // namespace tvsim
