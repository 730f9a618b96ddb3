// Versions that go into manifest.json.
#pragma once

#include <string>

namespace tvsim {

std::string tvsim_version();
std::string compiler_version();
std::string build_type();

}  // namespace tvsim
