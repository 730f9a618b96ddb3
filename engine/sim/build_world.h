// Builds the world a scene asks for: the Bullet world of its multibodies, or the analytic
// model named by <analytic> when plant="analytic".
#pragma once

#include <memory>

#include "engine/core/world.h"

namespace tvsim {

struct SceneSpec;

// Throws InputError with the line of the offending element.
std::unique_ptr<World> build_world(const SceneSpec& spec);

}  // namespace tvsim
