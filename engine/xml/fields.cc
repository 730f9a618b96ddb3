#include "engine/xml/fields.h"

#include <cmath>

#include <fmt/format.h>

#include "tvsim/error.h"
#include "tvsim/params.h"

namespace tvsim::xml {

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

namespace {
std::string note(const Value& v) { return v.raw == v.text ? std::string() : fmt::format(" (from '{}')", v.raw); }
}  // namespace

void Fields::fail(const std::string& what) const { throw InputError(loc(), tag(), what); }

void Fields::fail(const Value& v, const std::string& what) const {
  throw InputError(v.loc, tag(), fmt::format("attribute '{}': {}{}", v.attr, what, note(v)));
}

SourceLoc Fields::loc_of(const std::string& attr) const {
  const Attribute* a = e_.attribute(attr);
  return a ? e_.loc_of(*a) : loc();
}

void Fields::fail_at(const std::string& attr, const std::string& what) const {
  throw InputError(loc_of(attr), tag(), what);
}

const Fields::Override* Fields::override_of(const std::string& name) const {
  if (!overrides_) return nullptr;
  auto it = overrides_->find(name);
  return it == overrides_->end() ? nullptr : &it->second;
}

bool Fields::has(const std::string& name) {
  if (known_.insert(name).second) known_order_.push_back(name);
  if (const Override* o = override_of(name)) return o->text.has_value();
  return e_.attribute(name) != nullptr;
}

std::optional<Value> Fields::get(const std::string& name) {
  if (known_.insert(name).second) known_order_.push_back(name);
  const Attribute* a = e_.attribute(name);
  if (const Override* o = override_of(name)) {
    if (!o->text) return std::nullopt;
    Value v;
    v.attr = name;
    v.raw = o->origin;
    v.text = *o->text;
    v.loc = a ? e_.loc_of(*a) : loc();
    return v;
  }
  if (!a) return std::nullopt;
  Value v;
  v.attr = name;
  v.raw = a->value;
  v.loc = e_.loc_of(*a);
  v.text = subst_ ? (*subst_)(v.raw, v.loc, tag(), name) : v.raw;
  return v;
}

Value Fields::req(const std::string& name) {
  auto v = get(name);
  if (!v) fail(fmt::format("missing attribute '{}'", name));
  return *v;
}

void Fields::forbid(const std::string& name, const std::string& why) {
  if (auto v = get(name)) fail(*v, why);
}

std::string Fields::str(const std::string& name, const std::string& fallback) {
  auto v = get(name);
  return v ? v->text : fallback;
}

double Fields::number(const Value& v) const {
  auto d = parse_number(v.text);
  if (!d) fail(v, fmt::format("expected a finite number, got '{}'", v.text));
  return *d;
}

double Fields::number(const std::string& name, double fallback) {
  auto v = get(name);
  return v ? number(*v) : fallback;
}

double Fields::positive(const std::string& name, double fallback) {
  auto v = get(name);
  if (!v) return fallback;
  double d = number(*v);
  if (!(d > 0.0)) fail(*v, fmt::format("expected a number > 0, got {}", v->text));
  return d;
}

double Fields::non_negative(const std::string& name, double fallback) {
  auto v = get(name);
  if (!v) return fallback;
  double d = number(*v);
  if (d < 0.0) fail(*v, fmt::format("expected a number >= 0, got {}", v->text));
  return d;
}

long Fields::integer(const Value& v) const {
  double d = number(v);
  if (d != std::floor(d) || std::fabs(d) > 9.0e15) fail(v, fmt::format("expected an integer, got '{}'", v.text));
  return static_cast<long>(d);
}

long Fields::positive_integer(const std::string& name, long fallback) {
  auto v = get(name);
  if (!v) return fallback;
  long n = integer(*v);
  if (n <= 0) fail(*v, fmt::format("expected a positive integer, got '{}'", v->text));
  return n;
}

std::uint64_t Fields::unsigned_integer(const Value& v) const {
  auto n = parse_unsigned(v.text);
  if (!n) fail(v, fmt::format("expected a non-negative integer, got '{}'", v.text));
  return *n;
}

std::vector<double> Fields::numbers(const Value& v, int count) const {
  auto n = parse_numbers(v.text);
  if (!n || n->empty())
    fail(v, count > 0 ? fmt::format("expected {} finite numbers, got '{}'", count, v.text)
                      : fmt::format("expected finite numbers, got '{}'", v.text));
  if (count > 0 && int(n->size()) != count) fail(v, fmt::format("expected {} numbers, got {} ('{}')", count, n->size(), v.text));
  return *n;
}

bool Fields::boolean(const std::string& name, bool fallback) {
  auto v = get(name);
  if (!v) return fallback;
  const std::string& s = v->text;
  if (s == "true" || s == "1" || s == "yes" || s == "on") return true;
  if (s == "false" || s == "0" || s == "no" || s == "off") return false;
  fail(*v, fmt::format("expected true or false, got '{}'", s));
}

int Fields::choice(const std::string& name, const std::vector<std::string>& options, int fallback) {
  auto v = get(name);
  if (!v) {
    if (fallback < 0) fail(fmt::format("missing attribute '{}' (one of: {})", name, join(options, ", ")));
    return fallback;
  }
  for (size_t i = 0; i < options.size(); ++i)
    if (v->text == options[i]) return int(i);
  fail(*v, fmt::format("unknown value '{}' (expected one of: {})", v->text, join(options, ", ")));
}

std::vector<Value> Fields::rest() {
  std::vector<std::string> names;
  for (const auto& a : e_.attributes())
    if (!known_.count(a.name)) names.push_back(a.name);
  std::vector<Value> out;
  out.reserve(names.size());
  for (const auto& n : names) out.push_back(*get(n));
  return out;
}

void Fields::finish() const {
  for (const auto& a : e_.attributes()) {
    if (known_.count(a.name)) continue;
    throw InputError(e_.loc_of(a), tag(),
                     fmt::format("unknown attribute '{}'{}", a.name,
                                 known_order_.empty() ? std::string(" (this element takes none)")
                                                      : " (expected: " + join(known_order_) + ")"));
  }
}

}  // namespace tvsim::xml
