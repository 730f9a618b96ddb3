// The effector, sensor and actuator elements the scene reader keeps as ElementSpec: the
// kinds of the element catalog (engine/spec/element_catalog.h), which is the one list to
// extend when a new kind is added.
#pragma once

#include <string>
#include <vector>

namespace tvsim {

// The kinds an element may have where effectors stand (top level, <multibody>, <base>,
// <link>): the catalog's kinds that are no other kind's child.
const std::vector<std::string>& element_kinds();
bool is_element_kind(const std::string& name);
// The kinds a <parent> element takes as children ("slosh" in a "tank").
const std::vector<std::string>& element_child_kinds(const std::string& parent);

}  // namespace tvsim
