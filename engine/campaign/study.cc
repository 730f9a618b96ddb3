#include "engine/campaign/study.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include <fmt/format.h>

#include "engine/io/io_error.h"
#include "engine/io/json_file.h"
#include "engine/scene/load.h"
#include "engine/scene/sha256.h"
#include "engine/sim/simulation.h"
#include "engine/xml/document.h"
#include "engine/xml/escape.h"
#include "engine/xml/fields.h"
#include "tvsim/error.h"
#include "tvsim/params.h"

namespace fs = std::filesystem;
using nlohmann::json;
using XElem = tvsim::xml::Element;

namespace tvsim {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool blank(const std::string& s) {
  return std::all_of(s.begin(), s.end(), [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; });
}

std::vector<std::string> words(const std::string& text) {
  std::string t = text;
  for (char& c : t)
    if (c == ',') c = ' ';
  std::istringstream is(t);
  std::vector<std::string> out;
  for (std::string w; is >> w;) out.push_back(w);
  return out;
}

bool valid_name(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(),
                     [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.'; });
}

// Child elements only (text is an error, except in <description>).
std::vector<const XElem*> children(const XElem& e) {
  std::vector<const XElem*> out;
  for (const auto& n : e.content()) {
    if (n.element) out.push_back(n.element);
    else if (!blank(n.text) && e.name() != "description")
      throw InputError({e.file(), n.line}, e.name(), "unexpected text; wrap notes in <description>");
  }
  return out;
}

void no_children(const XElem& e) {
  for (const XElem* c : children(e))
    throw InputError(c->loc(), c->name(), fmt::format("<{}> takes no child elements", e.name()));
}

class StudyParser {
 public:
  explicit StudyParser(std::string file) : file_(std::move(file)) {}

  StudySpec parse(const std::string& text) {
    StudySpec s;
    s.file = file_;
    const xml::Document doc = xml::Document::parse(text, file_);
    const XElem& root = doc.root();
    if (root.name() != "study")
      throw InputError(root.loc(), root.name(), "the root element of a study file must be <study>");
    xml::Fields f(root);
    s.name = f.str("name", fs::path(file_).stem().string());
    if (s.name.empty()) f.fail_at("name", "must not be empty");
    const xml::Value scene = f.req("scene");
    if (blank(scene.text)) f.fail(scene, "expected the path of the base scene");
    const fs::path sp(scene.text);
    s.scene = sp.is_absolute() ? sp.lexically_normal().string()
                               : (fs::path(file_).parent_path() / sp).lexically_normal().string();
    s.scene_loc = scene.loc;
    if (auto v = f.get("seed")) s.seed = f.unsigned_integer(*v);
    f.finish();

    bool have_replicates = false, have_stats = false, have_description = false;
    for (const XElem* c : children(root)) {
      const std::string tag = c->name();
      if (tag == "description") {
        if (have_description) throw InputError(c->loc(), tag, "at most one <description>");
        have_description = true;
        xml::Fields(*c).finish();
        s.description = c->text();
      } else if (tag == "set") {
        s.sets.push_back(set(*c, global_));
        s.set_locs.push_back(c->loc());
      } else if (tag == "factor") {
        s.factors.push_back(factor(*c));
      } else if (tag == "replicates") {
        if (have_replicates) throw InputError(c->loc(), tag, "at most one <replicates>");
        have_replicates = true;
        s.replicate_seeds = parse_seeds_element(*c, file_);
      } else if (tag == "uniform" || tag == "normal" || tag == "loguniform" || tag == "inertia") {
        Dispersion d = parse_dispersion_element(*c, file_);
        claim(global_, d.param, c->loc(), tag);
        s.dispersions.push_back(std::move(d));
      } else if (tag == "controller") {
        s.controllers.push_back(controller(*c));
      } else if (tag == "metric") {
        s.metrics.push_back(metric(*c));
      } else if (tag == "statistics") {
        if (have_stats) throw InputError(c->loc(), tag, "at most one <statistics>");
        have_stats = true;
        statistics(*c, s.stats);
      } else {
        throw InputError(c->loc(), tag,
                         "unknown element; expected <description>, <set>, <factor>, <replicates>, <uniform>, "
                         "<normal>, <loguniform>, <inertia>, <controller>, <metric> or <statistics>");
      }
    }
    check(s, root, have_replicates);
    return s;
  }

 private:
  // A parameter is given a value by one source only (the study's <set>s and dispersions, a
  // factor, or the controllers, each of which may set the same parameters as the others).
  void claim(std::map<std::string, std::string>& used, const std::string& p, const SourceLoc& loc,
             const std::string& tag) {
    auto [it, fresh] = used.emplace(p, tag);
    if (!fresh)
      throw InputError(loc, tag, fmt::format("parameter '{}' is already given by a <{}> of the study", p, it->second));
  }

  std::pair<std::string, std::string> set(const XElem& e, std::map<std::string, std::string>& used) {
    xml::Fields f(e);
    const xml::Value p = f.req("param");
    if (!valid_name(p.text)) f.fail(p, "not a parameter name (letters, digits, '_', '.')");
    const std::string v = f.req("value").text;
    f.finish();
    no_children(e);
    claim(used, p.text, e.loc(), "set");
    return {p.text, v};
  }

  StudyFactor factor(const XElem& e) {
    StudyFactor fa;
    fa.loc = e.loc();
    xml::Fields f(e);
    fa.param = f.str("param", "");
    fa.name = f.str("name", fa.param);
    if (fa.name.empty()) f.fail("a factor needs a name= or a param=");
    if (!valid_name(fa.name)) f.fail_at("name", fmt::format("'{}' is not a name (letters, digits, '_', '.')", fa.name));
    for (const auto& o : factor_names_)
      if (o == fa.name) f.fail_at("name", fmt::format("a factor '{}' is already declared", fa.name));
    factor_names_.push_back(fa.name);
    if (!fa.param.empty()) {
      if (!valid_name(fa.param)) f.fail_at("param", "not a parameter name (letters, digits, '_', '.')");
      claim(global_, fa.param, e.loc(), "factor");
    }
    std::optional<xml::Value> values = f.get("values");
    f.finish();
    const auto kids = children(e);
    if (values && !kids.empty())
      throw InputError(kids.front()->loc(), "level", "give either values=\"...\" or <level> elements, not both");
    if (values) {
      if (fa.param.empty()) f.fail(*values, "values= needs param= (the scene parameter the values are given to)");
      for (const auto& w : words(values->text)) fa.levels.push_back({w, {{fa.param, w}}, values->loc});
      if (fa.levels.empty()) f.fail(*values, "expected at least one value");
    }
    std::map<std::string, std::string> level_used;  // parameters the levels set (the same set in every level)
    for (const XElem* c : kids) {
      if (c->name() != "level") throw InputError(c->loc(), c->name(), "unknown element in <factor>; expected <level>");
      xml::Fields lf(*c);
      StudyLevel lv;
      lv.loc = c->loc();
      lv.value = lf.req("value").text;
      if (blank(lv.value)) lf.fail_at("value", "must not be empty");
      lf.finish();
      if (!fa.param.empty()) lv.sets.emplace_back(fa.param, lv.value);
      std::map<std::string, std::string> mine;
      for (const XElem* sc : children(*c)) {
        if (sc->name() != "set") throw InputError(sc->loc(), sc->name(), "unknown element in <level>; expected <set>");
        auto kv = set(*sc, mine);
        if (kv.first == fa.param)
          throw InputError(sc->loc(), "set", fmt::format("the factor already sets '{}' to the level's value", kv.first));
        lv.sets.push_back(kv);
      }
      for (const auto& [k, v] : mine) {
        if (global_.count(k) && !level_used.count(k))
          throw InputError(c->loc(), "level", fmt::format("parameter '{}' is already given by a <{}> of the study", k, global_[k]));
        level_used.emplace(k, "level");
      }
      for (const auto& o : fa.levels)
        if (o.value == lv.value) throw InputError(c->loc(), "level", fmt::format("level '{}' is listed twice", lv.value));
      fa.levels.push_back(std::move(lv));
    }
    for (const auto& [k, v] : level_used) global_.emplace(k, "factor");
    if (fa.levels.empty()) throw InputError(e.loc(), "factor", "expected values=\"...\" or at least one <level>");
    return fa;
  }

  StudyController controller(const XElem& e) {
    StudyController c;
    c.loc = e.loc();
    xml::Fields f(e);
    c.name = f.req("name").text;
    if (!valid_name(c.name)) f.fail_at("name", fmt::format("'{}' is not a name (letters, digits, '_', '.')", c.name));
    const int role = f.choice("role", {"candidate", "baseline"}, 1);
    c.candidate = role == 0;
    f.finish();
    std::map<std::string, std::string> mine;
    for (const XElem* k : children(e)) {
      if (k->name() == "set") {
        c.sets.push_back(set(*k, mine));
      } else if (k->name() == "match") {
        if (c.match) throw InputError(k->loc(), "match", "at most one <match> per controller");
        c.match = match(*k);
        if (mine.count(c.match->param))
          throw InputError(k->loc(), "match", fmt::format("the controller already sets '{}'", c.match->param));
      } else {
        throw InputError(k->loc(), k->name(), "unknown element in <controller>; expected <set> or <match>");
      }
    }
    if (c.match && mine.count(c.match->param))
      throw InputError(c.match->loc, "match", fmt::format("the controller already sets '{}'", c.match->param));
    for (const auto& [k, v] : mine)
      if (global_.count(k))
        throw InputError(c.loc, "controller", fmt::format("parameter '{}' is already given by a <{}> of the study", k, global_[k]));
    controller_params_.insert(mine.begin(), mine.end());
    if (c.match) controller_params_.emplace(c.match->param, "match");
    return c;
  }

  StudyMatch match(const XElem& e) {
    StudyMatch m;
    m.loc = e.loc();
    xml::Fields f(e);
    m.param = f.req("param").text;
    if (!valid_name(m.param)) f.fail_at("param", "not a parameter name (letters, digits, '_', '.')");
    m.metric = f.req("metric").text;
    if (blank(m.metric)) f.fail_at("metric", "expected a summary metric (e.g. ctl.tau_rms)");
    m.target = f.str("to", "");
    m.low = f.number_req("low");
    m.high = f.number_req("high");
    m.tolerance = f.positive("tolerance", 0.01);
    m.max_iterations = int(f.positive_integer("max_iterations", 40));
    m.widen = f.number("widen", 4.0);
    if (auto v = f.get("max_widen")) m.max_widen = int(f.integer(*v));
    m.log_scale = f.choice("scale", {"log", "linear"}, 0) == 0;
    m.highest_root = f.choice("root", {"lowest", "highest"}, 0) == 1;
    f.finish();
    no_children(e);
    if (!(m.low < m.high)) f.fail_at("high", "expected low < high");
    if (m.log_scale && !(m.low > 0.0)) f.fail_at("low", "a log-scale search needs low > 0");
    if (!(m.tolerance < 0.5)) f.fail_at("tolerance", "expected a relative tolerance below 0.5");
    if (!(m.widen > 1.0)) f.fail_at("widen", "expected a factor > 1");
    if (m.max_widen < 0 || m.max_widen > 50) f.fail_at("max_widen", "expected 0 to 50");
    if (m.max_iterations > 200) f.fail_at("max_iterations", "expected at most 200");
    return m;
  }

  StudyMetric metric(const XElem& e) {
    StudyMetric m;
    m.loc = e.loc();
    xml::Fields f(e);
    m.name = f.req("name").text;
    if (blank(m.name) || m.name.find_first_of("*?[") != std::string::npos)
      f.fail_at("name", "expected the name of a summary metric (no patterns)");
    const int better = f.choice("better", {"lower", "higher", "none"}, 0);
    m.lower_is_better = better != 1;
    m.judged = better != 2;
    f.finish();
    no_children(e);
    return m;
  }

  void statistics(const XElem& e, PairedOptions& o) {
    xml::Fields f(e);
    o.confidence = f.number("confidence", 0.95);
    if (!(o.confidence > 0.5 && o.confidence < 1.0)) f.fail_at("confidence", "expected a level in (0.5, 1)");
    o.method = f.choice("method", {"t", "bootstrap"}, 0) == 0 ? IntervalMethod::StudentT : IntervalMethod::Bootstrap;
    o.resamples = f.positive_integer("resamples", 10000);
    if (o.resamples < 100 || o.resamples > 10'000'000) f.fail_at("resamples", "expected 100 to 10000000");
    if (auto v = f.get("seed")) o.seed = f.unsigned_integer(*v);
    f.finish();
    no_children(e);
  }

  void check(StudySpec& s, const XElem& root, bool have_replicates) {
    if (s.controllers.size() < 2) throw InputError(root.loc(), "study", "a study compares at least two <controller>s");
    int candidates = 0;
    std::set<std::string> names;
    for (const auto& c : s.controllers) {
      if (!names.insert(c.name).second) throw InputError(c.loc, "controller", fmt::format("controller '{}' is declared twice", c.name));
      candidates += c.candidate;
    }
    if (candidates != 1)
      throw InputError(root.loc(), "study", fmt::format("exactly one <controller role=\"candidate\"> is needed, found {}", candidates));
    for (auto& c : s.controllers) {
      if (!c.match) continue;
      if (c.candidate) throw InputError(c.match->loc, "match", "the candidate is the reference of a match; it is not matched itself");
      if (c.match->target.empty()) c.match->target = s.candidate().name;
      const StudyController* t = nullptr;
      for (const auto& o : s.controllers)
        if (o.name == c.match->target) t = &o;
      if (!t) throw InputError(c.match->loc, "match", fmt::format("to: no controller named '{}'", c.match->target));
      if (t->match) throw InputError(c.match->loc, "match", fmt::format("to: '{}' is itself matched", t->name));
      if (t == &c) throw InputError(c.match->loc, "match", "to: a controller cannot be matched to itself");
    }
    if (s.metrics.empty()) throw InputError(root.loc(), "study", "name the metrics to compare with <metric name=\"...\"/>");
    std::set<std::string> mn;
    for (const auto& m : s.metrics)
      if (!mn.insert(m.name).second) throw InputError(m.loc, "metric", fmt::format("metric '{}' is listed twice", m.name));
    if (!have_replicates) s.replicate_seeds = {1};
    for (const auto& [k, v] : controller_params_)
      if (global_.count(k))
        throw InputError(root.loc(), "study", fmt::format("parameter '{}' is given by a controller and by a <{}>", k, global_[k]));
    long n = 1;
    for (const auto& fa : s.factors) {
      if (n > 100000 / long(fa.levels.size())) throw InputError(fa.loc, "factor", "the study has more than 100000 levels");
      n *= long(fa.levels.size());
    }
  }

  std::string file_;
  std::map<std::string, std::string> global_;            // parameter -> the element that gives it
  std::map<std::string, std::string> controller_params_;  // parameters the controllers set or match
  std::vector<std::string> factor_names_;
};

std::string round_name(int k) { return fmt::format("{:03d}", k); }

// ---------------------------------------------------------------- matching (per level, replicate)

// Bracketing search for g with f(g) = target: x = log g (or g), residual r = f - target.
//   Ends: f at low and high. A sign change: Bracketed. Else Scan: `scan` points evenly spaced in
//   x strictly inside (low, high), in one round; the first sign change (from low) is bracketed.
//   Else, when |r| is smallest at an end, Widen beyond that end (f monotone there) by `widen`
//   per round, up to max_widen times; when it is smallest inside, f has an extremum there: Refine
//   evaluates the midpoints on both sides of the closest point, kRefineRounds times; a sign change
//   is bracketed, else the extremum does not reach the target: Unmatched, saying where it came
//   closest.
//   Bracketed: Illinois false position until |r| <= tolerance |target|. Of several sign
//   changes among the points, the first from low (root = lowest, the default) or from high
//   (root = highest).
struct Search {
  enum class Phase { Ends, Scan, Refine, Widen, Bracketed, Matched, Unmatched } phase = Phase::Ends;
  double xa = 0, ra = kNaN, xb = 0, rb = kNaN;  // the two ends (a below b in x)
  int side = 0;           // Illinois: which end was kept last (-1 a, +1 b, 0 none)
  int iterations = 0;     // evaluations so far
  int widenings = 0;
  int refinements = 0;    // Refine rounds so far
  int dir = 0;            // Widen: -1 below low, +1 above high
  int awaiting = 0;       // evaluations of the current round not yet taken
  std::vector<std::pair<double, double>> pts;  // every (x, r) so far
  std::map<double, json> hits;  // the points within the tolerance (x -> the run's metrics)
  double x_final = kNaN;  // the matched point
  double target = kNaN;
  std::string reason;
  json final_metrics;     // the matched run's metrics
  std::string final_status;
};

double to_value(const StudyMatch& m, double x) { return m.log_scale ? std::exp(x) : x; }
double to_x(const StudyMatch& m, double g) { return m.log_scale ? std::log(g) : g; }

bool within(const StudyMatch& m, double r, double target) { return std::fabs(r) <= m.tolerance * std::fabs(target); }

constexpr int kScanPoints = 6;
constexpr int kRefineRounds = 4;

size_t closest_index(const Search& s) {
  size_t best = 0;
  for (size_t k = 1; k < s.pts.size(); ++k)
    if (std::fabs(s.pts[k].second) < std::fabs(s.pts[best].second)) best = k;
  return best;
}

// The points of the next round (phases Scan, Widen, Bracketed).
std::vector<double> next_points(const StudyMatch& m, const Search& s) {
  if (s.phase == Search::Phase::Scan) {
    std::vector<double> xs;
    const double a = to_x(m, m.low), b = to_x(m, m.high);
    for (int k = 1; k <= kScanPoints; ++k) xs.push_back(a + (b - a) * double(k) / double(kScanPoints + 1));
    return xs;
  }
  if (s.phase == Search::Phase::Refine) {
    const size_t b = closest_index(s);
    return {0.5 * (s.pts[b - 1].first + s.pts[b].first), 0.5 * (s.pts[b].first + s.pts[b + 1].first)};
  }
  if (s.phase == Search::Phase::Widen) {
    const double lo = s.pts.front().first, hi = s.pts.back().first;
    const double w = m.log_scale ? std::log(m.widen) : (to_x(m, m.high) - to_x(m, m.low)) * (m.widen - 1.0);
    return {s.dir < 0 ? lo - w : hi + w};
  }
  // Illinois false position (the residual of an end kept twice is halved in update());
  // bisection if the secant leaves the bracket (round-off).
  double x = s.xb - s.rb * (s.xb - s.xa) / (s.rb - s.ra);
  if (!std::isfinite(x) || x <= s.xa || x >= s.xb) x = 0.5 * (s.xa + s.xb);
  return {x};
}

}  // namespace

// ---------------------------------------------------------------- the spec

const StudyController& StudySpec::candidate() const {
  for (const auto& c : controllers)
    if (c.candidate) return c;
  throw std::logic_error("study without a candidate");
}

long StudySpec::level_count() const {
  long n = 1;
  for (const auto& f : factors) n *= long(f.levels.size());
  return n;
}

StudySpec parse_study_string(const std::string& xml, const std::string& virtual_path, const StudyOverrides& ov) {
  StudySpec s = StudyParser(virtual_path).parse(xml);
  std::string id = xml;
  if (ov.replicates > 0) {
    if (ov.replicates > s.replicates())
      throw InputError({}, "--replicates", fmt::format("the study has {} replicates; --replicates {} asks for more",
                                                       s.replicates(), ov.replicates));
    s.replicate_seeds.resize(size_t(ov.replicates));
    id += fmt::format("\n--replicates {}", ov.replicates);
  }
  for (const auto& [k, v] : ov.sets) {
    bool replaced = false;
    for (auto& [sk, sv] : s.sets)
      if (sk == k) sv = v, replaced = true;
    if (!replaced) {
      s.sets.emplace_back(k, v);
      s.set_locs.push_back({});
    }
    id += fmt::format("\n--set {}={}", k, v);
  }
  Sha256 h;
  h.update(id);
  s.text_hash = h.hex_digest();
  return s;
}

StudySpec load_study(const std::string& path, const StudyOverrides& ov) {
  std::ifstream is(path, std::ios::binary);
  if (!is || fs::is_directory(path)) throw InputError({}, "study", fmt::format("cannot read study file '{}'", path));
  std::ostringstream ss;
  ss << is.rdbuf();
  return parse_study_string(ss.str(), path, ov);
}

ParamSets level_sets(const StudySpec& s, long l) {
  ParamSets out;
  std::vector<long> idx(s.factors.size());
  long rest = l;
  for (size_t f = s.factors.size(); f-- > 0;) {
    const long n = long(s.factors[f].levels.size());
    idx[f] = rest % n;
    rest /= n;
  }
  for (size_t f = 0; f < s.factors.size(); ++f)
    for (const auto& kv : s.factors[f].levels[size_t(idx[f])].sets) out.push_back(kv);
  return out;
}

std::vector<std::string> level_values(const StudySpec& s, long l) {
  std::vector<std::string> out(s.factors.size());
  long rest = l;
  for (size_t f = s.factors.size(); f-- > 0;) {
    const long n = long(s.factors[f].levels.size());
    out[f] = s.factors[f].levels[size_t(rest % n)].value;
    rest /= n;
  }
  return out;
}

ParamSets replicate_sets(const StudySpec& s, long r) {
  ParamSets out;
  for (const auto& d : s.dispersions) out.emplace_back(d.param, draw_dispersion(s.seed, d, r));
  return out;
}

// ---------------------------------------------------------------- planning

namespace {

struct Key {
  long level, replicate;
  int controller;
  bool operator<(const Key& o) const {
    return std::tie(level, replicate, controller) < std::tie(o.level, o.replicate, o.controller);
  }
};

struct Final {
  std::string status = "pending", reason;
  json metrics = json::object();
  int round = -1;
  long case_index = -1;
};

double metric_value(const json& metrics, const std::string& name) {
  if (!metrics.is_object() || !metrics.contains(name) || !metrics[name].is_number()) return kNaN;
  return metrics[name].get<double>();
}

// The results of round k, row i <-> run i; nullopt when the round has not run or is unfinished.
std::optional<std::vector<StudyRunResult>> read_round(const std::string& out_dir, int k, size_t runs) {
  const std::string path = out_dir + "/rounds/" + round_name(k) + "/results.json";
  if (!fs::exists(path)) return std::nullopt;
  json t;
  try {
    t = read_json_file(path);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (!t.is_object() || !t.contains("rows") || !t["rows"].is_array() || t["rows"].size() != runs) return std::nullopt;
  std::vector<StudyRunResult> out(runs);
  for (size_t i = 0; i < runs; ++i) {
    const json& r = t["rows"][i];
    const std::string st = r.value("status", "pending");
    if (st == "pending" || st == "interrupted" || st == "io_error") return std::nullopt;  // to be (re)run
    out[i].status = st;
    out[i].reason = r.value("reason", "");
    out[i].metrics = r.value("metrics", json::object());
  }
  return out;
}

class Planner {
 public:
  explicit Planner(const StudySpec& s) : s_(s) {}

  // Runs of round 0.
  std::vector<StudyRun> first() {
    std::vector<StudyRun> runs;
    for (long l = 0; l < s_.level_count(); ++l)
      for (long r = 0; r < s_.replicates(); ++r)
        for (int c = 0; c < int(s_.controllers.size()); ++c) {
          const auto& m = s_.controllers[size_t(c)].match;
          if (!m) {
            runs.push_back({l, r, c, std::nullopt});
            continue;
          }
          Search& se = search_[{l, r, c}];
          se.xa = to_x(*m, m->low);
          se.xb = to_x(*m, m->high);
          se.awaiting = 2;
          runs.push_back({l, r, c, to_value(*m, se.xa)});
          runs.push_back({l, r, c, to_value(*m, se.xb)});
        }
    return runs;
  }

  // Takes round k's results (for `runs`, the runs that round ran) and returns the next round's runs.
  std::vector<StudyRun> advance(int k, const std::vector<StudyRun>& runs, const std::vector<StudyRunResult>& res) {
    if (k == 0) {
      for (size_t i = 0; i < runs.size(); ++i) {
        const StudyRun& u = runs[i];
        if (u.matched_value) continue;
        Final& f = finals_[{u.level, u.replicate, u.controller}];
        f.status = res[i].status;
        f.reason = res[i].reason;
        f.metrics = res[i].metrics;
        f.round = 0;
        f.case_index = long(i);
      }
    }
    // Evaluations of the searches, in run order (round 0: a then b).
    std::map<Key, std::vector<size_t>> evals;
    for (size_t i = 0; i < runs.size(); ++i)
      if (runs[i].matched_value) evals[{runs[i].level, runs[i].replicate, runs[i].controller}].push_back(i);
    for (auto& [key, idx] : evals) {
      Search& se = search_.at(key);
      const StudyMatch& m = *s_.controllers[size_t(key.controller)].match;
      if (k == 0) se.target = target_of(key, m);
      for (size_t i : idx) update(se, m, runs[i], res[i]);
    }
    std::vector<StudyRun> next;
    for (auto& [key, se] : search_) {
      if (se.phase == Search::Phase::Matched || se.phase == Search::Phase::Unmatched) continue;
      const StudyMatch& m = *s_.controllers[size_t(key.controller)].match;
      const std::vector<double> xs = next_points(m, se);
      se.awaiting = int(xs.size());
      for (double x : xs) next.push_back({key.level, key.replicate, key.controller, to_value(m, x)});
    }
    return next;
  }

  json state() const {
    json runs = json::array();
    for (long l = 0; l < s_.level_count(); ++l)
      for (long r = 0; r < s_.replicates(); ++r)
        for (int c = 0; c < int(s_.controllers.size()); ++c) {
          const auto& ctl = s_.controllers[size_t(c)];
          json j = {{"level", l}, {"replicate", r}, {"controller", ctl.name}, {"seed", s_.replicate_seeds[size_t(r)]}};
          auto f = finals_.find({l, r, c});
          auto se = search_.find({l, r, c});
          if (se != search_.end()) {
            const Search& x = se->second;
            const StudyMatch& m = *ctl.match;
            const bool ok = x.phase == Search::Phase::Matched;
            j["match"] = {{"param", m.param}, {"metric", m.metric}, {"to", m.target},
                          {"status", ok ? "matched" : x.phase == Search::Phase::Unmatched ? "unmatched" : "searching"},
                          {"reason", x.reason}, {"target", x.target}, {"iterations", x.iterations},
                          {"value", ok ? json(to_value(m, x.x_final)) : json()},
                          {"achieved", ok ? json(metric_value(x.final_metrics, m.metric)) : json()}};
            j["status"] = ok ? x.final_status : "unmatched";
            j["metrics"] = ok ? x.final_metrics : json::object();
          } else if (f != finals_.end()) {
            j["status"] = f->second.status;
            j["reason"] = f->second.reason;
            j["metrics"] = f->second.metrics;
            j["round"] = f->second.round;
            j["case"] = f->second.case_index;
          } else {
            j["status"] = "pending";
          }
          runs.push_back(j);
        }
    return runs;
  }

 private:
  double target_of(const Key& key, const StudyMatch& m) const {
    int t = 0;
    for (int c = 0; c < int(s_.controllers.size()); ++c)
      if (s_.controllers[size_t(c)].name == m.target) t = c;
    auto f = finals_.find({key.level, key.replicate, t});
    if (f == finals_.end() || f->second.status != "done") return kNaN;
    return metric_value(f->second.metrics, m.metric);
  }

  void update(Search& se, const StudyMatch& m, const StudyRun& run, const StudyRunResult& res) {
    if (se.phase == Search::Phase::Matched || se.phase == Search::Phase::Unmatched) return;
    ++se.iterations;
    --se.awaiting;
    if (!std::isfinite(se.target)) {
      se.phase = Search::Phase::Unmatched;
      se.reason = fmt::format("the run of '{}' on this replicate failed or has no '{}'", m.target, m.metric);
      return;
    }
    const double x = to_x(m, *run.matched_value);
    const double f = res.status == "done" ? metric_value(res.metrics, m.metric) : kNaN;
    if (!std::isfinite(f)) {
      se.phase = Search::Phase::Unmatched;
      se.reason = fmt::format("the run at {} = {} {}", m.param, format_number(*run.matched_value),
                              res.status == "done" ? "has no value of " + m.metric : res.status + ": " + res.reason);
      return;
    }
    const double r = f - se.target;
    auto matched_at = [&](double xm, const json& metrics) {
      se.phase = Search::Phase::Matched;
      se.x_final = xm;
      se.final_metrics = metrics;
      se.final_status = "done";
    };
    const bool hit = within(m, r, se.target);
    // Inside the chosen bracket any point within the tolerance is the match.
    if (hit && se.phase == Search::Phase::Bracketed) return matched_at(x, res.metrics);
    if (hit) se.hits[x] = res.metrics;
    se.pts.emplace_back(x, r);
    std::sort(se.pts.begin(), se.pts.end());
    if (se.awaiting > 0) return;  // the rest of this round's points first
    auto closest = [&] {
      auto best = std::min_element(se.pts.begin(), se.pts.end(), [](const auto& p, const auto& q) {
        return std::fabs(p.second) < std::fabs(q.second);
      });
      return fmt::format("{} came closest at {} = {} ({} against the target {})", m.metric, m.param,
                         format_number(to_value(m, best->first)), format_number(best->second + se.target),
                         format_number(se.target));
    };
    // The root the rule asks for among the points so far: walking from the low end (root =
    // lowest) or the high end (highest), the first point within the tolerance (matched) or
    // the first sign change (bracketed).
    auto choose_from_points = [&] {
      const size_t n = se.pts.size();
      for (size_t i = 0; i < n; ++i) {
        const size_t k = m.highest_root ? n - 1 - i : i;
        if (se.hits.count(se.pts[k].first)) {
          matched_at(se.pts[k].first, se.hits[se.pts[k].first]);
          return true;
        }
        if (i + 1 == n) break;
        const size_t a = m.highest_root ? k - 1 : k, b = a + 1;
        if ((se.pts[a].second < 0) != (se.pts[b].second < 0)) {
          se.xa = se.pts[a].first, se.ra = se.pts[a].second;
          se.xb = se.pts[b].first, se.rb = se.pts[b].second;
          se.side = 0;
          se.phase = Search::Phase::Bracketed;
          return true;
        }
      }
      return false;
    };
    switch (se.phase) {
      case Search::Phase::Ends:
        // The highest root may lie inside even when the ends bracket one: scan first.
        if (m.highest_root || !choose_from_points()) se.phase = Search::Phase::Scan;
        break;
      case Search::Phase::Scan:
      case Search::Phase::Refine:
      case Search::Phase::Widen: {
        if (choose_from_points()) break;
        if (se.phase == Search::Phase::Widen) ++se.widenings;
        if (se.phase == Search::Phase::Refine) ++se.refinements;
        const size_t best = closest_index(se);
        if (best != 0 && best + 1 != se.pts.size()) {
          if (se.refinements < kRefineRounds) {
            se.phase = Search::Phase::Refine;
            break;
          }
          se.phase = Search::Phase::Unmatched;
          se.reason = fmt::format("{} has an extremum that does not reach the target: {}", m.metric, closest());
          break;
        }
        if (se.widenings >= m.max_widen) {
          se.phase = Search::Phase::Unmatched;
          se.reason = fmt::format("no value of {} from {} to {} (widened {} times) brings {} to the target: {}", m.param,
                                  format_number(to_value(m, se.pts.front().first)),
                                  format_number(to_value(m, se.pts.back().first)), se.widenings, m.metric, closest());
          break;
        }
        se.phase = Search::Phase::Widen;
        se.dir = best == 0 ? -1 : +1;
        break;
      }
      case Search::Phase::Bracketed:
        // Keep the end of opposite sign (Illinois: halve the residual of an end kept twice).
        if ((r < 0) == (se.ra < 0)) {
          se.xa = x, se.ra = r;
          if (se.side == +1) se.rb *= 0.5;
          se.side = +1;
        } else {
          se.xb = x, se.rb = r;
          if (se.side == -1) se.ra *= 0.5;
          se.side = -1;
        }
        break;
      default:
        break;
    }
    if (se.phase != Search::Phase::Unmatched && se.iterations >= m.max_iterations) {
      se.phase = Search::Phase::Unmatched;
      se.reason = fmt::format("no match within {} evaluations: {}", m.max_iterations, closest());
    }
  }

  const StudySpec& s_;
  std::map<Key, Final> finals_;
  std::map<Key, Search> search_;
};

ParamSets run_sets(const StudySpec& s, const StudyRun& u) {
  ParamSets p;
  const StudyController& c = s.controllers[size_t(u.controller)];
  for (const auto& kv : c.sets) p.push_back(kv);
  if (u.matched_value) p.emplace_back(c.match->param, format_number(*u.matched_value));
  for (const auto& kv : level_sets(s, u.level)) p.push_back(kv);
  for (const auto& kv : replicate_sets(s, u.replicate)) p.push_back(kv);
  return p;
}

// The rounds replayed from the results on disk, up to the first that has not run (or not to the end).
StudyPlan replay(const std::string& out_dir, Planner& planner) {
  StudyPlan plan;
  std::vector<StudyRun> runs = planner.first();
  for (int k = 0;; ++k) {
    if (runs.empty()) {
      plan.rounds_done = k;
      break;
    }
    auto res = read_round(out_dir, k, runs.size());
    if (!res) {
      plan.rounds_done = k;
      plan.next = runs;
      break;
    }
    runs = planner.advance(k, runs, *res);
    if (k > 1000) throw std::runtime_error("study: more than 1000 rounds");
  }
  plan.state = planner.state();
  return plan;
}

json identity(const StudySpec& s) {
  return {{"study", s.name}, {"study_file", s.file}, {"study_hash", s.text_hash}, {"scene", s.scene}};
}

void claim_study_dir(const StudySpec& s, const std::string& out_dir) {
  std::error_code ec;
  fs::create_directories(fs::path(out_dir) / "rounds", ec);
  if (ec) throw IoError(fmt::format("cannot create '{}/rounds': {}", out_dir, ec.message()));
  const std::string path = out_dir + "/study_identity.json";
  const json id = identity(s);
  if (fs::exists(path)) {
    json old;
    try {
      old = read_json_file(path);
    } catch (const std::exception&) {
    }
    if (!old.is_object() || old.value("study_hash", "") != s.text_hash)
      throw InputError({}, "study", fmt::format("'{}' holds results of a different study (the study file or its "
                                                "overrides changed); use another --out directory", out_dir));
    return;
  }
  write_json_file(path, id);
}

// Every parameter the study gives must be declared by the scene; checked once, at the study's lines.
void check_against_scene(const StudySpec& s, const LoadOptions& load) {
  if (!fs::is_regular_file(s.scene))
    throw InputError(s.scene_loc, "study", fmt::format("scene: no such file '{}'", s.scene));
  const SceneSpec base = load_scene(s.scene, load);  // names first, at the study's lines
  auto need = [&](const std::string& p, const SourceLoc& loc, const char* tag) {
    if (!base.params.count(p)) {
      std::string known;
      for (const auto& [k, v] : base.params) known += (known.empty() ? "" : ", ") + k;
      throw InputError(loc, tag, fmt::format("the scene '{}' declares no parameter '{}' (it declares: {})", s.scene, p,
                                             known.empty() ? "none" : known));
    }
  };
  for (const auto& f : s.factors)
    for (const auto& l : f.levels)
      for (const auto& [k, v] : l.sets) need(k, l.loc, "level");
  for (const auto& d : s.dispersions) need(d.param, d.loc, "dispersion");
  for (const auto& c : s.controllers) {
    for (const auto& [k, v] : c.sets) need(k, c.loc, "controller");
    if (c.match) need(c.match->param, c.match->loc, "match");
  }
  for (size_t i = 0; i < s.sets.size(); ++i) need(s.sets[i].first, s.set_locs[i], "set");
  LoadOptions lo = load;  // then the values the study sets in every run
  for (const auto& [k, v] : s.sets) lo.overrides[k] = v;
  (void)load_scene(s.scene, lo);
}

std::vector<std::string> collected_metrics(const StudySpec& s) {
  std::vector<std::string> m;
  for (const auto& x : s.metrics) m.push_back(x.name);
  for (const auto& c : s.controllers)
    if (c.match && std::find(m.begin(), m.end(), c.match->metric) == m.end()) m.push_back(c.match->metric);
  return m;
}

}  // namespace

StudyPlan plan_study(const StudySpec& s, const std::string& out_dir) {
  Planner p(s);
  return replay(out_dir, p);
}

std::string write_round(const StudySpec& s, const std::string& out_dir, int k, const std::vector<StudyRun>& runs) {
  std::string x = fmt::format("<sweep name=\"{}_round{}\" scene=\"{}\">\n", xml::escape(s.name), round_name(k),
                              xml::escape(fs::absolute(s.scene).lexically_normal().string()));
  x += fmt::format("  <description>Round {} of the study '{}' ({}), written by tvsim study: {} runs.</description>\n",
                   k, xml::escape(s.name), xml::escape(s.file), runs.size());
  for (const auto& [p, v] : s.sets) x += fmt::format("  <set param=\"{}\" value=\"{}\"/>\n", xml::escape(p), xml::escape(v));
  std::string names;
  for (const auto& m : collected_metrics(s)) names += (names.empty() ? "" : " ") + m;
  x += fmt::format("  <metrics names=\"{}\"/>\n", xml::escape(names));
  for (const StudyRun& u : runs) {
    x += fmt::format("  <case seed=\"{}\">", s.replicate_seeds[size_t(u.replicate)]);
    for (const auto& [p, v] : run_sets(s, u)) x += fmt::format("<set param=\"{}\" value=\"{}\"/>", xml::escape(p), xml::escape(v));
    x += "</case>\n";
  }
  x += "</sweep>\n";
  const std::string path = out_dir + "/rounds/" + round_name(k) + ".xml";
  // A round file is rewritten only when it differs (a resumed study leaves it, and its
  // campaign directory's identity, untouched).
  std::string old;
  if (fs::exists(path)) {
    std::ifstream is(path, std::ios::binary);
    std::ostringstream ss;
    ss << is.rdbuf();
    old = ss.str();
  }
  if (old != x) write_text_file(path, x);
  return path;
}

StudyReport run_study(const StudySpec& s, const CampaignOptions& opt, const ControllerRegistry* builtins) {
  check_against_scene(s, opt.load);
  claim_study_dir(s, opt.out_dir);
  StudyReport rep;
  for (;;) {
    StudyPlan plan = plan_study(s, opt.out_dir);
    rep.rounds = plan.rounds_done;
    if (plan.next.empty()) break;
    const std::string file = write_round(s, opt.out_dir, plan.rounds_done, plan.next);
    const SweepSpec round = load_sweep(file);
    CampaignOptions o = opt;
    o.out_dir = opt.out_dir + "/rounds/" + round_name(plan.rounds_done);
    if (!opt.quiet)
      std::fprintf(stderr, "study %s: round %d, %zu runs\n", s.name.c_str(), plan.rounds_done, plan.next.size());
    const CampaignReport cr = run_campaign(round, o, builtins);
    rep.runs += cr.ran;
    rep.failed += cr.failed + cr.crashed;
    if (cr.stopped_by_signal || !cr.io_stop.empty() || !cr.table_error.empty() || cr.interrupted || cr.io_error) {
      rep.stopped = true;
      rep.message = cr.stopped_by_signal ? "interrupted" : !cr.io_stop.empty() ? cr.io_stop : cr.table_error;
      if (rep.message.empty()) rep.message = "some runs were interrupted or could not write their results";
      return rep;
    }
  }
  (void)analyse_study(s, opt.out_dir);
  rep.complete = true;
  return rep;
}

std::string emit_study_round_slurm(const StudySpec& s, const CampaignOptions& opt, const SlurmOptions& slurm,
                                   const ControllerRegistry* builtins) {
  check_against_scene(s, opt.load);
  claim_study_dir(s, opt.out_dir);
  StudyPlan plan = plan_study(s, opt.out_dir);
  // The round the cluster ran: its tasks wrote the cases' results, not the table; gather it.
  const std::string ran = opt.out_dir + "/rounds/" + round_name(plan.rounds_done);
  if (!plan.next.empty() && fs::exists(ran + ".xml") && fs::exists(ran + "/sweep.json")) {
    const CampaignReport cr = collect_results(load_sweep(ran + ".xml"), ran);
    if (!cr.table_error.empty()) throw IoError(cr.table_error);
    plan = plan_study(s, opt.out_dir);
  }
  if (plan.next.empty()) {
    (void)analyse_study(s, opt.out_dir);
    return "";
  }
  const std::string file = write_round(s, opt.out_dir, plan.rounds_done, plan.next);
  const SweepSpec round = load_sweep(file);
  CampaignOptions o = opt;
  o.out_dir = opt.out_dir + "/rounds/" + round_name(plan.rounds_done);
  SlurmOptions so = slurm;
  so.sweep_file = fs::absolute(file).lexically_normal().string();
  return emit_slurm(round, o, so, builtins);
}

// ---------------------------------------------------------------- analysis

StudyAnalysis analyse_study(const StudySpec& s, const std::string& out_dir) {
  StudyPlan plan = plan_study(s, out_dir);
  if (!plan.next.empty())
    throw std::runtime_error(fmt::format("the study in '{}' is not complete: round {} has not run", out_dir, plan.rounds_done));
  StudyAnalysis a;
  const long L = s.level_count(), R = s.replicates();
  const int C = int(s.controllers.size()), M = int(s.metrics.size());
  a.values.assign(size_t(L), std::vector<std::vector<std::vector<double>>>(
                                 size_t(C), std::vector<std::vector<double>>(size_t(M), std::vector<double>(size_t(R), kNaN))));
  // Units from round 0's table.
  a.units.assign(size_t(M), "");
  try {
    json t = read_json_file(out_dir + "/rounds/000/results.json");
    for (const auto& m : t.value("metrics", json::array()))
      for (int k = 0; k < M; ++k)
        if (m.value("name", "") == s.metrics[size_t(k)].name) a.units[size_t(k)] = m.value("unit", "");
  } catch (const std::exception&) {
  }
  std::map<std::string, int> cidx;
  for (int c = 0; c < C; ++c) cidx[s.controllers[size_t(c)].name] = c;
  for (const json& j : plan.state) {
    const long l = j["level"].get<long>(), r = j["replicate"].get<long>();
    const int c = cidx[j["controller"].get<std::string>()];
    if (j.value("status", "") == "done")
      for (int k = 0; k < M; ++k)
        a.values[size_t(l)][size_t(c)][size_t(k)][size_t(r)] = metric_value(j["metrics"], s.metrics[size_t(k)].name);
    if (j.contains("match")) {
      const json& m = j["match"];
      StudyMatchRow row;
      row.level = l, row.replicate = r, row.baseline = j["controller"].get<std::string>();
      row.status = m.value("status", "");
      if (row.status != "matched") row.status += ": " + m.value("reason", "");
      row.target = m["target"].is_number() ? m["target"].get<double>() : kNaN;
      row.achieved = m["achieved"].is_number() ? m["achieved"].get<double>() : kNaN;
      row.value = m["value"].is_number() ? m["value"].get<double>() : kNaN;
      row.iterations = m.value("iterations", 0);
      a.matching.push_back(row);
    }
  }
  const int cand = cidx[s.candidate().name];
  for (long l = 0; l < L; ++l)
    for (int c = 0; c < C; ++c) {
      if (c == cand) continue;
      for (int k = 0; k < M; ++k) {
        StudyComparison sc;
        sc.level = l;
        sc.level_values = level_values(s, l);
        sc.baseline = s.controllers[size_t(c)].name;
        sc.metric = s.metrics[size_t(k)].name;
        sc.unit = a.units[size_t(k)];
        sc.lower_is_better = s.metrics[size_t(k)].lower_is_better;
        PairedOptions po = s.stats;
        po.lower_is_better = sc.lower_is_better;
        sc.judged = s.metrics[size_t(k)].judged;
        sc.stats = compare_paired(a.values[size_t(l)][size_t(cand)][size_t(k)], a.values[size_t(l)][size_t(c)][size_t(k)], po);
        if (!sc.judged) sc.stats.verdict = Verdict::Undetermined;
        a.comparisons.push_back(sc);
      }
    }

  // Files.
  auto num = [](double v) { return std::isfinite(v) ? format_number(v) : std::string(); };
  std::string csv;
  for (const auto& f : s.factors) csv += f.name + ",";
  csv += "candidate,baseline,metric,unit,better,n,mean_candidate,mean_baseline,mean_difference,ci_low,ci_high,"
         "relative_difference,sd_difference,t,p_value,verdict\n";
  json jc = json::array();
  for (const auto& c : a.comparisons) {
    for (const auto& v : c.level_values) csv += v + ",";
    const auto& st = c.stats;
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", s.candidate().name, c.baseline, c.metric,
                       c.unit, !c.judged ? "none" : c.lower_is_better ? "lower" : "higher", st.n, num(st.mean_candidate),
                       num(st.mean_baseline), num(st.mean_diff), num(st.lo), num(st.hi), num(st.relative),
                       num(st.sd_diff), num(st.t_stat), num(st.p_value), c.judged ? verdict_name(st.verdict) : "not judged");
    json lv = json::object();
    for (size_t f = 0; f < s.factors.size(); ++f) lv[s.factors[f].name] = c.level_values[f];
    jc.push_back({{"level", lv}, {"baseline", c.baseline}, {"metric", c.metric}, {"unit", c.unit}, {"n", st.n},
                  {"mean_candidate", st.mean_candidate}, {"mean_baseline", st.mean_baseline},
                  {"mean_difference", st.mean_diff}, {"ci", {st.lo, st.hi}}, {"relative_difference", st.relative},
                  {"sd_difference", st.sd_diff}, {"t", st.t_stat}, {"p_value", st.p_value},
                  {"verdict", c.judged ? verdict_name(st.verdict) : "not judged"}});
  }
  std::string mcsv;
  for (const auto& f : s.factors) mcsv += f.name + ",";
  mcsv += "replicate,seed,baseline,status,target,achieved,relative_error,value,iterations\n";
  for (const auto& m : a.matching) {
    for (const auto& v : level_values(s, m.level)) mcsv += v + ",";
    std::string st = m.status;
    for (char& ch : st)
      if (ch == ',' || ch == '\n') ch = ';';
    mcsv += fmt::format("{},{},{},{},{},{},{},{},{}\n", m.replicate, s.replicate_seeds[size_t(m.replicate)], m.baseline,
                        st, num(m.target), num(m.achieved),
                        num(std::isfinite(m.target) && m.target != 0 ? (m.achieved - m.target) / m.target : kNaN),
                        num(m.value), m.iterations);
  }
  json factors = json::array();
  for (const auto& f : s.factors) {
    json lv = json::array();
    for (const auto& l : f.levels) lv.push_back(l.value);
    factors.push_back({{"name", f.name}, {"param", f.param}, {"levels", lv}});
  }
  json ctls = json::array();
  for (const auto& c : s.controllers) ctls.push_back({{"name", c.name}, {"candidate", c.candidate}, {"matched", bool(c.match)}});
  json metrics = json::array();
  for (int k = 0; k < M; ++k)
    metrics.push_back({{"name", s.metrics[size_t(k)].name}, {"unit", a.units[size_t(k)]},
                       {"better", !s.metrics[size_t(k)].judged ? "none" : s.metrics[size_t(k)].lower_is_better ? "lower" : "higher"}});
  json study = identity(s);
  study["rounds"] = plan.rounds_done;
  study["factors"] = factors;
  study["controllers"] = ctls;
  study["metrics"] = metrics;
  study["replicate_seeds"] = s.replicate_seeds;
  study["statistics"] = {{"confidence", s.stats.confidence},
                         {"method", s.stats.method == IntervalMethod::StudentT ? "t" : "bootstrap"},
                         {"resamples", s.stats.resamples}};
  study["comparisons"] = jc;
  study["runs"] = plan.state;
  write_json_file(out_dir + "/study.json", study);
  write_text_file(out_dir + "/comparisons.csv", csv);
  write_text_file(out_dir + "/matching.csv", mcsv);
  write_text_file(out_dir + "/comparisons.md", comparisons_markdown(s, a));
  return a;
}

std::string comparisons_markdown(const StudySpec& s, const StudyAnalysis& a) {
  auto g = [](double v) { return std::isfinite(v) ? fmt::format("{:.3g}", v) : std::string("-"); };
  std::string head = "|";
  std::string rule = "|";
  for (const auto& f : s.factors) head += " " + f.name + " |", rule += "---|";
  head += " baseline | metric | n | candidate mean | baseline mean | difference (candidate - baseline), mean ["
          + fmt::format("{:g}", 100 * s.stats.confidence) + " % CI] | relative | p | verdict for " +
          s.candidate().name + " |\n";
  rule += "---|---|---|---|---|---|---|---|---|\n";
  std::string out = head + rule;
  for (const auto& c : a.comparisons) {
    out += "|";
    for (const auto& v : c.level_values) out += " " + v + " |";
    const auto& st = c.stats;
    const std::string unit = c.unit.empty() ? "" : " " + c.unit;
    out += fmt::format(" {} | {}{} | {} | {} | {} | {} [{}, {}] | {} | {} | {} |\n", c.baseline, c.metric,
                       c.unit.empty() ? "" : " [" + c.unit + "]", st.n, g(st.mean_candidate), g(st.mean_baseline),
                       g(st.mean_diff), g(st.lo), g(st.hi),
                       st.mean_baseline != 0 ? fmt::format("{:+.1f} %", 100 * st.relative) : std::string("-"),
                       st.n >= 2 ? fmt::format("{:.2g}", st.p_value) : std::string("-"),
                       c.judged ? verdict_name(st.verdict) : "(descriptive)");
    (void)unit;
  }
  return out;
}

}  // namespace tvsim
