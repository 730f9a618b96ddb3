#include "tvsim/params.h"

#include <charconv>
#include <cmath>
#include <system_error>

namespace tvsim {

namespace {
// Shortest text that reads back to the same double.
std::string num(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}
}  // namespace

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

SourceLoc ParamMap::loc_of(const std::string& name) const {
  auto it = values_.find(name);
  return it == values_.end() ? loc_ : it->second.loc;
}

const ParamValue* ParamMap::find(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) return nullptr;
  read_[name] = true;
  return &it->second;
}

void ParamMap::fail(const std::string& name, const std::string& what) const {
  throw InputError(loc_of(name), element_, "parameter '" + name + "': " + what);
}

double ParamMap::number(const std::string& name) const {
  const ParamValue* v = find(name);
  if (!v) fail(name, "missing; expected a number");
  auto d = parse_number(v->raw);
  if (!d) fail(name, "expected a finite number, got '" + v->raw + "'");
  return *d;
}

long ParamMap::integer(const std::string& name) const {
  double d = number(name);
  if (d != std::floor(d) || std::fabs(d) > 9.0e15)
    fail(name, "expected an integer, got '" + values_.at(name).raw + "'");
  return static_cast<long>(d);
}

bool ParamMap::boolean(const std::string& name) const {
  const ParamValue* v = find(name);
  if (!v) fail(name, "missing; expected true or false");
  if (v->raw == "true" || v->raw == "1" || v->raw == "yes" || v->raw == "on") return true;
  if (v->raw == "false" || v->raw == "0" || v->raw == "no" || v->raw == "off") return false;
  fail(name, "expected true or false, got '" + v->raw + "'");
}

std::string ParamMap::string(const std::string& name) const {
  const ParamValue* v = find(name);
  if (!v) fail(name, "missing; expected a string");
  return v->raw;
}

Eigen::VectorXd ParamMap::vector(const std::string& name, int expected_size) const {
  const ParamValue* v = find(name);
  if (!v) fail(name, expected_size > 0 ? "missing; expected " + std::to_string(expected_size) + " numbers"
                                       : std::string("missing; expected numbers"));
  auto nums = parse_numbers(v->raw);
  if (!nums || nums->empty()) fail(name, "expected finite numbers, got '" + v->raw + "'");
  if (expected_size > 0 && int(nums->size()) != expected_size)
    fail(name, "expected " + std::to_string(expected_size) + " numbers, got " + std::to_string(nums->size()));
  return Eigen::Map<const Eigen::VectorXd>(nums->data(), Eigen::Index(nums->size()));
}

Eigen::Matrix3d ParamMap::mat3(const std::string& name) const {
  const ParamValue* v = find(name);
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

double ParamMap::number(const std::string& name, double fallback) const {
  return has(name) ? number(name) : fallback;
}
long ParamMap::integer(const std::string& name, long fallback) const {
  return has(name) ? integer(name) : fallback;
}
bool ParamMap::boolean(const std::string& name, bool fallback) const {
  return has(name) ? boolean(name) : fallback;
}
std::string ParamMap::string(const std::string& name, const std::string& fallback) const {
  return has(name) ? string(name) : fallback;
}
Eigen::VectorXd ParamMap::vector(const std::string& name, const Eigen::VectorXd& fallback) const {
  return has(name) ? vector(name, int(fallback.size())) : fallback;
}
Eigen::Vector3d ParamMap::vec3(const std::string& name, const Eigen::Vector3d& fallback) const {
  return has(name) ? vec3(name) : fallback;
}

double ParamMap::positive(const std::string& name) const {
  double v = number(name);
  if (!(v > 0.0)) fail(name, "expected a positive number, got " + num(v));
  return v;
}
double ParamMap::positive(const std::string& name, double fallback) const {
  return has(name) ? positive(name) : fallback;
}
double ParamMap::non_negative(const std::string& name, double fallback) const {
  if (!has(name)) return fallback;
  double v = number(name);
  if (v < 0.0) fail(name, "expected a number >= 0, got " + num(v));
  return v;
}

std::vector<std::string> ParamMap::unread() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : values_) if (!read_.count(k)) out.push_back(k);
  return out;
}

void ParamMap::reject_unread() const {
  auto u = unread();
  if (u.empty()) return;
  std::string known;
  for (const auto& [k, v] : read_) known += (known.empty() ? "" : ", ") + k;
  throw InputError(loc_of(u.front()), element_,
                   "unknown parameter '" + u.front() + "'" +
                       (known.empty() ? std::string() : " (known here: " + known + ")"));
}

}  // namespace tvsim
