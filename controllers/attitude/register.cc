#include "controllers/attitude/attitude_controller.h"
#include "controllers/builtin.h"

namespace tvsim {

void register_attitude_controllers(ControllerRegistry& r) {
  r.add("sac", make_sac_controller,
        attitude_params("switching adaptive attitude control (seed 000, eqs. 15, 29-30): F1 = Y ahat - (P + kappa I) s"));
  r.add("adaptive_slotine_li", make_adaptive_slotine_li_controller,
        attitude_params("constant-gain adaptive attitude control: F1 = Y ahat - P s, ahat_dot = -Gamma Y^T s"));
  r.add("pd_attitude", make_pd_attitude_controller, attitude_params("attitude PD on s: F1 = -P s"));
  r.add("computed_torque_attitude", make_computed_torque_attitude_controller,
        attitude_params("oracle: F1 = Y a1(t) - P s with the true inertia H1(t), plus H1dot w"));
}

}  // namespace tvsim
