#include "controllers/attitude/attitude_controller.h"
#include "controllers/builtin.h"

namespace tvsim {

void register_attitude_controllers(ControllerRegistry& r) {
  r.add("sac", make_sac_controller);
  r.add("adaptive_slotine_li", make_adaptive_slotine_li_controller);
  r.add("pd_attitude", make_pd_attitude_controller);
  r.add("computed_torque_attitude", make_computed_torque_attitude_controller);
}

}  // namespace tvsim
