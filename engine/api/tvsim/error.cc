#include "tvsim/error.h"


namespace tvsim {

std::string format_input_error(const SourceLoc& where, const std::string& element,
                               const std::string& what) {
  std::string head = where.known() ? where.file + ":" + std::to_string(where.line) + ": " : "";
  if (element.empty()) return head + "error: " + what;
  return head + "error: <" + element + ">: " + what;
}

InputError::InputError(SourceLoc where, std::string element, std::string what)
    : std::runtime_error(format_input_error(where, element, what)),
      where_(std::move(where)),
      element_(std::move(element)),
      detail_(std::move(what)) {}

}  // namespace tvsim
