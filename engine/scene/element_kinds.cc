#include "engine/scene/element_kinds.h"

#include <algorithm>

#include "engine/spec/element_catalog.h"

namespace tvsim {

const std::vector<std::string>& element_kinds() {
  static const std::vector<std::string> kinds = [] {
    std::vector<std::string> out;
    for (const ElementKind& k : element_catalog())
      if (k.parent.empty()) out.push_back(k.name);
    return out;
  }();
  return kinds;
}

bool is_element_kind(const std::string& name) {
  const auto& k = element_kinds();
  return std::find(k.begin(), k.end(), name) != k.end();
}

const std::vector<std::string>& element_child_kinds(const std::string& parent) {
  static const std::vector<std::string> none;
  const ElementKind* k = find_element_kind(parent);
  return k ? k->children : none;
}

}  // namespace tvsim
