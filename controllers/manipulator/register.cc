#include "controllers/builtin.h"

namespace tvsim {

void register_manipulator_controllers(ControllerRegistry& r) { (void)r; }

}  // namespace tvsim
