// The version of the Bullet library tvsim runs on ("3.24"), for manifests.
#pragma once

#include <string>

namespace tvsim {

std::string bullet_version();

}  // namespace tvsim
