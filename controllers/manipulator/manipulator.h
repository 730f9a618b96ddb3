// Factories of the manipulator controllers (registered in controllers/manipulator/register.cc).
#pragma once

#include <memory>

#include "tvsim/controller.h"

namespace tvsim {

std::unique_ptr<Controller> make_taylor_adaptive_controller();   // "taylor_adaptive", taylor_adaptive.cc
std::unique_ptr<Controller> make_robust_switching_controller();  // "robust_switching", robust_switching.cc
std::unique_ptr<Controller> make_computed_torque_controller();   // "computed_torque", computed_torque.cc
ParamDecls taylor_adaptive_params();
ParamDecls robust_switching_params();
ParamDecls computed_torque_params();

}  // namespace tvsim
