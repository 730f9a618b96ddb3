// Factories of the effector kinds (one per effector file); registry.cc lists them by name.
#pragma once

#include "engine/physics/effector.h"

namespace tvsim {

}  // namespace tvsim
