// Versions that go into manifest.json.
#pragma once

#include "tvsim/export.h"
#include <string>

namespace tvsim {

TVSIM_API std::string tvsim_version();
std::string compiler_version();
std::string build_type();

}  // namespace tvsim
