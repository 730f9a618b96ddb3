// The plugin library: tvsim loads libdob_controller.so named by a scene's <plugin> and
// calls this entry point, which registers the controller type "dob" with its parameters.
#include <tvsim/controller.h>

#include "dob_controller.h"

TVSIM_PLUGIN(registry) { registry->add("dob", example::make_dob_controller, example::dob_params()); }
