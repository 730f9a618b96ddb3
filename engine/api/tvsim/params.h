// Typed parameters with their source line, and the declarations they are checked against.
//
// A scene gives every <controller>, <analytic> and effector element a ParamMap: the
// element's other attributes and its <param name value/> children, as text, each with the
// file and line it was written at. The code that owns the element reads them through the
// typed accessors below, so every bad value is reported as
//   file:line: error: <element>: parameter 'name': expected ...
//
// Declarations. Each built-in controller, analytic model and effector declares its
// parameters once, in code (ParamDecls: name, type, unit, default, one line of meaning).
// `tvsim describe NAME` prints them and docs/parameters.md is generated from them. A
// ParamMap that carries declarations (declare()) has been checked against them before
// its owner reads it: an unknown name, a value of the wrong type or a missing required
// parameter is an InputError at its line. And it holds the owner's code to them: asking
// for a name that is not declared, or reading with a default other than the declared one,
// throws ParamDeclarationError (a programming error, not bad input), so the
// documentation and the checks cannot drift apart. A plugin declares its controllers'
// parameters the same way (ControllerRegistry::add(type, factory, decls)); a plugin that
// does not is given its ParamMap undeclared and checks it itself (reject_unread()).
//
// When: a controller reads its parameters in Controller::init() (the ParamMap lives for
// the whole run and never changes). Values are SI (see each declaration's unit).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "tvsim/error.h"
#include "tvsim/source.h"

namespace tvsim {

// ---------------------------------------------------------------- declarations

enum class ParamType {
  Number,   // one finite number
  Integer,  // one whole number
  Boolean,  // true/false (also 1/0, yes/no, on/off)
  String,   // free text (names of sensors, models, ...)
  Numbers,  // finite numbers separated by spaces or commas (ParamDecl::count of them, or as the doc says)
  Choice,   // one of ParamDecl::choices
};
TVSIM_API const char* to_string(ParamType type);  // "number", "integer", "boolean", "string", "numbers", "choice"

struct TVSIM_API ParamDecl {
  std::string name;           // e.g. "Kp"; "<i>" in a name stands for a whole number ("khat<i>_sigma")
  ParamType type = ParamType::Number;
  std::string unit;           // SI unit ("N m/rad"), "1" for a pure number, "" where no unit applies
  std::string default_value;  // as a scene would write it ("0.5"); "(...)" describes a default the
                              // code derives (from the plant, another parameter); "" = none
  std::string doc;            // one line: what it means
  bool required = false;      // must be given (then default_value is "")
  int count = 0;              // Numbers: exactly this many; 0 = as the doc says (the code checks)
  std::vector<std::string> choices;  // Choice: the words accepted

  bool matches(std::string_view given) const;  // the name, with "<i>" matching digits
  // A default the scene could have written itself (not "" and not "(...)").
  bool has_literal_default() const { return !default_value.empty() && default_value.front() != '('; }
};

// The declarations of one controller type, analytic model or effector kind, in the order
// they are documented. Built once (e.g. a function-local static), then read-only.
class TVSIM_API ParamDecls {
 public:
  ParamDecls() = default;
  explicit ParamDecls(std::string summary) : summary_(std::move(summary)) {}

  ParamDecls& required(std::string name, ParamType type, std::string unit, std::string doc);
  ParamDecls& optional(std::string name, ParamType type, std::string unit, std::string default_value,
                       std::string doc);
  // A word from `choices`; default_value "" makes it required.
  ParamDecls& choice(std::string name, std::vector<std::string> choices, std::string default_value,
                     std::string doc);
  ParamDecls& count(int n);  // the last declaration (Numbers) takes exactly n numbers
  ParamDecls& add(ParamDecl d);
  ParamDecls& include(const ParamDecls& other);  // appends another set (shared groups of parameters)

  const std::string& summary() const { return summary_; }
  const std::vector<ParamDecl>& all() const { return decls_; }
  const ParamDecl* find(std::string_view name) const;  // the declaration that matches a given name

 private:
  std::string summary_;
  std::vector<ParamDecl> decls_;
};

// Code that reads a parameter it does not declare, or with a default other than the
// declared one. Not bad input: the declarations and the code disagree.
class TVSIM_API ParamDeclarationError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

// ---------------------------------------------------------------- values

struct ParamValue {
  std::string raw;   // text after ${...} substitution
  SourceLoc loc;     // where the value was written
};

class TVSIM_API ParamMap {
 public:
  ParamMap() = default;
  ParamMap(std::string element, SourceLoc loc) : element_(std::move(element)), loc_(std::move(loc)) {}

  void set(const std::string& name, ParamValue v) { values_[name] = std::move(v); }
  bool has(const std::string& name) const;  // given in the scene (a declared default does not count)
  const std::map<std::string, ParamValue>& values() const { return values_; }
  const std::string& element() const { return element_; }
  const SourceLoc& loc() const { return loc_; }
  // Where a parameter was written, or the owning element's line when it is absent.
  SourceLoc loc_of(const std::string& name) const;

  // Checks every value against `decls` and keeps them (InputError at the line of the
  // first unknown name, malformed value or missing required parameter; an unknown name
  // that differs from a declared one only in case is named). From then on the accessors
  // enforce the declarations (see the top of this file), and a required accessor returns
  // the declared default of an absent parameter.
  void declare(std::shared_ptr<const ParamDecls> decls);
  const ParamDecls* declarations() const { return decls_.get(); }
  // Every name the owner asked for (has() or an accessor), whether given or not.
  const std::set<std::string>& asked() const { return asked_; }

  // Required values: an absent (and, when declared, default-less) or malformed value
  // throws InputError at its line.
  double number(const std::string& name) const;
  long integer(const std::string& name) const;
  bool boolean(const std::string& name) const;
  std::string string(const std::string& name) const;
  Eigen::VectorXd vector(const std::string& name, int expected_size = -1) const;
  Eigen::Vector3d vec3(const std::string& name) const { return vector(name, 3); }
  Eigen::Matrix3d mat3(const std::string& name) const;  // 9 numbers row-major, or 6: xx xy xz yy yz zz

  // Optional values with a default (which must equal the declared one, when declared).
  double number(const std::string& name, double fallback) const;
  long integer(const std::string& name, long fallback) const;
  bool boolean(const std::string& name, bool fallback) const;
  std::string string(const std::string& name, const std::string& fallback) const;
  Eigen::VectorXd vector(const std::string& name, const Eigen::VectorXd& fallback) const;
  Eigen::Vector3d vec3(const std::string& name, const Eigen::Vector3d& fallback) const;

  // Range checks that name the line: value must be > 0, >= 0.
  double positive(const std::string& name) const;
  double positive(const std::string& name, double fallback) const;
  double non_negative(const std::string& name) const;
  double non_negative(const std::string& name, double fallback) const;

  // Marks names as read; unread() lists the given ones nobody read, so a typo in a
  // parameter name is an error rather than a silently ignored setting.
  std::vector<std::string> unread() const;
  void reject_unread() const;  // throws InputError naming the first one

  [[noreturn]] void fail(const std::string& name, const std::string& what) const;

  // For code that applies a default itself (a helper that broadcasts one number to a
  // vector): throws ParamDeclarationError when the declared default of `name` is not
  // `code_default` (as a scene would write it). The typed accessors with a fallback call it.
  void check_default(const std::string& name, const std::string& code_default) const;

 private:
  const ParamValue* find(const std::string& name) const;
  const ParamDecl* ask(const std::string& name) const;  // records the name; checks it is declared
  const ParamValue* value_or_default(const std::string& name, ParamValue& scratch) const;
  std::string where() const;
  std::string element_;
  SourceLoc loc_;
  std::map<std::string, ParamValue> values_;
  std::shared_ptr<const ParamDecls> decls_;
  mutable std::map<std::string, bool> read_;
  mutable std::set<std::string> asked_;
};

// The one number parser of scene attributes, controller and effector parameters and sweep
// files. A number is [+-]digits[.digits][e[+-]digits] (at least one digit before the
// exponent), surrounding white space allowed; no hex ("0x10"), inf, nan, or a value that
// overflows a double. Independent of the locale.
TVSIM_API std::optional<double> parse_number(std::string_view text);
// Numbers separated by white space or single commas: "1 2 3", "1,2,3", "1, 2, 3"; not
// "1,,2", a leading or a trailing comma. Empty text gives no numbers.
TVSIM_API std::optional<std::vector<double>> parse_numbers(std::string_view text);
// Digits only (no sign), fitting in 64 bits: seeds and counts.
TVSIM_API std::optional<std::uint64_t> parse_unsigned(std::string_view text);
// Shortest text that reads back to the same double ("0.1", "1e-05", "120").
TVSIM_API std::string number_to_string(double v);

}  // namespace tvsim
