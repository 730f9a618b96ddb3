#include "controllers/builtin.h"

namespace tvsim {

void register_basic_controllers(ControllerRegistry& r) { (void)r; }

}  // namespace tvsim
