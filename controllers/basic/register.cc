#include "controllers/basic/basic.h"
#include "controllers/builtin.h"

namespace tvsim {

void register_basic_controllers(ControllerRegistry& r) {
  r.add("pd", make_pd_controller, pd_params());
  r.add("constant_torque", make_constant_torque_controller, constant_torque_params());
}

}  // namespace tvsim
