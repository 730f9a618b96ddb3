#include "controllers/builtin.h"

namespace tvsim {

void register_attitude_controllers(ControllerRegistry& r) { (void)r; }

}  // namespace tvsim
