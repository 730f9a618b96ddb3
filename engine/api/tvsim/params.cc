#include "tvsim/params.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <system_error>

namespace tvsim {

std::string number_to_string(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

namespace {
bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }
}  // namespace

std::optional<double> parse_number(std::string_view text) {
  size_t b = 0, e = text.size();
  while (b < e && is_space(text[b])) ++b;
  while (e > b && is_space(text[e - 1])) --e;
  std::string_view s = text.substr(b, e - b);
  // [+-] digits [. digits] [(e|E) [+-] digits], at least one mantissa digit; nothing else
  // (no hex, inf, nan, thousands separators or locale forms).
  size_t i = 0;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
  const size_t mantissa = i;
  size_t digits = 0;
  while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i, ++digits;
  if (i < s.size() && s[i] == '.') {
    ++i;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i, ++digits;
  }
  if (digits == 0) return std::nullopt;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    size_t exp_digits = 0;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i, ++exp_digits;
    if (exp_digits == 0) return std::nullopt;
  }
  if (i != s.size()) return std::nullopt;
  // from_chars takes no '+' and is independent of the locale.
  const char* first = s.data() + (s[0] == '+' ? 1 : 0);
  (void)mantissa;
  double v = 0.0;
  auto r = std::from_chars(first, s.data() + s.size(), v, std::chars_format::general);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<std::vector<double>> parse_numbers(std::string_view text) {
  std::vector<double> out;
  bool comma = false;  // a comma since the last number
  size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (is_space(c)) {
      ++i;
    } else if (c == ',') {
      if (comma || out.empty()) return std::nullopt;  // ",," or a leading comma
      comma = true;
      ++i;
    } else {
      size_t j = i;
      while (j < text.size() && !is_space(text[j]) && text[j] != ',') ++j;
      auto v = parse_number(text.substr(i, j - i));
      if (!v) return std::nullopt;
      out.push_back(*v);
      comma = false;
      i = j;
    }
  }
  if (comma) return std::nullopt;  // a trailing comma
  return out;
}

std::optional<std::uint64_t> parse_unsigned(std::string_view text) {
  size_t b = 0, e = text.size();
  while (b < e && is_space(text[b])) ++b;
  while (e > b && is_space(text[e - 1])) --e;
  if (b == e) return std::nullopt;
  for (size_t i = b; i < e; ++i)
    if (text[i] < '0' || text[i] > '9') return std::nullopt;
  std::uint64_t v = 0;
  auto r = std::from_chars(text.data() + b, text.data() + e, v);
  if (r.ec != std::errc() || r.ptr != text.data() + e) return std::nullopt;
  return v;
}

// ---------------------------------------------------------------- declarations

const char* to_string(ParamType type) {
  switch (type) {
    case ParamType::Number: return "number";
    case ParamType::Integer: return "integer";
    case ParamType::Boolean: return "boolean";
    case ParamType::String: return "string";
    case ParamType::Numbers: return "numbers";
    case ParamType::Choice: return "choice";
  }
  return "?";
}

bool ParamDecl::matches(std::string_view given) const {
  size_t i = 0, j = 0;
  while (i < name.size()) {
    if (name[i] == '<') {
      size_t close = name.find('>', i);
      if (close == std::string::npos) return false;
      size_t start = j;
      while (j < given.size() && std::isdigit(static_cast<unsigned char>(given[j]))) ++j;
      if (j == start) return false;
      i = close + 1;
    } else {
      if (j >= given.size() || given[j] != name[i]) return false;
      ++i, ++j;
    }
  }
  return j == given.size();
}

ParamDecls& ParamDecls::add(ParamDecl d) {
  decls_.push_back(std::move(d));
  return *this;
}

ParamDecls& ParamDecls::required(std::string name, ParamType type, std::string unit, std::string doc) {
  ParamDecl d;
  d.name = std::move(name), d.type = type, d.unit = std::move(unit), d.doc = std::move(doc), d.required = true;
  return add(std::move(d));
}

ParamDecls& ParamDecls::optional(std::string name, ParamType type, std::string unit, std::string default_value,
                                 std::string doc) {
  ParamDecl d;
  d.name = std::move(name), d.type = type, d.unit = std::move(unit), d.default_value = std::move(default_value);
  d.doc = std::move(doc);
  return add(std::move(d));
}

ParamDecls& ParamDecls::choice(std::string name, std::vector<std::string> choices, std::string default_value,
                               std::string doc) {
  ParamDecl d;
  d.name = std::move(name), d.type = ParamType::Choice, d.choices = std::move(choices);
  d.required = default_value.empty();
  d.default_value = std::move(default_value), d.doc = std::move(doc);
  return add(std::move(d));
}

ParamDecls& ParamDecls::count(int n) {
  if (!decls_.empty()) decls_.back().count = n;
  return *this;
}

ParamDecls& ParamDecls::include(const ParamDecls& other) {
  for (const auto& d : other.all()) decls_.push_back(d);
  return *this;
}

const ParamDecl* ParamDecls::find(std::string_view name) const {
  for (const auto& d : decls_) if (d.name == name) return &d;
  for (const auto& d : decls_) if (d.matches(name)) return &d;
  return nullptr;
}

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool parse_bool(const std::string& raw, bool& out) {
  if (raw == "true" || raw == "1" || raw == "yes" || raw == "on") return out = true, true;
  if (raw == "false" || raw == "0" || raw == "no" || raw == "off") return out = false, true;
  return false;
}

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

// "" when `raw` is a valid value of `d`, else what was expected.
std::string check_value(const ParamDecl& d, const std::string& raw) {
  switch (d.type) {
    case ParamType::Number:
      if (!parse_number(raw)) return "expected a finite number, got '" + raw + "'";
      return {};
    case ParamType::Integer: {
      auto v = parse_number(raw);
      if (!v || *v != std::floor(*v) || std::fabs(*v) > 9.0e15) return "expected an integer, got '" + raw + "'";
      return {};
    }
    case ParamType::Boolean: {
      bool b;
      if (!parse_bool(raw, b)) return "expected true or false, got '" + raw + "'";
      return {};
    }
    case ParamType::String: return {};
    case ParamType::Numbers: {
      auto v = parse_numbers(raw);
      if (!v || v->empty()) return "expected finite numbers, got '" + raw + "'";
      if (d.count > 0 && int(v->size()) != d.count)
        return "expected " + std::to_string(d.count) + " numbers, got " + std::to_string(v->size());
      return {};
    }
    case ParamType::Choice:
      if (std::find(d.choices.begin(), d.choices.end(), raw) == d.choices.end())
        return "expected one of " + join(d.choices, ", ") + "; got '" + raw + "'";
      return {};
  }
  return {};
}

}  // namespace

// ---------------------------------------------------------------- ParamMap

void ParamMap::declare(std::shared_ptr<const ParamDecls> decls) {
  decls_ = nullptr;
  if (!decls) return;
  std::vector<std::string> known;
  for (const auto& d : decls->all()) known.push_back(d.name);
  for (const auto& [name, v] : values_) {
    const ParamDecl* d = decls->find(name);
    if (!d) {
      std::string hint;
      for (const auto& k : known)
        if (lower(k) == lower(name)) hint = " (did you mean '" + k + "'? names are case-sensitive)";
      throw InputError(v.loc, element_,
                       "unknown parameter '" + name + "'" + hint +
                           (known.empty() ? std::string("; it takes no parameters")
                                          : "; known: " + join(known, ", ")));
    }
    std::string bad = check_value(*d, v.raw);
    if (!bad.empty()) throw InputError(v.loc, element_, "parameter '" + name + "': " + bad);
  }
  for (const auto& d : decls->all())
    if (d.required && d.name.find('<') == std::string::npos && !values_.count(d.name))
      throw InputError(loc_, element_, "parameter '" + d.name + "' missing: " + d.doc);
  decls_ = std::move(decls);
}

SourceLoc ParamMap::loc_of(const std::string& name) const {
  auto it = values_.find(name);
  return it == values_.end() ? loc_ : it->second.loc;
}

std::string ParamMap::where() const {
  return (loc_.known() ? loc_.file + ":" + std::to_string(loc_.line) + ": " : std::string()) + "<" + element_ + ">";
}

const ParamDecl* ParamMap::ask(const std::string& name) const {
  asked_.insert(name);
  if (!decls_) return nullptr;
  const ParamDecl* d = decls_->find(name);
  if (!d)
    throw ParamDeclarationError(where() + ": the code reads parameter '" + name +
                                "', which its declarations do not list");
  return d;
}

bool ParamMap::has(const std::string& name) const {
  ask(name);
  return values_.count(name) != 0;
}

const ParamValue* ParamMap::find(const std::string& name) const {
  ask(name);
  auto it = values_.find(name);
  if (it == values_.end()) return nullptr;
  read_[name] = true;
  return &it->second;
}

const ParamValue* ParamMap::value_or_default(const std::string& name, ParamValue& scratch) const {
  if (const ParamValue* v = find(name)) return v;
  if (!decls_) return nullptr;
  const ParamDecl* d = decls_->find(name);
  if (!d || !d->has_literal_default()) return nullptr;
  scratch.raw = d->default_value;
  scratch.loc = loc_;
  return &scratch;
}

void ParamMap::check_default(const std::string& name, const std::string& code_default) const {
  if (!decls_) return;
  const ParamDecl* d = decls_->find(name);
  if (!d) return;  // ask() has thrown already
  bool same = false;
  if (d->has_literal_default()) {
    if (d->type == ParamType::Number || d->type == ParamType::Integer || d->type == ParamType::Numbers) {
      auto a = parse_numbers(d->default_value), b = parse_numbers(code_default);
      same = a && b && !a->empty() && !b->empty() &&
             (*a == *b || (a->size() == 1 && std::all_of(b->begin(), b->end(), [&](double x) { return x == (*a)[0]; })));
    } else if (d->type == ParamType::Boolean) {
      bool x, y;
      same = parse_bool(d->default_value, x) && parse_bool(code_default, y) && x == y;
    } else {
      same = d->default_value == code_default;
    }
  } else {
    // "(derived)" defaults are the code's business; "" means none, which a string may read as "".
    same = !d->default_value.empty() || (d->type == ParamType::String && code_default.empty());
  }
  if (!same)
    throw ParamDeclarationError(where() + ": the code reads parameter '" + name + "' with the default '" + code_default +
                                "', its declaration says '" + d->default_value + "'");
}

void ParamMap::fail(const std::string& name, const std::string& what) const {
  throw InputError(loc_of(name), element_, "parameter '" + name + "': " + what);
}

double ParamMap::number(const std::string& name) const {
  ParamValue scratch;
  const ParamValue* v = value_or_default(name, scratch);
  if (!v) fail(name, "missing; expected a number");
  auto d = parse_number(v->raw);
  if (!d) fail(name, "expected a finite number, got '" + v->raw + "'");
  return *d;
}

long ParamMap::integer(const std::string& name) const {
  ParamValue scratch;
  const ParamValue* v = value_or_default(name, scratch);
  if (!v) fail(name, "missing; expected an integer");
  auto d = parse_number(v->raw);
  if (!d || *d != std::floor(*d) || std::fabs(*d) > 9.0e15) fail(name, "expected an integer, got '" + v->raw + "'");
  return static_cast<long>(*d);
}

bool ParamMap::boolean(const std::string& name) const {
  ParamValue scratch;
  const ParamValue* v = value_or_default(name, scratch);
  if (!v) fail(name, "missing; expected true or false");
  bool b = false;
  if (!parse_bool(v->raw, b)) fail(name, "expected true or false, got '" + v->raw + "'");
  return b;
}

std::string ParamMap::string(const std::string& name) const {
  ParamValue scratch;
  const ParamValue* v = value_or_default(name, scratch);
  if (!v) fail(name, "missing; expected a string");
  return v->raw;
}

Eigen::VectorXd ParamMap::vector(const std::string& name, int expected_size) const {
  ParamValue scratch;
  const ParamValue* v = value_or_default(name, scratch);
  if (!v) fail(name, expected_size > 0 ? "missing; expected " + std::to_string(expected_size) + " numbers"
                                       : std::string("missing; expected numbers"));
  auto nums = parse_numbers(v->raw);
  if (!nums || nums->empty()) fail(name, "expected finite numbers, got '" + v->raw + "'");
  if (expected_size > 0 && int(nums->size()) != expected_size)
    fail(name, "expected " + std::to_string(expected_size) + " numbers, got " + std::to_string(nums->size()));
  return Eigen::Map<const Eigen::VectorXd>(nums->data(), Eigen::Index(nums->size()));
}

Eigen::Matrix3d ParamMap::mat3(const std::string& name) const {
  ParamValue scratch;
  const ParamValue* v = value_or_default(name, scratch);
  if (!v) fail(name, "missing; expected 9 numbers (row-major) or 6 (xx xy xz yy yz zz)");
  auto n = parse_numbers(v->raw);
  Eigen::Matrix3d m;
  if (n && n->size() == 9) {
    m << (*n)[0], (*n)[1], (*n)[2], (*n)[3], (*n)[4], (*n)[5], (*n)[6], (*n)[7], (*n)[8];
  } else if (n && n->size() == 6) {
    m << (*n)[0], (*n)[1], (*n)[2], (*n)[1], (*n)[3], (*n)[4], (*n)[2], (*n)[4], (*n)[5];
  } else {
    fail(name, "expected 9 numbers (row-major) or 6 (xx xy xz yy yz zz), got '" + v->raw + "'");
  }
  return m;
}

namespace {
std::string numbers_text(const Eigen::VectorXd& v) {
  std::string s;
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? " " : "") + number_to_string(v[i]);
  return s;
}
}  // namespace

double ParamMap::number(const std::string& name, double fallback) const {
  ask(name);
  check_default(name, number_to_string(fallback));
  return has(name) ? number(name) : fallback;
}
long ParamMap::integer(const std::string& name, long fallback) const {
  ask(name);
  check_default(name, std::to_string(fallback));
  return has(name) ? integer(name) : fallback;
}
bool ParamMap::boolean(const std::string& name, bool fallback) const {
  ask(name);
  check_default(name, fallback ? "true" : "false");
  return has(name) ? boolean(name) : fallback;
}
std::string ParamMap::string(const std::string& name, const std::string& fallback) const {
  ask(name);
  check_default(name, fallback);
  return has(name) ? string(name) : fallback;
}
Eigen::VectorXd ParamMap::vector(const std::string& name, const Eigen::VectorXd& fallback) const {
  ask(name);
  check_default(name, numbers_text(fallback));
  return has(name) ? vector(name, int(fallback.size())) : fallback;
}
Eigen::Vector3d ParamMap::vec3(const std::string& name, const Eigen::Vector3d& fallback) const {
  ask(name);
  check_default(name, numbers_text(fallback));
  return has(name) ? vec3(name) : fallback;
}

double ParamMap::positive(const std::string& name) const {
  double v = number(name);
  if (!(v > 0.0)) fail(name, "expected a positive number, got " + number_to_string(v));
  return v;
}
double ParamMap::positive(const std::string& name, double fallback) const {
  ask(name);
  check_default(name, number_to_string(fallback));
  return has(name) ? positive(name) : fallback;
}
double ParamMap::non_negative(const std::string& name) const {
  double v = number(name);
  if (v < 0.0) fail(name, "expected a number >= 0, got " + number_to_string(v));
  return v;
}
double ParamMap::non_negative(const std::string& name, double fallback) const {
  ask(name);
  check_default(name, number_to_string(fallback));
  return has(name) ? non_negative(name) : fallback;
}

std::vector<std::string> ParamMap::unread() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : values_) if (!read_.count(k)) out.push_back(k);
  return out;
}

void ParamMap::reject_unread() const {
  auto u = unread();
  if (u.empty()) return;
  if (decls_)
    throw InputError(loc_of(u.front()), element_,
                     "parameter '" + u.front() + "' has no effect with the other settings here");
  std::string known;
  for (const auto& [k, v] : read_) known += (known.empty() ? "" : ", ") + k;
  throw InputError(loc_of(u.front()), element_,
                   "unknown parameter '" + u.front() + "'" +
                       (known.empty() ? std::string() : " (known here: " + known + ")"));
}

}  // namespace tvsim
