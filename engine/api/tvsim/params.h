// Typed parameters with their source line. Scenes, controllers, effectors and analytic
// models all read their settings through ParamMap, so every bad value is reported as
//   file:line: error: <element>: parameter 'name': expected ...
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "tvsim/error.h"
#include "tvsim/source.h"

namespace tvsim {

struct ParamValue {
  std::string raw;   // text after ${...} substitution
  SourceLoc loc;     // where the value was written
};

class ParamMap {
 public:
  ParamMap() = default;
  ParamMap(std::string element, SourceLoc loc) : element_(std::move(element)), loc_(std::move(loc)) {}

  void set(const std::string& name, ParamValue v) { values_[name] = std::move(v); }
  bool has(const std::string& name) const { return values_.count(name) != 0; }
  const std::map<std::string, ParamValue>& values() const { return values_; }
  const std::string& element() const { return element_; }
  const SourceLoc& loc() const { return loc_; }
  // Where a parameter was written, or the owning element's line when it is absent.
  SourceLoc loc_of(const std::string& name) const;

  // Required values: an absent or malformed value throws InputError at its line.
  double number(const std::string& name) const;
  long integer(const std::string& name) const;
  bool boolean(const std::string& name) const;
  std::string string(const std::string& name) const;
  Eigen::VectorXd vector(const std::string& name, int expected_size = -1) const;
  Eigen::Vector3d vec3(const std::string& name) const { return vector(name, 3); }
  Eigen::Matrix3d mat3(const std::string& name) const;  // 9 numbers row-major, or 6: xx xy xz yy yz zz

  // Optional values with a default.
  double number(const std::string& name, double fallback) const;
  long integer(const std::string& name, long fallback) const;
  bool boolean(const std::string& name, bool fallback) const;
  std::string string(const std::string& name, const std::string& fallback) const;
  Eigen::VectorXd vector(const std::string& name, const Eigen::VectorXd& fallback) const;
  Eigen::Vector3d vec3(const std::string& name, const Eigen::Vector3d& fallback) const;

  // Range checks that name the line: value must be > 0, >= 0, in [lo, hi].
  double positive(const std::string& name) const;
  double positive(const std::string& name, double fallback) const;
  double non_negative(const std::string& name, double fallback) const;

  // Marks names as read; unread() lists the ones nobody asked for, so a typo in a
  // parameter name is an error rather than a silently ignored setting.
  std::vector<std::string> unread() const;
  void reject_unread() const;  // throws InputError naming the first unknown parameter

  [[noreturn]] void fail(const std::string& name, const std::string& what) const;

 private:
  const ParamValue* find(const std::string& name) const;
  std::string element_;
  SourceLoc loc_;
  std::map<std::string, ParamValue> values_;
  mutable std::map<std::string, bool> read_;
};

// The one number parser of scene attributes, controller and effector parameters and sweep
// files. A number is [+-]digits[.digits][e[+-]digits] (at least one digit before the
// exponent), surrounding white space allowed; no hex ("0x10"), inf, nan, or a value that
// overflows a double. Independent of the locale.
std::optional<double> parse_number(std::string_view text);
// Numbers separated by white space or single commas: "1 2 3", "1,2,3", "1, 2, 3"; not
// "1,,2", a leading or a trailing comma. Empty text gives no numbers.
std::optional<std::vector<double>> parse_numbers(std::string_view text);
// Digits only (no sign), fitting in 64 bits: seeds and counts.
std::optional<std::uint64_t> parse_unsigned(std::string_view text);

}  // namespace tvsim
