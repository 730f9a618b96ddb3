// The scene reader. One pass over the XML in document order (includes spliced in place),
// then the checks that need the whole scene (references, control periods against dt,
// --set names). Format: scenes/README.md.
#include "engine/scene/load.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <fstream>
#include <functional>
#include <optional>
#include <set>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include "tvsim/error.h"
#include "engine/core/inertia.h"
#include "engine/scene/element_kinds.h"
#include "engine/spec/element_catalog.h"
#include "engine/core/sha256.h"
#include "engine/spec/initial_state.h"
#include "engine/spec/multibody_checks.h"
#include "engine/spec/steps.h"
#include "engine/xml/document.h"
#include "engine/xml/fields.h"
#include "tvsim/params.h"

namespace tvsim {
namespace {

namespace fs = std::filesystem;
using XElem = xml::Element;
using Val = xml::Value;
using xml::join;

constexpr int kMaxIncludes = 256;         // total included files per scene
// Inputs the reader refuses rather than spend minutes and gigabytes on (docs/parameters.md,
// docs/run-directory.md "Limits"): a value after ${...} substitution, a scene or included
// file, a model file, a mesh.
constexpr std::size_t kMaxSubstitutedBytes = 1u << 20;    // 1 MiB
constexpr std::uintmax_t kMaxSceneFileBytes = 64u << 20;  // 64 MiB
constexpr std::uintmax_t kMaxModelFileBytes = 64u << 20;  // 64 MiB
constexpr std::uintmax_t kMaxMeshFileBytes = 256u << 20;  // 256 MiB
constexpr int kMaxElementDepth = 16;      // nesting of effector elements
constexpr double kQuatNormTolerance = 1e-3;
constexpr int kMinImageSide = 16;           // [px] a camera's frames (what the renderer takes)
constexpr int kMaxImageSide = 8192;
constexpr double kMaxFovy = 3.1;            // [rad] vertical field of view, below pi

struct File {
  std::string path;  // as shown in messages
  std::string dir;   // directory that relative paths in this file start from
};

bool blank(const std::string& s) {
  for (char c : s)
    if (!std::isspace(static_cast<unsigned char>(c))) return false;
  return true;
}

std::string trim(const std::string& s) {
  size_t b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  size_t e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split_words(const std::string& text) {
  std::vector<std::string> out;
  std::string t = text;
  for (char& c : t) if (c == ',') c = ' ';
  std::istringstream is(t);
  std::string w;
  while (is >> w) out.push_back(w);
  return out;
}

// "a|b c|d" -> {"a", "b c", "d"}: items that may hold spaces, each trimmed.
std::vector<std::string> split_bars(const std::string& text) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : text + "|") {
    if (c != '|') { cur += c; continue; }
    out.push_back(trim(cur));
    cur.clear();
  }
  return out;
}

bool valid_name(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (std::isspace(static_cast<unsigned char>(c))) return false;
    if (std::string_view(".*?,${}[]/\\").find(c) != std::string_view::npos) return false;
  }
  return true;
}

bool valid_param_name(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.')) return false;
  return true;
}

// --set names that address the scene's built-in settings rather than a declared <param>:
// physics.ATTR, log.ATTR, camera.NAME.ATTR (the attributes of <physics>, <log>, a <camera>).
bool is_setting_name(const std::string& n) {
  return n.rfind("physics.", 0) == 0 || n.rfind("log.", 0) == 0 || n.rfind("camera.", 0) == 0;
}

class Reader;

// One XML element being read (engine/xml's Fields: known attributes, typed values, errors)
// with the scene's ${name} substitution and the scene's own value types.
class Elem : public xml::Fields {
 public:
  Elem(Reader& r, const XElem* e, const File* f);

  const XElem* xml() const { return &element(); }
  const File* file() const { return f_; }

  using xml::Fields::fail;
  using xml::Fields::number;

  std::string name_of(const std::string& attr, const std::optional<std::string>& fallback);
  VecX vecx(const Val& v, int count = -1) {
    auto n = numbers(v, count);
    return Eigen::Map<const VecX>(n.data(), Eigen::Index(n.size()));
  }
  Vec3 vec3(const std::string& name, const Vec3& fallback) {
    auto v = get(name);
    if (!v) return fallback;
    auto n = numbers(*v, 3);
    return {n[0], n[1], n[2]};
  }
  Vec4 rgba(const std::string& name, const Vec4& fallback, bool* set = nullptr) {
    auto v = get(name);
    if (!v) return fallback;
    auto n = numbers(*v, 4);
    for (double x : n)
      if (x < 0.0 || x > 1.0) fail(*v, fmt::format("expected r g b a each in [0, 1], got '{}'", v->text));
    if (set) *set = true;
    return {n[0], n[1], n[2], n[3]};
  }
  Quat quat(const Val& v) {
    auto n = numbers(v, 4);
    Quat q(n[0], n[1], n[2], n[3]);
    double norm = q.norm();
    if (std::fabs(norm - 1.0) > kQuatNormTolerance)
      fail(v, fmt::format("expected a unit quaternion w x y z, its norm is {:.6g}", norm));
    return q.normalized();
  }
  // pos + quat|rpy
  Pose pose() {
    Pose p;
    p.p = vec3("pos", Vec3::Zero());
    auto q = get("quat");
    auto rpy = get("rpy");
    if (q && rpy) fail(*rpy, "give either quat or rpy, not both");
    if (q) p.q = quat(*q);
    if (rpy) {
      auto a = numbers(*rpy, 3);
      p.q = (Eigen::AngleAxisd(a[2], Vec3::UnitZ()) * Eigen::AngleAxisd(a[1], Vec3::UnitY()) *
             Eigen::AngleAxisd(a[0], Vec3::UnitX())).normalized();
    }
    return p;
  }

 private:
  const File* f_;
};

struct Reference {  // a body/link reference checked once the whole scene is read
  std::string tag, body, link;
  SourceLoc loc;
  bool joint_torque = false;
};

class Reader {
 public:
  explicit Reader(const LoadOptions& opt) : opt_(opt) {
    for (const auto& r : opt.allowed_roots) {
      std::error_code ec;
      fs::path c = fs::weakly_canonical(fs::absolute(r, ec), ec);
      if (!ec) roots_.push_back(c.string());
    }
    allowed_set_ = !opt.allowed_roots.empty();
    subst_fn_ = [this](const std::string& raw, const SourceLoc& loc, const std::string& tag, const std::string& attr) {
      return subst(raw, loc, tag, attr);
    };
    split_settings();
  }

  const xml::Fields::Substitute& substitute() const { return subst_fn_; }

  SceneSpec read_file(const std::string& path) {
    if (const std::string why = file_problem(path, kMaxSceneFileBytes); !why.empty())
      throw InputError({}, "tvsim", fmt::format("scene file {}", why));
    std::string bytes;
    if (!read_bytes(path, bytes))
      throw InputError({}, "tvsim", fmt::format("cannot read scene file '{}'", path));
    return read_text(bytes, path);
  }

  SceneSpec read_text(const std::string& xml, const std::string& path) {
    spec_.file = path;
    if (allowed_set_) spec_.allowed_roots = roots_;
    File f{path, dir_of(path)};
    std::error_code ec;
    stack_.push_back(fs::weakly_canonical(fs::absolute(path, ec), ec).string());
    add_file(path, xml);
    std::optional<xml::Document> doc;
    const XElem* root = parse(doc, xml, f);
    Elem el(*this, root, &f);
    root_loc_ = el.loc();
    spec_.physics.loc = root_loc_;  // until a <physics> says otherwise, errors about it name the root
    spec_.log.loc = root_loc_;
    spec_.title = el.str("title", fs::path(path).stem().string());
    el.finish();
    for_children(el, [&](const XElem* c, const File* cf) { top_child(c, cf); });
    finalize();
    return std::move(spec_);
  }

  std::string subst(const std::string& raw, const SourceLoc& loc, const std::string& tag,
                    const std::string& attr) const {
    std::string out;
    size_t i = 0;
    for (;;) {
      size_t j = raw.find("${", i);
      if (j == std::string::npos) break;
      out.append(raw, i, j - i);
      size_t k = raw.find('}', j + 2);
      if (k == std::string::npos)
        throw InputError(loc, tag, fmt::format("attribute '{}': '${{' without a closing '}}' in '{}'", attr, raw));
      std::string name = raw.substr(j + 2, k - j - 2);
      auto it = spec_.params.find(name);
      if (it == spec_.params.end())
        throw InputError(loc, tag,
                         fmt::format("attribute '{}': unresolved ${{{}}}: no <param name=\"{}\"> is "
                                     "declared before this line", attr, name, name));
      if (out.size() + it->second.value.size() + (raw.size() - k - 1) > kMaxSubstitutedBytes)
        throw InputError(loc, tag,
                         fmt::format("attribute '{}': the value grows beyond {} MiB as ${{{}}} is substituted "
                                     "(parameters that repeat each other); a value is at most {} bytes",
                                     attr, kMaxSubstitutedBytes >> 20, name, kMaxSubstitutedBytes));
      out += it->second.value;
      i = k + 1;
    }
    out.append(raw, i, std::string::npos);
    return out;
  }

 private:
  // ------------------------------------------------------------ files and documents
  static bool read_bytes(const std::string& path, std::string& out) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) return false;
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    std::ostringstream ss;
    ss << in.rdbuf();
    out = ss.str();
    return bool(in) || in.eof();
  }

  // Why a path cannot be read as an input file of at most max_bytes ("" when it can): it
  // does not exist, is a directory or a device (/dev/zero would never end), or is larger.
  static std::string file_problem(const std::string& path, std::uintmax_t max_bytes) {
    std::error_code ec;
    const fs::file_status st = fs::status(path, ec);
    if (!fs::exists(st)) return fmt::format("'{}' does not exist", path);
    if (fs::is_directory(st)) return fmt::format("'{}' is a directory, not a file", path);
    if (!fs::is_regular_file(st))
      return fmt::format("'{}' is not a regular file (a device, a pipe or a socket)", path);
    const std::uintmax_t size = fs::file_size(path, ec);
    if (!ec && size > max_bytes)
      return fmt::format("'{}' is {:.0f} MiB, larger than the {} MiB tvsim reads", path, double(size) / (1 << 20),
                         max_bytes >> 20);
    return "";
  }

  static std::string dir_of(const std::string& path) {
    fs::path d = fs::path(path).parent_path();
    return d.empty() ? std::string(".") : d.string();
  }

  void add_file(const std::string& path, const std::string& bytes) {
    spec_.files.push_back(path);
    spec_.file_hashes.push_back(sha256_hex(bytes));
  }

  // Parses a document and returns its <tvsim> root.
  static const XElem* parse(std::optional<xml::Document>& doc, const std::string& text, const File& f) {
    doc.emplace(xml::Document::parse(text, f.path));
    const XElem* root = &doc->root();
    if (root->name() != "tvsim") throw InputError(root->loc(), root->name(), "the root element must be <tvsim>");
    return root;
  }

  using ChildFn = std::function<void(const XElem*, const File*)>;

  // Calls fn for each child element; text inside is an error.
  void for_children(Elem& el, const ChildFn& fn) {
    for (const xml::Item& n : el.xml()->content()) {
      if (n.element) {
        fn(n.element, el.file());
      } else if (!blank(n.text)) {
        throw InputError({el.file()->path, n.line}, el.tag(),
                         fmt::format("unexpected text '{}'", trim(n.text).substr(0, 40)));
      }
    }
  }

  void no_children(Elem& el) {
    for_children(el, [&](const XElem* c, const File* f) {
      throw InputError({f->path, c->line()}, c->name(),
                       fmt::format("unexpected element inside <{}> (it takes no children)", el.tag()));
    });
  }

  [[noreturn]] static void unknown_child(const XElem* c, const File* f, const std::string& parent,
                                         const std::vector<std::string>& expected) {
    throw InputError({f->path, c->line()}, c->name(),
                     fmt::format("unknown element inside <{}> (expected: {})", parent, join(expected)));
  }

  struct Resolved {
    std::string shown, real;
  };

  // A path attribute: relative to the file's directory (or, when it does not exist there and
  // `search`, to one of LoadOptions::search_dirs), must exist, must lie under the allowed
  // roots after symbolic links are resolved, and must be at most `max_bytes` long.
  Resolved resolve(Elem& el, const Val& v, std::uintmax_t max_bytes = std::numeric_limits<std::uintmax_t>::max(),
                   bool search = true) {
    if (trim(v.text).empty()) el.fail(v, "expected a path, got an empty string");
    fs::path p(v.text);
    const bool relative = p.is_relative();
    if (relative) p = fs::path(el.file()->dir) / p;
    p = p.lexically_normal();
    std::error_code ec;
    std::string tried;
    if (relative && search && !fs::exists(p, ec))
      for (const auto& d : opt_.search_dirs) {
        const fs::path q = (fs::path(d) / v.text).lexically_normal();
        if (fs::exists(q, ec)) {
          p = q;
          break;
        }
        tried += fmt::format(", nor '{}'", q.string());
      }
    if (!fs::exists(p, ec)) el.fail(v, fmt::format("file '{}' does not exist{}", p.string(), tried));
    if (!fs::is_regular_file(p, ec))
      el.fail(v, fmt::format("'{}' is not a regular file (a directory, a device, a pipe or a socket)", p.string()));
    if (const std::uintmax_t size = fs::file_size(p, ec); !ec && size > max_bytes)
      el.fail(v, fmt::format("'{}' is {:.0f} MiB, larger than the {} MiB tvsim reads for it", p.string(),
                             double(size) / (1 << 20), max_bytes >> 20));
    fs::path real = fs::canonical(p, ec);
    if (ec) el.fail(v, fmt::format("cannot resolve '{}': {}", p.string(), ec.message()));
    if (allowed_set_) {
      bool ok = false;
      std::string r = real.string();
      for (const auto& root : roots_) {
        if (root == "/" || r == root || r.rfind(root + "/", 0) == 0) { ok = true; break; }
      }
      if (!ok)
        el.fail(v, fmt::format("'{}' resolves to '{}', outside the allowed roots ({}); "
                               "pass --allow-root to allow it", v.text, r,
                               roots_.empty() ? std::string("none") : join(roots_)));
    }
    return {p.string(), real.string()};
  }

  void include(Elem& el, const ChildFn& fn) {
    Val v = el.req("file");
    el.finish();
    no_children(el);
    Resolved r = resolve(el, v, kMaxSceneFileBytes);
    if (std::find(stack_.begin(), stack_.end(), r.real) != stack_.end())
      el.fail(v, fmt::format("'{}' includes itself (include cycle)", r.shown));
    if (++includes_ > kMaxIncludes) el.fail(v, fmt::format("more than {} included files", kMaxIncludes));
    std::string bytes;
    if (!read_bytes(r.shown, bytes)) el.fail(v, fmt::format("cannot read '{}'", r.shown));
    add_file(r.shown, bytes);
    File f{r.shown, dir_of(r.shown)};
    std::optional<xml::Document> doc;
    const XElem* root = parse(doc, bytes, f);
    Elem rel(*this, root, &f);
    rel.finish();  // an included <tvsim> takes no attributes
    stack_.push_back(r.real);
    for_children(rel, fn);
    stack_.pop_back();
  }

  // ------------------------------------------------------------ top level
  void top_child(const XElem* c, const File* f) {
    Elem el(*this, c, f);
    const std::string& t = el.tag();
    if (t == "description") return description(el);
    if (t == "param") return param(el);
    if (t == "include") return include(el, [&](const XElem* cc, const File* ff) { top_child(cc, ff); });
    if (t == "physics") return physics(el);
    if (t == "multibody") return multibody(el);
    if (t == "ground") return ground(el);
    if (t == "analytic") return analytic(el);
    if (t == "load") return load(el);
    if (t == "plugin") return plugin(el);
    if (t == "controller") return controller(el);
    if (t == "log") return log(el);
    if (t == "camera") return camera(el);
    if (t == "plot") return plot(el);
    if (is_element_kind(t)) {
      spec_.elements.push_back(element(el, "", "", false, 0));
      return;
    }
    std::vector<std::string> expected{"description", "param", "include", "physics", "multibody",
                                      "ground", "analytic", "load", "plugin", "controller",
                                      "log", "camera", "plot"};
    for (const auto& k : element_kinds()) expected.push_back(k);
    unknown_child(c, f, "tvsim", expected);
  }

  void description(Elem& el) {
    el.finish();
    if (have_description_) el.fail("a second <description>");
    have_description_ = true;
    std::string text;
    for (const xml::Item& n : el.xml()->content()) {
      if (!n.element) text += n.text;
      else throw InputError({el.file()->path, n.element->line()}, "description", "expected plain text only");
    }
    // collapse whitespace runs
    std::string out;
    bool space = false;
    for (char ch : trim(text)) {
      if (std::isspace(static_cast<unsigned char>(ch))) { space = true; continue; }
      if (space && !out.empty()) out += ' ';
      space = false;
      out += ch;
    }
    spec_.description = out;
  }

  void param(Elem& el) {
    Val n = el.req("name");
    if (!valid_param_name(n.text))
      el.fail(n, fmt::format("'{}' is not a parameter name (letters, digits, '_' and '.', "
                             "starting with a letter or '_')", n.text));
    if (is_setting_name(n.text))
      el.fail(n, fmt::format("'{}': names starting with 'physics.', 'log.' or 'camera.' are the built-in settings "
                             "(--set physics.dt=...), not parameters", n.text));
    auto existing = spec_.params.find(n.text);
    if (existing != spec_.params.end())
      el.fail(n, fmt::format("parameter '{}' is declared twice (first at {}:{})", n.text,
                             existing->second.loc.file, existing->second.loc.line));
    SceneParam p;
    p.name = n.text;
    Val v = el.req("value");
    p.value = v.text;
    p.unit = el.str("unit", "");
    p.doc = el.str("doc", "");
    p.loc = el.loc();
    el.finish();
    no_children(el);
    auto o = opt_.overrides.find(p.name);
    if (o != opt_.overrides.end()) {
      p.value = subst(o->second, p.loc, "param", "value");
      p.overridden = true;
    }
    spec_.params[p.name] = p;
  }

  void physics(Elem& el) {
    if (have_physics_) el.fail("a second <physics>; give the settings in one");
    have_physics_ = true;
    PhysicsSpec& ph = spec_.physics;
    ph.loc = el.loc();
    el.set_overrides(&physics_set_);
    ph.dt = el.positive("dt", ph.dt);
    ph.duration = el.positive("duration", ph.duration);
    ph.gravity = el.vec3("gravity", ph.gravity);
    if (auto s = el.get("seed")) ph.seed = el.unsigned_integer(*s);
    ph.integrator = Integrator(el.choice("integrator", {"auto", "rk4", "dopri5", "bullet"}, 0));
    ph.rtol = el.positive("rtol", ph.rtol);
    ph.atol = el.positive("atol", ph.atol);
    ph.max_coordinate_velocity = el.positive("max_coordinate_velocity", ph.max_coordinate_velocity);
    ph.velocity_clamp_fails = el.choice("on_velocity_clamp", {"event", "fail"}, 0) == 1;
    ph.broadphase_margin = el.positive("broadphase_margin", ph.broadphase_margin);
    ph.broadphase = el.choice("broadphase", {"tree", "sweep"}, 0) == 0 ? Broadphase::Tree : Broadphase::Sweep;
    if (el.has("broadphase_extent") && ph.broadphase != Broadphase::Sweep)
      el.fail(*el.get("broadphase_extent"), "needs broadphase=\"sweep\"");
    ph.broadphase_extent = el.positive("broadphase_extent", ph.broadphase_extent);
    if (const long it = el.positive_integer("solver_iterations", ph.solver_iterations); it > 100000)
      el.fail(*el.get("solver_iterations"), fmt::format("expected at most 100000 iterations, got {}", it));
    else
      ph.solver_iterations = int(it);
    if (el.has("plant")) {
      plant_given_ = true;
      plant_loc_ = el.get("plant")->loc;
      ph.plant = el.choice("plant", {"bullet", "analytic"}, 0) == 0 ? PlantKind::Bullet : PlantKind::Analytic;
    }
    check_settings_known(el, physics_set_);
    el.finish();
    no_children(el);
  }

  // ------------------------------------------------------------ multibody trees
  InertialSpec inertial(Elem& el) {
    InertialSpec in;
    in.loc = el.loc();
    Val m = el.req("mass");
    in.mass = el.number(m);
    if (!(in.mass > 0.0)) el.fail(m, fmt::format("mass must be > 0 kg, got {}", m.text));
    in.com = el.vec3("com", Vec3::Zero());
    auto full = el.get("inertia");
    auto diag = el.get("diag");
    if (full && diag) el.fail(*diag, "give either inertia or diag, not both");
    if (!full && !diag) el.fail("missing attribute 'inertia' (ixx ixy ixz iyy iyz izz) or 'diag' (ixx iyy izz)");
    Val src = full ? *full : *diag;
    if (diag) {
      auto d = el.numbers(*diag, 3);
      in.inertia = Vec3(d[0], d[1], d[2]).asDiagonal();
    } else {
      auto n = el.numbers(*full, -1);
      if (n.size() == 6) {
        in.inertia << n[0], n[1], n[2], n[1], n[3], n[4], n[2], n[4], n[5];
      } else if (n.size() == 9) {
        in.inertia << n[0], n[1], n[2], n[3], n[4], n[5], n[6], n[7], n[8];
      } else {
        el.fail(src, fmt::format("expected 6 numbers (ixx ixy ixz iyy iyz izz) or 9 (row-major), got {}", n.size()));
      }
    }
    if (const InertiaCheck c = check_inertia(in.inertia); !c.ok) el.fail(src, c.why);
    el.finish();
    no_children(el);
    return in;
  }

  GeometrySpec geometry(Elem& el, bool collision) {
    GeometrySpec g;
    g.loc = el.loc();
    static const std::vector<std::string> types{"box", "sphere", "cylinder", "capsule", "mesh"};
    int t = el.choice("type", types, -1);
    g.kind = GeometrySpec::Kind(t);
    const std::string& tn = types[size_t(t)];
    auto only = [&](const std::string& attr, bool applies) {
      if (!applies) el.forbid(attr, fmt::format("does not apply to type '{}'", tn));
    };
    using K = GeometrySpec::Kind;
    only("size", g.kind == K::Box);
    only("radius", g.kind == K::Sphere || g.kind == K::Cylinder || g.kind == K::Capsule);
    only("length", g.kind == K::Cylinder || g.kind == K::Capsule);
    only("file", g.kind == K::Mesh);
    only("scale", g.kind == K::Mesh);
    if (collision) only("convex_hull", g.kind == K::Mesh);
    if (g.kind == K::Box) {
      if (auto v = el.get("size")) {
        auto n = el.numbers(*v, 3);
        for (double x : n) if (!(x > 0.0)) el.fail(*v, fmt::format("expected 3 numbers > 0, got '{}'", v->text));
        g.size = Vec3(n[0], n[1], n[2]);
      }
    }
    if (el.has("radius")) g.radius = el.positive("radius", g.radius);
    if (el.has("length")) g.length = el.positive("length", g.length);
    if (g.kind == K::Mesh) {
      Val f = el.req("file");
      g.mesh = resolve(el, f, kMaxMeshFileBytes).real;
      if (auto v = el.get("scale")) {
        auto n = el.numbers(*v, 3);
        for (double x : n) if (!(x > 0.0)) el.fail(*v, fmt::format("expected 3 numbers > 0, got '{}'", v->text));
        g.scale = Vec3(n[0], n[1], n[2]);
      }
      if (collision) g.convex_hull = el.boolean("convex_hull", false);
    }
    g.origin = el.pose();
    g.rgba = el.rgba("rgba", g.rgba, &g.rgba_set);
    el.finish();
    no_children(el);
    return g;
  }

  JointSpec joint(Elem& el, const std::string& link_name) {
    JointSpec j;
    j.loc = el.loc();
    static const std::vector<std::string> types{"revolute", "prismatic", "spherical", "fixed"};
    int t = el.choice("type", types, -1);
    j.type = JointType(t);
    const std::string& tn = types[size_t(t)];
    j.name = el.name_of("name", link_name);
    auto only = [&](const std::string& attr, bool applies) {
      if (!applies) el.forbid(attr, fmt::format("does not apply to a {} joint", tn));
    };
    bool one_dof = j.type == JointType::Revolute || j.type == JointType::Prismatic;
    bool moving = j.type != JointType::Fixed;
    for (const char* a : {"axis", "lower", "upper", "q0", "qd0", "restitution", "stiffness", "spring_ref",
                          "effort_limit", "velocity_limit"})
      only(a, one_dof);
    only("armature", moving);
    for (const char* a : {"quat0", "w0"}) only(a, j.type == JointType::Spherical);
    for (const char* a : {"viscous", "coulomb", "actuated"}) only(a, moving);
    j.origin = el.pose();
    if (auto v = el.get("axis")) {
      auto n = el.numbers(*v, 3);
      Vec3 a(n[0], n[1], n[2]);
      if (!(a.norm() > 1e-12)) el.fail(*v, "the joint axis has zero length");
      j.axis = a.normalized();
    }
    auto lo = el.get("lower");
    auto hi = el.get("upper");
    if (lo.has_value() != hi.has_value())
      el.fail(lo ? *lo : *hi, "give both lower and upper, or neither");
    if (lo) {
      j.limited = true;
      j.lower = el.number(*lo);
      j.upper = el.number(*hi);
      if (j.lower > j.upper) el.fail(*hi, fmt::format("upper ({}) is below lower ({})", hi->text, lo->text));
    }
    j.viscous = el.non_negative("viscous", 0.0);
    j.coulomb = el.non_negative("coulomb", 0.0);
    if (auto v = el.get("restitution")) {
      if (!j.limited) el.fail(*v, "restitution applies to a joint with lower and upper stops");
      j.restitution = el.number(*v);
      if (!(j.restitution >= 0.0 && j.restitution <= 1.0))
        el.fail(*v, fmt::format("expected a number in [0, 1], got '{}'", v->text));
    }
    j.stiffness = el.non_negative("stiffness", 0.0);
    j.spring_ref = el.number("spring_ref", 0.0);
    j.armature = el.non_negative("armature", 0.0);
    j.effort_limit = el.non_negative("effort_limit", 0.0);
    j.velocity_limit = el.non_negative("velocity_limit", 0.0);
    j.q0 = el.number("q0", 0.0);
    j.qd0 = el.number("qd0", 0.0);
    if (auto v = el.get("quat0")) j.q0_spherical = el.quat(*v);
    j.w0_spherical = el.vec3("w0", Vec3::Zero());
    if (j.limited && (j.q0 < j.lower || j.q0 > j.upper))
      el.fail(*el.get("q0"), fmt::format("q0 = {} is outside [lower, upper] = [{}, {}]", j.q0, j.lower, j.upper));
    j.actuated = moving && el.boolean("actuated", true);
    el.finish();
    no_children(el);
    return j;
  }

  struct PendingParent {
    size_t link;
    std::string parent;
    SourceLoc loc;
  };

  struct BodyCtx {
    MultibodySpec mb;
    bool have_base = false, base_inertial = false;
    std::vector<PendingParent> pending;
    std::map<std::string, SourceLoc> joint_names;
  };

  void base(Elem& el, BodyCtx& b) {
    if (b.have_base) el.fail("a second <base> in this multibody");
    b.have_base = true;
    MultibodySpec& mb = b.mb;
    mb.base_pose = el.pose();
    if (mb.fixed_base) {
      el.forbid("velocity", "a fixed base does not move (use base=\"floating\")");
      el.forbid("angular_velocity", "a fixed base does not move (use base=\"floating\")");
    }
    mb.base_linear_velocity = el.vec3("velocity", Vec3::Zero());
    mb.base_angular_velocity = el.vec3("angular_velocity", Vec3::Zero());
    el.finish();
    for_children(el, [&](const XElem* c, const File* f) {
      Elem ce(*this, c, f);
      if (ce.tag() == "inertial") {
        if (b.base_inertial) ce.fail("a second <inertial> in <base>");
        b.base_inertial = true;
        mb.base_inertial = inertial(ce);
      } else if (ce.tag() == "visual") {
        mb.base_visuals.push_back(geometry(ce, false));
      } else if (ce.tag() == "collision") {
        mb.base_collisions.push_back(geometry(ce, true));
      } else if (is_element_kind(ce.tag())) {
        spec_.elements.push_back(element(ce, mb.name, "base", true, 0));
      } else {
        std::vector<std::string> exp{"inertial", "visual", "collision"};
        for (const auto& k : element_kinds()) exp.push_back(k);
        unknown_child(c, f, "base", exp);
      }
    });
  }

  void link(Elem& el, BodyCtx& b) {
    LinkSpec l;
    l.loc = el.loc();
    l.name = el.name_of("name", std::nullopt);
    Val nameval = *el.get("name");
    if (l.name == "base") el.fail(nameval, "'base' is reserved for the multibody's base");
    if (b.mb.link_index(l.name) != -2)
      el.fail(nameval, fmt::format("a second link named '{}' in multibody '{}' (first at line {})", l.name,
                                   b.mb.name, b.mb.links[size_t(b.mb.link_index(l.name))].loc.line));
    auto parent = el.get("parent");
    std::string pname = parent ? parent->text : "base";
    int pi = b.mb.link_index(pname);
    l.parent = pi;
    el.finish();
    bool have_joint = false, have_inertial = false;
    std::vector<ElementSpec> nested;
    for_children(el, [&](const XElem* c, const File* f) {
      Elem ce(*this, c, f);
      if (ce.tag() == "joint") {
        if (have_joint) ce.fail(fmt::format("a second <joint> in link '{}' (one joint per link)", l.name));
        have_joint = true;
        l.joint = joint(ce, l.name);
        auto it = b.joint_names.find(l.joint.name);
        if (it != b.joint_names.end())
          ce.fail(fmt::format("a second joint named '{}' in multibody '{}' (first at {}:{})", l.joint.name,
                              b.mb.name, it->second.file, it->second.line));
        b.joint_names[l.joint.name] = l.joint.loc;
      } else if (ce.tag() == "inertial") {
        if (have_inertial) ce.fail(fmt::format("a second <inertial> in link '{}'", l.name));
        have_inertial = true;
        l.inertial = inertial(ce);
      } else if (ce.tag() == "visual") {
        l.visuals.push_back(geometry(ce, false));
      } else if (ce.tag() == "collision") {
        l.collisions.push_back(geometry(ce, true));
      } else if (is_element_kind(ce.tag())) {
        nested.push_back(element(ce, b.mb.name, l.name, true, 0));
      } else {
        std::vector<std::string> exp{"joint", "inertial", "visual", "collision"};
        for (const auto& k : element_kinds()) exp.push_back(k);
        unknown_child(c, f, "link", exp);
      }
    });
    if (!have_joint) el.fail(fmt::format("link '{}' has no <joint>", l.name));
    if (!have_inertial) el.fail(fmt::format("link '{}' has no <inertial> (mass, inertia)", l.name));
    if (pi == -2) b.pending.push_back({b.mb.links.size(), pname, parent->loc});
    b.mb.links.push_back(std::move(l));
    for (auto& e : nested) spec_.elements.push_back(std::move(e));
  }

  // <multibody name="arm" urdf="arm.urdf" [base="fixed|floating"] [collisions="true"]
  // [pos=... rpy|quat=...]/> (or mjcf="model.xml" [root="body"]): the importer builds the
  // tree; the model file and every file it read join the scene's files and hashes.
  void imported_multibody(Elem& el) {
    auto u = el.get("urdf");
    auto m = el.get("mjcf");
    if (u && m) el.fail(*m, "give either urdf or mjcf, not both");
    const Val v = u ? *u : *m;
    ModelImportRequest rq;
    rq.format = u ? "urdf" : "mjcf";
    rq.loc = el.loc();
    rq.name = el.name_of("name", std::nullopt);
    check_body_name(el, *el.get("name"));
    if (el.has("base")) rq.fixed_base = el.choice("base", {"fixed", "floating"}, 0) == 0;
    rq.collisions = el.boolean("collisions", false);
    if (m) {
      rq.root = el.str("root", "");
      if (auto k = el.get("key")) {
        if (trim(k->text).empty()) el.fail(*k, "expected a keyframe's name (or index)");
        rq.key = k->text;
        rq.key_loc = k->loc;
      }
      rq.world = el.boolean("world", true);
    } else {
      el.forbid("root", "applies to mjcf models only");
      el.forbid("key", "applies to mjcf models only (keyframes are MJCF's)");
      el.forbid("world", "applies to mjcf models only");
    }
    const Pose place = el.pose();
    const auto q0 = el.get("q0"), qd0 = el.get("qd0");
    const auto velocity = el.get("velocity"), angular_velocity = el.get("angular_velocity");
    rq.file = resolve(el, v, kMaxModelFileBytes).shown;
    rq.package_path = opt_.package_path;
    if (allowed_set_) {
      rq.allowed_roots = roots_;
      if (rq.allowed_roots.empty()) rq.allowed_roots.push_back("/nonexistent-root");
    }
    el.finish();
    std::vector<ElementSpec> nested;
    for_children(el, [&](const XElem* c, const File* f) {
      Elem ce(*this, c, f);
      if (!is_element_kind(ce.tag())) unknown_child(c, f, "multibody (imported)", element_kinds());
      nested.push_back(element(ce, rq.name, "", true, 0));
    });
    if (!opt_.import_model) el.fail(v, "this program was built without a model importer");
    ModelImportResult res = opt_.import_model(rq);
    res.body.name = rq.name;
    res.body.loc = rq.loc;
    res.body.base_pose = place * res.body.base_pose;
    res.body.base_linear_velocity = place.q * res.body.base_linear_velocity;  // world frame; angular: base axes
    set_initial_state(el, res.body, q0, qd0);
    if (velocity || angular_velocity) {
      const Val& v = velocity ? *velocity : *angular_velocity;
      if (res.body.fixed_base)
        el.fail(v, fmt::format("multibody '{}' has a fixed base, which does not move (use base=\"floating\")", rq.name));
      if (velocity) res.body.base_linear_velocity = el.vec3("velocity", Vec3::Zero());
      if (angular_velocity) res.body.base_angular_velocity = el.vec3("angular_velocity", Vec3::Zero());
    }
    // the world body's geoms of an MJCF model (a floor, walls), placed with the model
    for (GeometrySpec g : res.world_collisions) {
      g.origin = place * g.origin;
      spec_.statics.push_back(std::move(g));
    }
    for (GeometrySpec g : res.world_visuals) {
      g.origin = place * g.origin;
      spec_.static_visuals.push_back(std::move(g));
    }
    for (size_t k = 0; k < res.record.files.size(); ++k) {
      const std::string& file = res.record.files[k];
      if (k < res.record.file_hashes.size()) {  // the bytes the importer read, hashed as it read them
        spec_.files.push_back(file);
        spec_.file_hashes.push_back(res.record.file_hashes[k]);
        continue;
      }
      std::string bytes;
      if (!read_bytes(file, bytes)) el.fail(v, fmt::format("cannot read '{}' (imported by the model)", file));
      add_file(file, bytes);
    }
    spec_.imports.push_back(std::move(res.record));
    spec_.bodies.push_back(std::move(res.body));
    for (auto& e : nested) spec_.elements.push_back(std::move(e));
  }

  void multibody(Elem& el) {
    if (el.has("urdf") || el.has("mjcf")) return imported_multibody(el);
    BodyCtx b;
    b.mb.loc = el.loc();
    b.mb.name = el.name_of("name", std::nullopt);
    check_body_name(el, *el.get("name"));
    b.mb.fixed_base = el.choice("base", {"fixed", "floating"}, 0) == 0;
    const auto q0 = el.get("q0"), qd0 = el.get("qd0");
    el.finish();
    std::function<void(const XElem*, const File*)> child = [&](const XElem* c, const File* f) {
      Elem ce(*this, c, f);
      if (ce.tag() == "base") return base(ce, b);
      if (ce.tag() == "link") return link(ce, b);
      if (ce.tag() == "include") return include(ce, child);
      if (is_element_kind(ce.tag())) {
        spec_.elements.push_back(element(ce, b.mb.name, "", true, 0));
        return;
      }
      std::vector<std::string> exp{"base", "link", "include"};
      for (const auto& k : element_kinds()) exp.push_back(k);
      unknown_child(c, f, "multibody", exp);
    };
    for_children(el, child);
    for (const auto& p : b.pending) {
      int later = b.mb.link_index(p.parent);
      const LinkSpec& l = b.mb.links[p.link];
      if (later >= 0)
        throw InputError(p.loc, "link",
                         fmt::format("attribute 'parent': link '{}' names parent '{}', which is declared "
                                     "later (line {}); declare parents before their children",
                                     l.name, p.parent, b.mb.links[size_t(later)].loc.line));
      throw InputError(p.loc, "link",
                       fmt::format("attribute 'parent': link '{}' names parent '{}', which is not a link "
                                   "of multibody '{}' (nor 'base')", l.name, p.parent, b.mb.name));
    }
    if (!b.mb.fixed_base && !b.base_inertial)
      el.fail(fmt::format("multibody '{}' has a floating base but no <base><inertial .../></base>", b.mb.name));
    set_initial_state(el, b.mb, q0, qd0);
    spec_.bodies.push_back(std::move(b.mb));
  }

  // q0="joint:value ..." and qd0="..." of a <multibody> (engine/spec/initial_state.h),
  // over what its joints say.
  void set_initial_state(Elem& el, MultibodySpec& mb, const std::optional<Val>& q0, const std::optional<Val>& qd0) {
    (void)el;
    for (const auto* v : {&q0, &qd0}) {
      if (!*v) continue;
      const Val& val = **v;
      const std::vector<JointValue> jv = parse_joint_values(val.text, val.loc, "multibody", val.attr);
      set_joint_values({&mb}, jv, v == &qd0, val.loc, "multibody", val.attr);
    }
  }

  void check_body_name(Elem& el, const Val& v) {
    auto it = body_names_.find(v.text);
    if (it != body_names_.end())
      el.fail(v, fmt::format("a second body named '{}' (first at {}:{})", v.text, it->second.file, it->second.line));
    body_names_[v.text] = el.loc();
  }

  void ground(Elem& el) {
    GeometrySpec g;
    g.kind = GeometrySpec::Kind::Plane;
    g.loc = el.loc();
    g.origin.p.z() = el.number("height", 0.0);
    g.rgba = el.rgba("rgba", g.rgba, &g.rgba_set);
    el.finish();
    no_children(el);
    spec_.statics.push_back(g);
  }

  // ------------------------------------------------------------ parameters of elements
  // <param name value/> children and extra attributes into a ParamMap.
  void add_param(Elem& el, ParamMap& pm, const Val& name_or_attr, const std::string& name, ParamValue v) {
    if (pm.has(name))
      el.fail(name_or_attr, fmt::format("parameter '{}' is given twice (first at line {})", name, pm.loc_of(name).line));
    pm.set(name, std::move(v));
  }

  void rest_to_params(Elem& el, ParamMap& pm) {
    for (const Val& v : el.rest()) add_param(el, pm, v, v.attr, ParamValue{v.text, v.loc});
  }

  void param_child(Elem& ce, ParamMap& pm) {
    Val n = ce.req("name");
    if (!valid_param_name(n.text)) ce.fail(n, fmt::format("'{}' is not a parameter name", n.text));
    Val v = ce.req("value");
    ce.finish();
    no_children(ce);
    add_param(ce, pm, n, n.text, ParamValue{v.text, v.loc});
  }

  void analytic(Elem& el) {
    if (spec_.analytic) el.fail("a second <analytic> plant (one per scene)");
    AnalyticSpec a;
    a.loc = el.loc();
    a.model = el.req("model").text;
    if (el.has("name")) {
      a.name = el.name_of("name", std::nullopt);
      check_body_name(el, *el.get("name"));
    } else {
      Val v{"name", a.name, a.name, el.loc()};
      check_body_name(el, v);
    }
    a.params = ParamMap("analytic", el.loc());
    rest_to_params(el, a.params);
    el.finish();
    for_children(el, [&](const XElem* c, const File* f) {
      Elem ce(*this, c, f);
      if (ce.tag() != "param") unknown_child(c, f, "analytic", {"param"});
      param_child(ce, a.params);
    });
    spec_.analytic = std::move(a);
  }

  // ------------------------------------------------------------ loads
  TimeFunction time_function(Elem& el, int size) {
    TimeFunction tf;
    tf.loc = el.loc();
    auto check_size = [&](const Val& v, const VecX& x) {
      if (int(x.size()) != size)
        el.fail(v, fmt::format("expected {} number{} for this load, got {}", size, size == 1 ? "" : "s", x.size()));
    };
    if (el.tag() == "constant") {
      tf.kind = TimeFunction::Kind::Constant;
      Val v = el.req("value");
      tf.offset = el.vecx(v);
      check_size(v, tf.offset);
      el.finish();
      no_children(el);
    } else if (el.tag() == "sine") {
      tf.kind = TimeFunction::Kind::Sine;
      Val a = el.req("amplitude");
      tf.amplitude = el.vecx(a);
      check_size(a, tf.amplitude);
      if (auto o = el.get("offset")) {
        tf.offset = el.vecx(*o);
        check_size(*o, tf.offset);
      } else {
        tf.offset = VecX::Zero(size);
      }
      tf.frequency = el.non_negative("frequency", 0.0);
      tf.phase = el.number("phase", 0.0);
      el.finish();
      no_children(el);
    } else {  // table
      tf.kind = TimeFunction::Kind::Table;
      el.finish();
      for_children(el, [&](const XElem* c, const File* f) {
        Elem re(*this, c, f);
        if (re.tag() != "row") unknown_child(c, f, "table", {"row"});
        Val t = re.req("t");
        double time = re.number(t);
        if (!tf.times.empty() && !(time > tf.times.back()))
          re.fail(t, fmt::format("times must be strictly increasing ({} after {})", t.text, tf.times.back()));
        Val v = re.req("value");
        VecX x = re.vecx(v);
        if (int(x.size()) != size)
          re.fail(v, fmt::format("expected {} number{} for this load, got {}", size, size == 1 ? "" : "s", x.size()));
        re.finish();
        no_children(re);
        tf.times.push_back(time);
        tf.values.push_back(x);
      });
      if (tf.times.empty()) el.fail("a <table> needs at least one <row t=\"...\" value=\"...\"/>");
    }
    return tf;
  }

  void load(Elem& el) {
    LoadSpec l;
    l.loc = el.loc();
    l.name = el.name_of("name", fmt::format("load{}", spec_.loads.size()));
    static const std::vector<std::string> types{"joint_torque", "torque", "force"};
    int t = el.choice("type", types, -1);
    l.kind = t == 0 ? LoadSpec::Kind::JointTorque : t == 1 ? LoadSpec::Kind::Torque : LoadSpec::Kind::Force;
    bool jt = l.kind == LoadSpec::Kind::JointTorque;
    if (jt) {
      el.forbid("frame", "does not apply to a joint_torque load");
      el.forbid("point", "does not apply to a joint_torque load");
    }
    if (l.kind == LoadSpec::Kind::Torque) el.forbid("point", "a torque has no application point");
    l.body = el.str("body", "");
    l.link = el.str("link", "");
    if (jt && (l.link.empty() || l.link == "base")) {
      auto v = el.get("link");
      if (v) el.fail(*v, "a joint_torque load needs the link whose joint it drives");
      el.fail("missing attribute 'link' (the link whose joint the torque drives)");
    }
    if (!jt) l.frame = el.choice("frame", {"world", "body"}, 0) == 0 ? LoadSpec::Frame::World : LoadSpec::Frame::Body;
    l.point = el.vec3("point", Vec3::Zero());
    el.finish();
    bool have = false;
    for_children(el, [&](const XElem* c, const File* f) {
      Elem ce(*this, c, f);
      if (ce.tag() != "constant" && ce.tag() != "sine" && ce.tag() != "table")
        unknown_child(c, f, "load", {"constant", "sine", "table"});
      if (have) ce.fail("a load takes exactly one of <constant>, <sine>, <table>");
      have = true;
      l.f = time_function(ce, jt ? 1 : 3);
    });
    if (!have) el.fail("missing the load's function of time: <constant>, <sine> or <table>");
    refs_.push_back({"load", l.body, l.link, l.loc, jt});
    spec_.loads.push_back(std::move(l));
  }

  void plugin(Elem& el) {
    PluginSpec p;
    p.loc = el.loc();
    Val v = el.req("library");
    p.path = resolve(el, v, std::numeric_limits<std::uintmax_t>::max(), /*search=*/false).real;  // a plugin library is the scene's own
    el.finish();
    no_children(el);
    spec_.plugins.push_back(p);
  }

  void controller(Elem& el) {
    ControllerSpec c;
    c.loc = el.loc();
    Val n = el.req("name");
    c.name = el.name_of("name", std::nullopt);
    for (const auto& o : spec_.controllers)
      if (o.name == c.name)
        el.fail(n, fmt::format("a second controller named '{}' (first at {}:{})", c.name, o.loc.file, o.loc.line));
    c.type = el.req("type").text;
    c.body = el.str("body", "");
    if (auto p = el.get("period")) {
      c.period = el.number(*p);
      if (c.period < 0.0) el.fail(*p, fmt::format("expected a period >= 0 s, got {}", p->text));
      period_loc_.push_back(p->loc);
    } else {
      period_loc_.push_back(c.loc);
    }
    c.params = ParamMap("controller", c.loc);
    rest_to_params(el, c.params);
    el.finish();
    for_children(el, [&](const XElem* ch, const File* f) {
      Elem ce(*this, ch, f);
      if (ce.tag() != "param") unknown_child(ch, f, "controller", {"param"});
      param_child(ce, c.params);
    });
    if (!c.body.empty()) refs_.push_back({"controller", c.body, "", c.loc});
    spec_.controllers.push_back(std::move(c));
  }

  void log(Elem& el) {
    if (have_log_) el.fail("a second <log>; give the settings in one");
    have_log_ = true;
    spec_.log.loc = el.loc();
    el.set_overrides(&log_set_);
    spec_.log.decimation = el.positive_integer("decimation", 1);
    if (auto v = el.get("rate")) {
      if (el.has("decimation")) el.fail(*v, "give either rate [Hz] or decimation [steps], not both");
      spec_.log.rate = el.positive("rate", 0.0);
    }
    if (auto v = el.get("format")) {
      spec_.log.formats = split_words(v->text);
      if (spec_.log.formats.empty()) el.fail(*v, "expected csv, hdf5 or \"csv hdf5\"");
      for (std::size_t i = 0; i < spec_.log.formats.size(); ++i) {
        const std::string& f = spec_.log.formats[i];
        if (f != "csv" && f != "hdf5") el.fail(*v, fmt::format("unknown log format '{}' (expected csv, hdf5 or both)", f));
        for (std::size_t j = 0; j < i; ++j)
          if (spec_.log.formats[j] == f) el.fail(*v, fmt::format("log format '{}' given twice", f));
      }
    }
    if (auto v = el.get("channels")) {
      spec_.log.channels = split_words(v->text);
      if (spec_.log.channels.empty()) el.fail(*v, "expected channel patterns, e.g. \"arm.* ctl.*\"");
    }
    check_settings_known(el, log_set_);
    el.finish();
    no_children(el);
  }

  void camera(Elem& el) {
    CameraSpec c;
    c.loc = el.loc();
    c.name = el.name_of("name", fmt::format("camera{}", spec_.cameras.size()));
    for (const auto& o : spec_.cameras)
      if (o.name == c.name) el.fail(fmt::format("a second camera named '{}' (first at line {})", c.name, o.loc.line));
    const auto cam_set = camera_set_.find(c.name);
    if (cam_set != camera_set_.end()) el.set_overrides(&cam_set->second);
    c.mode = CameraSpec::Mode(el.choice("mode", {"fixed", "look_at", "follow"}, 0));
    c.width = int(el.positive_integer("width", c.width));
    c.height = int(el.positive_integer("height", c.height));
    if (c.width < kMinImageSide || c.height < kMinImageSide || c.width > kMaxImageSide || c.height > kMaxImageSide)
      el.fail(fmt::format("size {}x{}: width and height must be {} to {} px", c.width, c.height, kMinImageSide,
                          kMaxImageSide));
    c.period = el.positive("period", c.period);
    if (auto v = el.get("fovy")) {
      c.fovy = el.number(*v);
      if (!(c.fovy > 0.0 && c.fovy < kMaxFovy))
        el.fail(*v, fmt::format("expected a field of view in (0, {}) rad, got {}", kMaxFovy, v->text));
    }
    c.eye = el.vec3("eye", c.eye);
    c.target = el.vec3("target", c.target);
    if (auto v = el.get("up")) {
      c.up = el.vec3("up", c.up);
      if (!(c.up.norm() > 1e-12)) el.fail(*v, "the up vector has zero length");
      c.up.normalize();
    }
    c.body = el.str("body", "");
    c.link = el.str("link", "");
    c.track = CameraSpec::Track(el.choice("track", {"origin", "com"}, 0));
    if (auto v = el.get("fit")) {
      c.fit = el.number(*v);
      if (!(c.fit > 0.0 && c.fit <= 1.0)) el.fail(*v, fmt::format("expected a fraction of the image height in (0, 1], got {}", v->text));
    }
    if (c.mode == CameraSpec::Mode::Fixed) {
      el.forbid("track", "a fixed camera tracks nothing; use mode=\"look_at\" or \"follow\"");
      el.forbid("fit", "a fixed camera frames nothing; use mode=\"look_at\" or \"follow\"");
    }
    if (c.mode != CameraSpec::Mode::Fixed && c.body.empty())
      el.fail("missing attribute 'body' (the body a look_at or follow camera tracks)");
    if (c.mode == CameraSpec::Mode::Fixed && !c.body.empty())
      el.fail(*el.get("body"), "a fixed camera looks at 'target'; use mode=\"look_at\" or \"follow\" to track a body");
    c.background = el.rgba("background", c.background);
    c.depth = el.boolean("depth", false);
    c.segmentation = el.boolean("segmentation", false);
    c.video = el.boolean("video", false);
    if (cam_set != camera_set_.end()) check_settings_known(el, cam_set->second);
    el.finish();
    c.overlays = ParamMap("camera", c.loc);
    for_children(el, [&](const XElem* ch, const File* f) {
      Elem ce(*this, ch, f);
      if (ce.tag() != "overlay") unknown_child(ch, f, "camera", {"overlay"});
      Val n = ce.req("name");
      Val v = ce.req("value");
      ce.finish();
      no_children(ce);
      add_param(ce, c.overlays, n, n.text, ParamValue{v.text, v.loc});
    });
    if (!c.body.empty()) refs_.push_back({"camera", c.body, c.link, c.loc});
    spec_.cameras.push_back(std::move(c));
  }

  void plot(Elem& el) {
    PlotSpec p;
    p.loc = el.loc();
    p.name = el.name_of("name", std::nullopt);
    for (const auto& o : spec_.plots)
      if (o.name == p.name) el.fail(fmt::format("a second plot named '{}' (first at line {})", p.name, o.loc.line));
    p.title = el.str("title", p.name);
    Val ch = el.req("channels");
    p.channels = split_words(ch.text);
    if (p.channels.empty()) el.fail(ch, "expected channel names or patterns");
    p.x = el.str("x", "time");
    if (trim(p.x).empty()) el.fail(*el.get("x"), "expected a channel name");
    p.ylabel = el.str("ylabel", "");
    p.width = int(el.positive_integer("width", p.width));
    p.height = int(el.positive_integer("height", p.height));
    if (p.width > 16384 || p.height > 16384) el.fail("width and height must be at most 16384 px");
    p.ylog = el.choice("yscale", {"linear", "log"}, 0) == 1;
    for (auto [attr, range] : {std::pair{"xlim", &p.xlim}, std::pair{"ylim", &p.ylim}, std::pair{"window", &p.window}}) {
      if (auto v = el.get(attr)) {
        *range = el.numbers(*v, 2);
        if (!((*range)[0] < (*range)[1])) el.fail(*v, fmt::format("expected low < high, got '{}'", v->text));
      }
    }
    if (p.ylog && !p.ylim.empty() && !(p.ylim[0] > 0)) el.fail(*el.get("ylim"), "a log scale needs ylim > 0");
    if (auto v = el.get("labels")) p.labels = split_bars(v->text);  // "a|b|c": labels may hold spaces and any UTF-8
    if (auto v = el.get("units")) {  // "rad|rad/s": units may hold spaces ("N m")
      p.units = split_bars(v->text);
      for (const auto& u : p.units)
        if (u.empty()) el.fail(*v, fmt::format("expected units separated by '|', got '{}'", v->text));
    }
    el.finish();
    no_children(el);
    spec_.plots.push_back(std::move(p));
  }

  // ------------------------------------------------------------ effectors, sensors, ...
  ElementSpec element(Elem& el, const std::string& body, const std::string& link, bool implied, int depth) {
    if (depth > kMaxElementDepth) el.fail(fmt::format("elements nested deeper than {}", kMaxElementDepth));
    ElementSpec e;
    e.kind = el.tag();
    e.loc = el.loc();
    e.name = el.has("name") ? el.name_of("name", std::nullopt) : "";
    e.body = body;
    e.link = link == "base" ? "" : link;
    if (auto v = el.get("body")) {
      if (implied && v->text != body)
        el.fail(*v, fmt::format("this element sits inside body '{}' and cannot name body '{}'", body, v->text));
      e.body = v->text;
    }
    if (auto v = el.get("link")) {
      if (implied && !link.empty() && v->text != link)
        el.fail(*v, fmt::format("this element sits inside link '{}' and cannot name link '{}'", link, v->text));
      e.link = v->text == "base" ? "" : v->text;
    }
    e.params = ParamMap(e.kind, e.loc);
    rest_to_params(el, e.params);
    el.finish();
    for_children(el, [&](const XElem* c, const File* f) {
      Elem ce(*this, c, f);
      if (ce.tag() == "param") return param_child(ce, e.params);
      const auto& children = element_child_kinds(e.kind);
      if (std::find(children.begin(), children.end(), ce.tag()) != children.end()) {
        e.children.push_back(element(ce, e.body, e.link, true, depth + 1));
        return;
      }
      std::vector<std::string> exp{"param"};
      for (const auto& k : children) exp.push_back(k);
      unknown_child(c, f, e.kind, exp);
    });
    // The kind's declarations (engine/spec/element_catalog.cc): an unknown parameter, a
    // malformed value or a missing required one is an error at its line, for `check` too.
    e.params.declare(element_kind(e.kind).params);
    if (!e.body.empty()) refs_.push_back({e.kind, e.body, e.link, e.loc});
    return e;
  }

  // ------------------------------------------------------------ whole-scene checks
  void finalize() {
    apply_unwritten_settings();
    for (const auto& [name, value] : opt_.overrides) {
      if (is_setting_name(name)) continue;  // applied where they belong (split_settings)
      if (spec_.params.count(name)) continue;
      std::vector<std::string> declared;
      for (const auto& [n, p] : spec_.params) declared.push_back(n);
      throw InputError({}, "param",
                       fmt::format("--set {}={}: the scene declares no parameter '{}' ({}; the built-in settings "
                                   "are physics.ATTRIBUTE, log.ATTRIBUTE and camera.NAME.ATTRIBUTE)",
                                   name, value, name,
                                   declared.empty() ? std::string("it declares none")
                                                    : "declared: " + join(declared)));
    }
    PhysicsSpec& ph = spec_.physics;
    if (spec_.bodies.empty() && !spec_.analytic)
      throw InputError(root_loc_, "tvsim", "the scene has nothing to simulate: add a <multibody> or an <analytic> plant");
    if (!(ph.duration / ph.dt <= kMaxSteps))
      throw InputError(ph.loc, "physics", fmt::format("duration / dt = {:.3g} steps; at most {:.0e} are allowed",
                                                      ph.duration / ph.dt, kMaxSteps));
    // At least one whole step (dt above the duration, dt = 1e308 or a duration of 1e-300 s
    // would end before it starts).
    if (!(ph.dt <= ph.duration) || step_count(ph.duration, ph.dt) < 1)
      throw InputError(ph.loc, "physics",
                       fmt::format("the time step dt = {} s is longer than the duration {} s: the run would take no "
                                   "whole step", ph.dt, ph.duration));
    if (spec_.analytic) {
      // A scene may hold both twins: plant="bullet" runs its multibodies and ignores the
      // <analytic> element; without plant= the analytic plant runs.
      if (plant_given_ && ph.plant == PlantKind::Bullet) {
        if (spec_.bodies.empty())
          throw InputError(plant_loc_, "physics", "attribute 'plant': 'bullet', but the scene has no <multibody>");
      } else {
        ph.plant = PlantKind::Analytic;
      }
    } else if (ph.plant == PlantKind::Analytic) {
      throw InputError(plant_loc_, "physics", "attribute 'plant': 'analytic' needs an <analytic model=\"...\"> element");
    }
    for (const MultibodySpec& b : spec_.bodies) check_joint_dofs(b, b.loc, "multibody");
    for (size_t i = 0; i < spec_.controllers.size(); ++i) {
      const ControllerSpec& c = spec_.controllers[i];
      controller_period_steps(c.period, ph.dt, period_loc_[i]);
    }
    // loads without a body act on the only multibody
    for (size_t i = 0; i < spec_.loads.size(); ++i) {
      LoadSpec& l = spec_.loads[i];
      if (!l.body.empty()) continue;
      if (spec_.bodies.size() == 1 && !spec_.analytic) {
        l.body = spec_.bodies.front().name;
        for (auto& r : refs_) if (r.tag == "load" && r.loc.line == l.loc.line && r.loc.file == l.loc.file) r.body = l.body;
      } else if (!(spec_.bodies.empty() && spec_.analytic)) {
        throw InputError(l.loc, "load", "missing attribute 'body' (the scene has several bodies)");
      } else {
        l.body = spec_.analytic->name;
      }
    }
    for (const auto& r : refs_) check_reference(r);
  }

  void check_reference(const Reference& r) {
    if (r.body.empty()) return;
    const MultibodySpec* mb = spec_.body(r.body);
    if (!mb) {
      // an analytic model names its own links and joints; its builder checks them
      if (spec_.analytic && spec_.analytic->name == r.body) return;
      std::vector<std::string> names;
      for (const auto& b : spec_.bodies) names.push_back(b.name);
      if (spec_.analytic) names.push_back(spec_.analytic->name);
      throw InputError(r.loc, r.tag, fmt::format("attribute 'body': no body named '{}' ({})", r.body,
                                                 names.empty() ? std::string("the scene has none")
                                                               : "bodies: " + join(names)));
    }
    int li = mb->link_index(r.link);
    if (li == -2) {
      std::vector<std::string> names{"base"};
      for (const auto& l : mb->links) names.push_back(l.name);
      throw InputError(r.loc, r.tag, fmt::format("attribute 'link': body '{}' has no link named '{}' (links: {})",
                                                 r.body, r.link, join(names)));
    }
    if (r.joint_torque) {
      const JointSpec& j = mb->links[size_t(li)].joint;
      if (j.type != JointType::Revolute && j.type != JointType::Prismatic)
        throw InputError(r.loc, r.tag, fmt::format("attribute 'link': the joint of link '{}' is not revolute or "
                                                   "prismatic; a joint_torque needs one", r.link));
    }
  }

  // ------------------------------------------------------------ --set of built-in settings
  // physics.ATTR, log.ATTR and camera.NAME.ATTR replace (or add) that attribute of the
  // element, as if the file said so: the same checks, at the element's line, the message
  // naming the --set.
  void split_settings() {
    for (const auto& [name, value] : opt_.overrides) {
      if (!is_setting_name(name)) continue;
      const std::string origin = fmt::format("--set {}={}", name, value);
      const size_t dot = name.find('.');
      const std::string group = name.substr(0, dot), rest = name.substr(dot + 1);
      xml::Fields::Override o{value, origin};
      if (group == "camera") {
        const size_t d2 = rest.find('.');
        if (d2 == std::string::npos || d2 == 0 || d2 + 1 == rest.size() || rest.find('.', d2 + 1) != std::string::npos)
          throw InputError({}, "--set", fmt::format("{}: expected camera.NAME.ATTRIBUTE (e.g. camera.main.period=0.1)", origin));
        camera_set_[rest.substr(0, d2)][rest.substr(d2 + 1)] = o;
        continue;
      }
      if (rest.empty() || rest.find('.') != std::string::npos)
        throw InputError({}, "--set", fmt::format("{}: expected {}.ATTRIBUTE (e.g. {})", origin, group,
                                                  group == "physics" ? "physics.dt=5e-4" : "log.format=hdf5"));
      (group == "physics" ? physics_set_ : log_set_)[rest] = o;
    }
    // rate and decimation exclude each other: setting one replaces the scene's other.
    for (const char* a : {"rate", "decimation"}) {
      const std::string other = std::string(a) == "rate" ? "decimation" : "rate";
      if (log_set_.count(a) && !log_set_.count(other)) log_set_[other] = {std::nullopt, log_set_[a].origin};
    }
  }

  // Every --set of this element must name an attribute its reader knows.
  void check_settings_known(Elem& el, const xml::Fields::Overrides& set) {
    for (const auto& [attr, o] : set)
      if (!el.asked(attr))
        el.fail(fmt::format("{}: <{}> has no attribute '{}' (it takes: {})", o.origin, el.tag(), attr,
                            join(el.asked_names())));
  }

  // --set physics.* and log.* on a scene without <physics> or <log>: read as an element of
  // their own (at the root's line) holding only the settings. A camera.NAME.* must name a
  // camera of the scene. The settings given are kept in the parameters (manifest.json).
  void apply_unwritten_settings() {
    const File f{spec_.file, dir_of(spec_.file)};
    auto synthetic = [&](const char* tag, const xml::Fields::Overrides& set, bool have, void (Reader::*read)(Elem&)) {
      if (have || set.empty()) return;
      const std::string text = std::string(size_t(std::max(0, root_loc_.line - 1)), '\n') + "<" + tag + "/>";
      xml::Document doc = xml::Document::parse(text, spec_.file);
      Elem el(*this, &doc.root(), &f);
      const SourceLoc keep_log = spec_.log.loc;
      (this->*read)(el);
      if (std::string(tag) == "log") spec_.log.loc = keep_log;
    };
    synthetic("physics", physics_set_, have_physics_, &Reader::physics);
    synthetic("log", log_set_, have_log_, &Reader::log);
    for (const auto& [cam, set] : camera_set_) {
      bool found = false;
      std::vector<std::string> names;
      for (const auto& c : spec_.cameras) {
        found = found || c.name == cam;
        names.push_back(c.name);
      }
      if (!found)
        throw InputError(root_loc_, "camera",
                         fmt::format("{}: the scene has no camera '{}' ({})", set.begin()->second.origin, cam,
                                     names.empty() ? std::string("it has none") : "cameras: " + join(names)));
    }
    for (const auto& [name, value] : opt_.overrides) {
      if (!is_setting_name(name)) continue;
      SceneParam p;
      p.name = name;
      p.value = value;
      p.doc = "built-in setting (--set)";
      p.loc = root_loc_;
      p.overridden = true;
      spec_.params[name] = p;
    }
  }

  const LoadOptions& opt_;
  SceneSpec spec_;
  std::vector<std::string> roots_;
  bool allowed_set_ = false;
  std::vector<std::string> stack_;  // real paths of the files being read (include cycles)
  int includes_ = 0;
  bool have_physics_ = false, have_log_ = false, have_description_ = false;
  xml::Fields::Overrides physics_set_, log_set_;               // --set physics.*, log.*
  std::map<std::string, xml::Fields::Overrides> camera_set_;  // --set camera.NAME.*
  bool plant_given_ = false;
  SourceLoc plant_loc_;
  SourceLoc root_loc_;
  xml::Fields::Substitute subst_fn_;
  std::map<std::string, SourceLoc> body_names_;
  std::vector<SourceLoc> period_loc_;
  std::vector<Reference> refs_;
};

Elem::Elem(Reader& r, const XElem* e, const File* f) : xml::Fields(*e, &r.substitute()), f_(f) {}

std::string Elem::name_of(const std::string& attr, const std::optional<std::string>& fallback) {
  auto v = get(attr);
  if (!v) {
    if (!fallback) fail(fmt::format("missing attribute '{}'", attr));
    return *fallback;
  }
  if (!valid_name(v->text))
    fail(*v, fmt::format("'{}' is not a valid name (non-empty, no spaces, none of . * ? , $ {{ }} [ ] / \\)", v->text));
  return v->text;
}

}  // namespace

SceneSpec load_scene(const std::string& path, const LoadOptions& opt) {
  Reader r(opt);
  return r.read_file(path);
}

SceneSpec parse_scene_string(const std::string& xml, const std::string& virtual_path, const LoadOptions& opt) {
  Reader r(opt);
  try {
    return r.read_text(xml, virtual_path);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    // Anything else (a filesystem error, an allocation failure) is still bad input here.
    throw InputError({virtual_path, 1}, "tvsim", fmt::format("cannot read the scene: {}", e.what()));
  }
}

std::string scene_hash(const SceneSpec& spec) {
  Sha256 h;
  h.update("tvsim-scene-v1\n");
  for (const auto& d : spec.file_hashes) {
    h.update(d);
    h.update("\n");
  }
  for (const auto& [name, p] : spec.params) {
    if (!p.overridden) continue;
    h.update("set ");
    h.update(name);
    h.update("=");
    h.update(p.value);
    h.update("\n");
  }
  return h.hex_digest();
}

}  // namespace tvsim
