// Factories of the manipulator controllers (registered in controllers/manipulator/register.cc).
#pragma once

#include <memory>

#include "controllers/manipulator/regressor.h"
#include "tvsim/controller.h"

namespace tvsim {

// "taylor_adaptive", taylor_adaptive.cc, naming its regressor models from `models`
std::unique_ptr<Controller> make_taylor_adaptive_controller(std::shared_ptr<const RegressorRegistry> models);
std::unique_ptr<Controller> make_robust_switching_controller();  // "robust_switching", robust_switching.cc
std::unique_ptr<Controller> make_computed_torque_controller();   // "computed_torque", computed_torque.cc
ParamDecls taylor_adaptive_params();
ParamDecls robust_switching_params();
ParamDecls computed_torque_params();

// The three above, taylor_adaptive with the given regressor models (register.cc; the
// built-in register_manipulator_controllers(r) passes RegressorRegistry::with_builtin_models()).
void register_manipulator_controllers(ControllerRegistry& r, std::shared_ptr<const RegressorRegistry> models);

}  // namespace tvsim
