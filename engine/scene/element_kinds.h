// The effector, sensor and actuator elements the scene reader keeps as ElementSpec. This is
// the one list to extend when a new kind of element is added (its builder lives in
// engine/physics and validates the parameters).
#pragma once

#include <string>
#include <vector>

namespace tvsim {

const std::vector<std::string>& element_kinds();
bool is_element_kind(const std::string& name);

}  // namespace tvsim
