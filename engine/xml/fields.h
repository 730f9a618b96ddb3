// Reading one element's attributes: each is asked for by name (so any other is reported as
// unknown), optionally passed through a substitution (the scene's ${name} parameters), and
// converted with the one number parser of tvsim/params.h. Errors read
//   file:line: error: <element>: attribute 'name': what was expected (from 'raw')
// at the attribute's own line.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <unordered_set>
#include <vector>

#include "engine/xml/document.h"
#include "tvsim/source.h"

namespace tvsim::xml {

// An attribute's value after substitution, with where it was written.
struct Value {
  std::string attr;  // attribute name
  std::string text;  // after substitution
  std::string raw;   // as written
  SourceLoc loc;
};

class Fields {
 public:
  // Maps a raw value to its text (e.g. expanding ${name}); may throw InputError.
  using Substitute = std::function<std::string(const std::string& raw, const SourceLoc& loc, const std::string& tag,
                                               const std::string& attr)>;
  explicit Fields(const Element& e, const Substitute* subst = nullptr) : e_(e), subst_(subst) {}

  // A value given outside the file (the command line's --set physics.dt=5e-4): it replaces
  // the attribute of that name, or stands for it when the element does not write it; no
  // text means "as if absent". Messages name `origin` ("--set physics.dt=abc") and the
  // attribute's line (the element's when it does not write it).
  struct Override {
    std::optional<std::string> text;
    std::string origin;
  };
  using Overrides = std::map<std::string, Override>;
  void set_overrides(const Overrides* o) { overrides_ = o; }
  // Whether the element's reader asked for an attribute of this name (a name it knows).
  bool asked(const std::string& name) const { return known_.count(name) > 0; }
  // The names asked for so far, in order.
  const std::vector<std::string>& asked_names() const { return known_order_; }

  const Element& element() const { return e_; }
  const std::string& tag() const { return e_.name(); }
  SourceLoc loc() const { return e_.loc(); }

  [[noreturn]] void fail(const std::string& what) const;                  // at the element
  [[noreturn]] void fail(const Value& v, const std::string& what) const;  // "attribute 'x': what (from 'raw')"
  // At the attribute's line (the element's when absent), the text as given.
  [[noreturn]] void fail_at(const std::string& attr, const std::string& what) const;
  SourceLoc loc_of(const std::string& attr) const;

  bool has(const std::string& name);  // marks the name as known
  std::optional<Value> get(const std::string& name);
  Value req(const std::string& name);  // "missing attribute 'name'"
  void forbid(const std::string& name, const std::string& why);
  std::string str(const std::string& name, const std::string& fallback);

  // Typed values (strict: finite decimal numbers only; see tvsim/params.h).
  double number(const Value& v) const;
  double number(const std::string& name, double fallback);
  double number_req(const std::string& name) { return number(req(name)); }
  double positive(const std::string& name, double fallback);
  double non_negative(const std::string& name, double fallback);
  long integer(const Value& v) const;
  long positive_integer(const std::string& name, long fallback);
  std::uint64_t unsigned_integer(const Value& v) const;  // digits only, fits in 64 bits
  std::vector<double> numbers(const Value& v, int count) const;  // count < 0: any number >= 1
  bool boolean(const std::string& name, bool fallback);
  // Index of the value among options; fallback when absent (-1 = required).
  int choice(const std::string& name, const std::vector<std::string>& options, int fallback);

  // Every attribute not asked for so far (parameters of controllers etc.), in order.
  std::vector<Value> rest();
  // Throws on the first attribute nobody asked for.
  void finish() const;

 private:
  const Element& e_;
  const Substitute* subst_;
  const Overrides* overrides_ = nullptr;
  const Override* override_of(const std::string& name) const;
  std::vector<std::string> known_order_;
  std::unordered_set<std::string> known_;
};

std::string join(const std::vector<std::string>& v, const char* sep = ", ");

}  // namespace tvsim::xml
