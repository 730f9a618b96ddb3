// Factories of the basic controllers (registered in controllers/basic/register.cc).
#pragma once

#include <memory>

#include "tvsim/controller.h"

namespace tvsim {

std::unique_ptr<Controller> make_pd_controller();               // "pd", pd.cc
std::unique_ptr<Controller> make_constant_torque_controller();  // "constant_torque", constant_torque.cc
ParamDecls pd_params();
ParamDecls constant_torque_params();

}  // namespace tvsim
