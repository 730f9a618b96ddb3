#include "controllers/basic/basic.h"
#include "controllers/builtin.h"

namespace tvsim {

void register_basic_controllers(ControllerRegistry& r) {
  r.add("pd", make_pd_controller);
  r.add("constant_torque", make_constant_torque_controller);
}

}  // namespace tvsim
