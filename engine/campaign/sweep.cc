#include "engine/core/inertia.h"
#include "engine/campaign/sweep.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <fmt/format.h>

#include "tvsim/error.h"
#include "engine/core/rng.h"
#include "engine/core/sha256.h"
#include "engine/xml/document.h"
#include "engine/xml/fields.h"
#include "tvsim/params.h"

namespace fs = std::filesystem;
using XElem = tvsim::xml::Element;

namespace tvsim {

std::string format_number(double v) { return fmt::format("{}", v); }

namespace {

std::string trim(const std::string& s) {
  size_t b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  size_t e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

bool blank(const std::string& s) {
  for (char c : s)
    if (!std::isspace(static_cast<unsigned char>(c))) return false;
  return true;
}

std::vector<std::string> split_words(const std::string& text) {
  std::vector<std::string> out;
  std::string t = text;
  for (char& c : t)
    if (c == ',') c = ' ';
  std::istringstream is(t);
  std::string w;
  while (is >> w) out.push_back(w);
  return out;
}

bool valid_param_name(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.')) return false;
  return true;
}

std::string join_numbers(const std::vector<double>& v) {
  std::string out;
  for (double x : v) out += (out.empty() ? "" : " ") + format_number(x);
  return out;
}

// The attributes of one element (engine/xml's Fields), read once each; anything left
// unread is an error. Messages name the attribute first ("sd: must be >= 0").
class Elem {
 public:
  explicit Elem(const XElem* e) : e_(e), f_(*e) {}
  std::string tag() const { return e_->name(); }
  SourceLoc loc() const { return e_->loc(); }
  SourceLoc loc(const char* attr) const { return f_.loc_of(attr); }
  [[noreturn]] void fail(const char* attr, const std::string& what) const {
    throw InputError(attr ? loc(attr) : loc(), tag(), what);
  }
  bool has(const char* attr) const { return e_->attribute(attr) != nullptr; }
  std::optional<std::string> get(const char* attr) {
    auto v = f_.get(attr);
    if (!v) return std::nullopt;
    return v->text;
  }
  std::string need(const char* attr) {
    auto v = get(attr);
    if (!v) fail(nullptr, fmt::format("missing attribute '{}'", attr));
    return *v;
  }
  std::vector<double> numbers(const char* attr, int count = -1) {
    std::string t = need(attr);
    auto v = parse_numbers(t);
    if (!v || v->empty()) fail(attr, fmt::format("{}: expected finite numbers, got '{}'", attr, t));
    if (count >= 0 && int(v->size()) != count)
      fail(attr, fmt::format("{}: expected {} numbers, got {}", attr, count, v->size()));
    return *v;
  }
  double number(const char* attr) {
    std::string t = need(attr);
    auto v = parse_number(t);
    if (!v) fail(attr, fmt::format("{}: expected a finite number, got '{}'", attr, t));
    return *v;
  }
  std::uint64_t uint(const char* attr) {
    std::string t = need(attr);
    auto v = parse_unsigned(t);
    if (!v)
      fail(attr, fmt::format("{}: expected a non-negative whole number, got '{}'", attr, t));
    return *v;
  }
  void done() const {
    f_.finish();
    for (const auto& n : e_->content()) {
      if (n.element)
        throw InputError(n.element->loc(), n.element->name(), fmt::format("<{}> takes no child elements", tag()));
      if (!blank(n.text) && tag() != "description") throw InputError({e_->file(), n.line}, tag(), "unexpected text");
    }
  }

 private:
  const XElem* e_;
  tvsim::xml::Fields f_;
};

bool is_positive_inertia(const Mat3& I) { return check_inertia(I).ok; }  // engine/core/inertia.h

class Parser {
 public:
  Parser(const std::string& file) : file_(file) {}

  SweepSpec parse(const std::string& xml) {
    SweepSpec s;
    s.file = file_;
    s.text_hash = sha256_hex(xml);
    const tvsim::xml::Document doc = tvsim::xml::Document::parse(xml, file_);
    const XElem* root = &doc.root();
    if (root->name() != "sweep")
      throw InputError(root->loc(), root->name(), "the root element of a sweep file must be <sweep>");

    Elem r(root);
    s.name = r.get("name").value_or(fs::path(file_).stem().string());
    if (s.name.empty()) r.fail("name", "name: must not be empty");
    std::string scene = r.need("scene");
    if (trim(scene).empty()) r.fail("scene", "scene: expected the path of the base scene");
    fs::path sp(scene);
    s.scene = sp.is_absolute() ? sp.lexically_normal().string()
                               : (fs::path(file_).parent_path() / sp).lexically_normal().string();
    s.scene_loc = r.loc("scene");
    if (r.has("seed")) s.seed = r.uint("seed");
    (void)r.get("seed");
    if (r.has("timeout")) {
      s.timeout = r.number("timeout");
      s.timeout_loc = r.loc("timeout");
      if (!(s.timeout > 0 && s.timeout <= kMaxCaseTimeout))
        r.fail("timeout", fmt::format("timeout: expected seconds in (0, {:g}], got {}", kMaxCaseTimeout, s.timeout));
    }
    // Attributes only; children are checked below.
    for (const auto& a : root->attributes())
      if (a.name != "name" && a.name != "scene" && a.name != "seed" && a.name != "timeout")
        throw InputError(root->loc_of(a), "sweep", fmt::format("unknown attribute '{}'", a.name));

    bool have_seeds = false, have_description = false;
    for (const auto& n : root->content()) {
      if (!n.element && !blank(n.text))
        throw InputError({file_, n.line}, "sweep", "unexpected text; wrap notes in <description>");
      const XElem* c = n.element;
      if (!c) continue;
      Elem e(c);
      const std::string tag = e.tag();
      if (tag == "description") {
        if (have_description) e.fail(nullptr, "at most one <description>");
        have_description = true;
        e.done();
      } else if (tag == "set") {
        std::string p = param(e);
        std::string v = e.need("value");
        s.sets.emplace_back(p, v);
        s.set_locs.push_back(e.loc());
        e.done();
      } else if (tag == "grid") {
        s.grids.push_back(grid(e));
      } else if (tag == "uniform" || tag == "loguniform" || tag == "normal") {
        s.dispersions.push_back(scalar_dispersion(e));
      } else if (tag == "inertia") {
        s.dispersions.push_back(inertia_dispersion(e));
      } else if (tag == "seeds") {
        if (have_seeds) e.fail(nullptr, "at most one <seeds>");
        have_seeds = true;
        s.seeds = seeds(e);
        s.seeds_loc = e.loc();
      } else if (tag == "case") {
        s.cases.push_back(explicit_case(c, long(s.cases.size())));
        if (long(s.cases.size()) > kMaxSweepCases)
          e.fail(nullptr, fmt::format("the sweep has more than {} cases", kMaxSweepCases));
        if (s.cases.size() == 1) first_case_ = e.loc();
        (void)e.get("seed");
      } else if (tag == "metrics") {
        std::string t = e.need("names");
        auto w = split_words(t);
        if (w.empty()) e.fail("names", "names: expected metric names or patterns (e.g. 'ctl.e1_rms ctl.*')");
        if (s.metrics.empty()) s.metrics_loc = e.loc();
        for (auto& x : w) s.metrics.push_back(x);
        e.done();
      } else {
        e.fail(nullptr,
               "unknown element; expected <description>, <set>, <grid>, <uniform>, <normal>, <loguniform>, "
               "<inertia>, <seeds>, <case> or <metrics>");
      }
    }
    if (!s.cases.empty()) {
      // An explicit list of cases stands alone: grids, dispersions and seeds would multiply it.
      if (!s.grids.empty() || !s.dispersions.empty() || have_seeds)
        throw InputError(first_case_, "case",
                         "<case> lists the cases one by one; it cannot be combined with <grid>, <uniform>, "
                         "<normal>, <loguniform>, <inertia> or <seeds>");
      for (const auto& c : s.cases)
        for (const auto& [k, v] : c.params)
          if (used_.count(k))
            throw InputError(first_case_, "case", fmt::format("parameter '{}' is already set by a <set> of the sweep", k));
      return s;
    }
    // Counting the cases validates the product against kMaxSweepCases.
    long n = 1;
    for (const auto& g : s.grids) {
      if (n > kMaxSweepCases / long(g.values.size()))
        throw InputError(g.loc, "grid", fmt::format("the sweep has more than {} cases", kMaxSweepCases));
      n *= long(g.values.size());
    }
    long ns = s.seeds.empty() ? 1 : long(s.seeds.size());
    if (n > kMaxSweepCases / ns)
      throw InputError(s.seeds_loc, "seeds", fmt::format("the sweep has more than {} cases", kMaxSweepCases));
    return s;
  }

  // One element of the kinds a sweep reads, for other readers (studies).
  Dispersion dispersion(const XElem* c) {
    Elem e(c);
    const std::string tag = e.tag();
    if (tag == "uniform" || tag == "loguniform" || tag == "normal") return scalar_dispersion(e);
    if (tag == "inertia") return inertia_dispersion(e);
    e.fail(nullptr, "expected <uniform>, <normal>, <loguniform> or <inertia>");
  }

  std::vector<std::uint64_t> seeds(const XElem* c) {
    Elem e(c);
    return seeds(e);
  }

 private:
  std::string param(Elem& e) {
    std::string p = e.need("param");
    if (!valid_param_name(p))
      e.fail("param", fmt::format("param: '{}' is not a parameter name (letters, digits, '_', '.')", p));
    if (!used_.insert(p).second) e.fail("param", fmt::format("parameter '{}' is already set or swept", p));
    return p;
  }

  SweepGrid grid(Elem& e) {
    SweepGrid g;
    g.loc = e.loc();
    g.param = param(e);
    if (e.has("values")) {
      if (e.has("from") || e.has("to") || e.has("count") || e.has("scale"))
        e.fail("values", "give either values=\"...\" or from/to/count, not both");
      std::string t = *e.get("values");
      if (t.find(';') != std::string::npos) {
        // Vector values: "0 0 1; 0 1 0"
        std::string item;
        std::istringstream is(t);
        while (std::getline(is, item, ';')) {
          item = trim(item);
          if (item.empty()) e.fail("values", "values: an empty item between ';'");
          g.values.push_back(item);
        }
      } else {
        g.values = split_words(t);
      }
      if (g.values.empty()) e.fail("values", "values: expected at least one value");
    } else {
      double from = e.number("from"), to = e.number("to");
      std::uint64_t count = e.uint("count");
      if (count < 1 || count > 1000000) e.fail("count", "count: expected 1 to 1000000");
      std::string scale = e.get("scale").value_or("linear");
      if (scale != "linear" && scale != "log") e.fail("scale", fmt::format("scale: expected linear or log, got '{}'", scale));
      bool lg = scale == "log";
      if (lg && !(from > 0 && to > 0)) e.fail("from", "a log grid needs from > 0 and to > 0");
      for (std::uint64_t k = 0; k < count; ++k) {
        double f = count == 1 ? 0.0 : double(k) / double(count - 1);
        double v = lg ? std::exp(std::log(from) + f * (std::log(to) - std::log(from))) : from + f * (to - from);
        if (k == count - 1) v = to;  // exact end point
        if (k == 0) v = from;
        g.values.push_back(format_number(v));
      }
    }
    e.done();
    return g;
  }

  Dispersion scalar_dispersion(Elem& e) {
    Dispersion d;
    d.loc = e.loc();
    const std::string tag = e.tag();
    d.param = param(e);
    if (tag == "normal") {
      d.kind = DispersionKind::Normal;
      d.a = e.numbers("mean");
      d.b = e.numbers("sd", int(d.a.size()));
      for (double x : d.b)
        if (x < 0) e.fail("sd", "sd: must be >= 0");
      if (e.has("low") != e.has("high")) e.fail(nullptr, "truncation needs both low and high");
      if (e.has("low")) {
        d.lo = e.numbers("low", int(d.a.size()));
        d.hi = e.numbers("high", int(d.a.size()));
        for (size_t k = 0; k < d.a.size(); ++k)
          if (!(d.lo[k] <= d.a[k] && d.a[k] <= d.hi[k])) e.fail("low", "the mean must lie in [low, high]");
      }
    } else {
      d.kind = tag == "uniform" ? DispersionKind::Uniform : DispersionKind::LogUniform;
      d.a = e.numbers("low");
      d.b = e.numbers("high", int(d.a.size()));
      for (size_t k = 0; k < d.a.size(); ++k) {
        if (!(d.a[k] <= d.b[k])) e.fail("high", "high: must be >= low");
        if (d.kind == DispersionKind::LogUniform && !(d.a[k] > 0)) e.fail("low", "low: must be > 0 for <loguniform>");
        if (!std::isfinite(d.b[k] - d.a[k])) e.fail("high", "high - low overflows");
      }
    }
    e.done();
    return d;
  }

  Dispersion inertia_dispersion(Elem& e) {
    Dispersion d;
    d.kind = DispersionKind::Inertia;
    d.loc = e.loc();
    d.param = param(e);
    if (e.has("diag") == e.has("inertia")) e.fail(nullptr, "give exactly one of diag=\"ixx iyy izz\" or inertia=\"...\"");
    Mat3 I = Mat3::Zero();
    const char* which = e.has("diag") ? "diag" : "inertia";
    if (e.has("diag")) {
      auto v = e.numbers("diag", 3);
      I.diagonal() << v[0], v[1], v[2];
    } else {
      auto v = e.numbers("inertia");
      if (v.size() == 6) {
        I << v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], v[5];
      } else if (v.size() == 9) {
        for (int k = 0; k < 9; ++k) I(k / 3, k % 3) = v[size_t(k)];
      } else {
        e.fail("inertia", fmt::format("inertia: expected 6 numbers (xx xy xz yy yz zz) or 9, got {}", v.size()));
      }
    }
    if (!is_positive_inertia(I))
      e.fail(which, "the nominal tensor must be symmetric, positive definite and satisfy the triangle inequality");
    d.inertia = I;
    d.moment_sd = e.has("moment_sd") ? e.number("moment_sd") : 0.0;
    d.angle_sd = e.has("angle_sd") ? e.number("angle_sd") : 0.0;
    (void)e.get("moment_sd");
    (void)e.get("angle_sd");
    if (!(d.moment_sd >= 0 && d.moment_sd <= 0.3)) e.fail("moment_sd", "moment_sd: expected a relative spread in [0, 0.3]");
    if (!(d.angle_sd >= 0 && d.angle_sd <= 10)) e.fail("angle_sd", "angle_sd: expected an angle spread in [0, 10] rad");
    e.done();
    return d;
  }

  std::vector<std::uint64_t> seeds(Elem& e) {
    std::vector<std::uint64_t> out;
    if (e.has("values") == e.has("count")) e.fail(nullptr, "give exactly one of count=\"N\" or values=\"...\"");
    if (e.has("values")) {
      if (e.has("first")) e.fail("first", "first goes with count, not with values");
      std::string t = *e.get("values");
      std::set<std::uint64_t> seen;
      for (const auto& w : split_words(t)) {
        auto v = parse_unsigned(w);
        if (!v) e.fail("values", fmt::format("values: expected non-negative whole numbers, got '{}'", w));
        if (!seen.insert(*v).second) e.fail("values", fmt::format("values: seed {} is listed twice", *v));
        out.push_back(*v);
      }
      if (out.empty()) e.fail("values", "values: expected at least one seed");
    } else {
      std::uint64_t n = e.uint("count");
      std::uint64_t first = e.has("first") ? e.uint("first") : 1;
      (void)e.get("first");
      if (n < 1 || n > 1000000) e.fail("count", "count: expected 1 to 1000000");
      if (first > std::uint64_t(-1) - n) e.fail("first", "first + count overflows");
      for (std::uint64_t k = 0; k < n; ++k) out.push_back(first + k);
    }
    e.done();
    return out;
  }

  // <case seed="N"> <set param="p" value="v"/> ... </case>: one case, its own parameters
  // (each at most once) and optionally its scene seed.
  SweepCase explicit_case(const XElem* c, long index) {
    SweepCase out;
    out.index = index;
    for (const auto& a : c->attributes())
      if (a.name != "seed") throw InputError(c->loc_of(a), "case", fmt::format("unknown attribute '{}'", a.name));
    if (const auto* a = c->attribute("seed")) {
      auto v = parse_unsigned(a->value);
      if (!v)
        throw InputError(c->loc_of(*a), "case",
                         fmt::format("seed: expected a non-negative whole number, got '{}'", a->value));
      out.seed = *v;
    }
    std::set<std::string> seen;
    for (const auto& n : c->content()) {
      if (!n.element) {
        if (!blank(n.text)) throw InputError({file_, n.line}, "case", "unexpected text");
        continue;
      }
      Elem e(n.element);
      if (e.tag() != "set") e.fail(nullptr, "unknown element in <case>; expected <set param value/>");
      std::string p = e.need("param");
      if (!valid_param_name(p))
        e.fail("param", fmt::format("param: '{}' is not a parameter name (letters, digits, '_', '.')", p));
      if (!seen.insert(p).second) e.fail("param", fmt::format("parameter '{}' is set twice in this <case>", p));
      out.params.emplace_back(p, e.need("value"));
      e.done();
    }
    return out;
  }

  std::string file_;
  std::set<std::string> used_;
  SourceLoc first_case_;
};

// The stream of one parameter of one case.
std::uint64_t param_stream(std::uint64_t seed, long i, const std::string& param) {
  return stream_seed(stream_seed(seed, "case:" + std::to_string(i)), "param:" + param);
}

std::string draw(const SweepSpec& s, const Dispersion& d, long i) {
  const std::uint64_t stream = param_stream(s.seed, i, d.param);
  if (d.kind == DispersionKind::Inertia) {
    Mat3 I = draw_inertia(d.inertia, d.moment_sd, d.angle_sd, stream);
    return join_numbers({I(0, 0), I(0, 1), I(0, 2), I(1, 1), I(1, 2), I(2, 2)});
  }
  Rng rng(stream);
  std::vector<double> v(d.a.size());
  for (size_t k = 0; k < d.a.size(); ++k) {
    switch (d.kind) {
      case DispersionKind::Uniform: v[k] = rng.uniform(d.a[k], d.b[k]); break;
      case DispersionKind::LogUniform:
        v[k] = std::exp(rng.uniform(std::log(d.a[k]), std::log(d.b[k])));
        v[k] = std::clamp(v[k], d.a[k], d.b[k]);
        break;
      case DispersionKind::Normal: {
        int tries = 0;
        do {
          v[k] = rng.normal(d.a[k], d.b[k]);
          if (++tries > 10000)
            throw InputError(d.loc, "normal", "the truncation [low, high] keeps too small a share of the distribution");
        } while (!d.lo.empty() && !(v[k] >= d.lo[k] && v[k] <= d.hi[k]));
        break;
      }
      case DispersionKind::Inertia: break;
    }
  }
  return join_numbers(v);
}

}  // namespace

Mat3 draw_inertia(const Mat3& nominal, double moment_sd, double angle_sd, std::uint64_t stream) {
  Rng rng(stream);
  Eigen::SelfAdjointEigenSolver<Mat3> es(0.5 * (nominal + nominal.transpose()));
  const Vec3 m0 = es.eigenvalues();
  const Mat3 axes = es.eigenvectors();
  Vec3 m = m0;
  for (int tries = 0;; ++tries) {
    for (int k = 0; k < 3; ++k) m[k] = m0[k] * (1.0 + moment_sd * rng.normal());
    const double tol = 1e-9 * m.cwiseAbs().sum();
    if (m.minCoeff() > 0 && m[0] + m[1] >= m[2] - tol && m[0] + m[2] >= m[1] - tol && m[1] + m[2] >= m[0] - tol)
      break;
    if (tries > 10000) {  // cannot happen for moment_sd <= 0.3 and a physical nominal tensor
      m = m0;
      break;
    }
  }
  // Random rotation of the principal axes: an angle ~ N(0, angle_sd) about a uniform axis.
  Vec3 axis(rng.normal(), rng.normal(), rng.normal());
  if (axis.norm() < 1e-12) axis = Vec3::UnitZ();
  const double angle = angle_sd * rng.normal();
  const Mat3 R = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix() * axes;
  Mat3 I = R * m.asDiagonal() * R.transpose();
  return 0.5 * (I + I.transpose());
}

Dispersion parse_dispersion_element(const xml::Element& e, const std::string& file) {
  return Parser(file).dispersion(&e);
}

std::vector<std::uint64_t> parse_seeds_element(const xml::Element& e, const std::string& file) {
  return Parser(file).seeds(&e);
}

std::string draw_dispersion(std::uint64_t seed, const Dispersion& d, long i) {
  SweepSpec s;
  s.seed = seed;
  return draw(s, d, i);
}

SweepSpec parse_sweep_string(const std::string& xml, const std::string& virtual_path) {
  return Parser(virtual_path).parse(xml);
}

SweepSpec load_sweep(const std::string& path) {
  std::ifstream is(path, std::ios::binary);
  if (!is || fs::is_directory(path)) throw InputError({}, "sweep", fmt::format("cannot read sweep file '{}'", path));
  std::ostringstream ss;
  ss << is.rdbuf();
  return parse_sweep_string(ss.str(), path);
}

long case_count(const SweepSpec& s) {
  if (!s.cases.empty()) return long(s.cases.size());
  long n = s.seeds.empty() ? 1 : long(s.seeds.size());
  for (const auto& g : s.grids) n *= long(g.values.size());
  return n;
}

std::vector<std::string> parameter_columns(const SweepSpec& s) {
  std::vector<std::string> out;
  if (!s.cases.empty()) {  // every parameter a <case> sets, in order of first appearance
    std::set<std::string> seen;
    for (const auto& c : s.cases)
      for (const auto& [k, v] : c.params)
        if (seen.insert(k).second) out.push_back(k);
    return out;
  }
  for (const auto& g : s.grids) out.push_back(g.param);
  for (const auto& d : s.dispersions) out.push_back(d.param);
  return out;
}

SweepCase expand_case(const SweepSpec& s, long i) {
  const long n = case_count(s);
  if (i < 0 || i >= n) throw InputError({}, "sweep", fmt::format("case {} does not exist (the sweep has {} cases: 0 to {})", i, n, n - 1));
  if (!s.cases.empty()) {
    SweepCase c = s.cases[size_t(i)];
    c.index = i;
    return c;
  }
  SweepCase c;
  c.index = i;
  long rest = i;
  const long ns = s.seeds.empty() ? 1 : long(s.seeds.size());
  if (!s.seeds.empty()) c.seed = s.seeds[size_t(rest % ns)];
  rest /= ns;
  std::vector<std::string> gv(s.grids.size());
  for (size_t g = s.grids.size(); g-- > 0;) {
    const long m = long(s.grids[g].values.size());
    gv[g] = s.grids[g].values[size_t(rest % m)];
    rest /= m;
  }
  for (size_t g = 0; g < s.grids.size(); ++g) c.params.emplace_back(s.grids[g].param, gv[g]);
  for (const auto& d : s.dispersions) c.params.emplace_back(d.param, draw(s, d, i));
  return c;
}

}  // namespace tvsim
