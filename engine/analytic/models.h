// Factories of the analytic models (one per model file); registry.cc lists them by name.
#pragma once

#include <memory>

#include "engine/analytic/model.h"

namespace tvsim {

}  // namespace tvsim
