#include "controllers/builtin.h"
#include "controllers/manipulator/manipulator.h"

namespace tvsim {

void register_manipulator_controllers(ControllerRegistry& r) {
  register_manipulator_controllers(r, RegressorRegistry::with_builtin_models());
}

void register_manipulator_controllers(ControllerRegistry& r, std::shared_ptr<const RegressorRegistry> models) {
  r.add("taylor_adaptive", [models] { return make_taylor_adaptive_controller(models); }, taylor_adaptive_params());
  r.add("robust_switching", make_robust_switching_controller, robust_switching_params());
  r.add("computed_torque", make_computed_torque_controller, computed_torque_params());
}

}  // namespace tvsim
