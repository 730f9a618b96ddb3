// Errors that carry file:line. One format everywhere:
//   file:line: error: <element>: what was expected
// A controller reports a bad parameter by ParamMap::fail() (an InputError at the
// parameter's line), from init(). RunError ends a run that has started.
#pragma once

#include <stdexcept>
#include <string>

#include "tvsim/export.h"
#include "tvsim/source.h"

namespace tvsim {

// Bad input (scene, sweep, parameters, plugin libraries). The CLI exits 2 on these.
class TVSIM_API InputError : public std::runtime_error {
 public:
  InputError(SourceLoc where, std::string element, std::string what);
  const SourceLoc& where() const { return where_; }
  const std::string& element() const { return element_; }
  const std::string& detail() const { return detail_; }

 private:
  SourceLoc where_;
  std::string element_;
  std::string detail_;
};

// A run that failed after it started (divergence, a controller's stop). The CLI exits 1.
class TVSIM_API RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// "file:line: error: element: what" (file:line omitted when unknown).
TVSIM_API std::string format_input_error(const SourceLoc& where, const std::string& element,
                               const std::string& what);

}  // namespace tvsim
