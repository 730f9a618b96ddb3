// The registry of controllers that ship with tvsim.
#pragma once

#include "tvsim/controller.h"

namespace tvsim {

void register_basic_controllers(ControllerRegistry& r);        // controllers/basic
void register_attitude_controllers(ControllerRegistry& r);     // controllers/attitude
void register_manipulator_controllers(ControllerRegistry& r);  // controllers/manipulator

inline void register_builtin_controllers(ControllerRegistry& r) {
  register_basic_controllers(r);
  register_attitude_controllers(r);
  register_manipulator_controllers(r);
}

}  // namespace tvsim
