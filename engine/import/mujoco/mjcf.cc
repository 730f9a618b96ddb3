// MJCF -> MultibodySpec through MuJoCo's own compiler (mj_loadXML): defaults, classes,
// includes, angle units, inertias derived from geoms (density, mass, shellinertia) and
// every other rule of the format come from MuJoCo itself; the importer reads the compiled
// mjModel. mjModel has no line numbers: a pass over the XML text (includes spliced in
// place) lists the bodies, joints, geoms, ... in MuJoCo's order, so every warning names
// the element's file and line. Mapping (scenes/README.md, "Imported models"):
//   top-level body with a free joint   a floating base
//   top-level body without joints      a fixed base
//   top-level body with other joints   a fixed, massless base at the world origin
//   body with n joints                 n links: n - 1 massless ones, the last carries the
//                                      body's inertia and geoms; link frames sit at the
//                                      joints' anchors (tvsim's joints are at a link origin)
//   hinge / slide / ball               revolute / prismatic / spherical, q = qpos - qpos0
//   damping, armature, stiffness,      viscous, armature, stiffness with spring_ref =
//   springref, frictionloss, range     springref - ref, coulomb, limits (range - ref)
//   geoms                              visuals (and collisions when asked for)
//   motor actuators on joints          the joint's torque input, effort limit from the
//                                      force or control range
//   tendons, equality constraints, other actuators, sensors, sites, cameras, lights,
//   keyframes, contact pairs           named warnings
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <mujoco/mujoco.h>

#include "tvsim/error.h"
#include "engine/import/common.h"
#include "engine/import/import.h"
#include "engine/import/mujoco/mujoco_library.h"

namespace tvsim {
namespace {

namespace fs = std::filesystem;
using namespace import_detail;
using XMLElement = xml::Element;

// ------------------------------------------------------------------ lines of the text
struct ElemLine {
  std::string file;
  int line = 0;
  std::string tag;
  SourceLoc loc() const { return {file, line}; }
};

struct BodyLines {
  ElemLine self;
  std::vector<ElemLine> joints, geoms, sites, cameras, lights;
  std::vector<int> children;  // indices into MjcfText::bodies
};

struct MjcfText {
  std::string file;
  std::vector<std::string> files;         // the model and every included file
  std::vector<BodyLines> bodies;          // index 0 = world, then pre-order as MuJoCo numbers them
  std::vector<ElemLine> tendons, actuators, sensors, equalities, keys, pairs, excludes;
  std::optional<ElemLine> option;
  bool composite = false;
  ElemLine composite_at;
};

class TextScanner {
 public:
  TextScanner(MjcfText& t, const std::string& model_dir) : t_(t), dir_(model_dir) {}

  void file(const std::string& path, int depth) {
    if (depth > 32) throw InputError({path, 1}, "include", "includes nested deeper than 32");
    const std::string text = read_text(path);
    docs_.push_back(std::make_unique<xml::Document>(parse_xml(text, path)));
    t_.files.push_back(path);
    const XMLElement* root = &docs_.back()->root();
    if (root->name() != "mujoco")
      throw InputError({path, root->line()}, root->name(), "the root element of an MJCF file must be <mujoco>");
    section_children(root, path, depth);
  }

 private:
  // children of <mujoco> (or of an included file's root)
  void section_children(const XMLElement* root, const std::string& path, int depth) {
    for (const XMLElement* e = root->child(); e; e = e->next()) {
      const std::string tag = e->name();
      if (tag == "include") include(e, path, depth, [&](const XMLElement* r, const std::string& p, int d) { section_children(r, p, d); });
      else if (tag == "worldbody") body_children(e, path, 0, depth);
      else if (tag == "option") { if (!t_.option) t_.option = ElemLine{path, e->line(), tag}; }
      else if (tag == "compiler") {
        if (const xml::Attribute* md = e->attribute("meshdir")) meshdir_ = md->value;
        if (const xml::Attribute* ad = e->attribute("assetdir")) { if (meshdir_.empty()) meshdir_ = ad->value; }
      } else if (tag == "asset") assets(e, path, depth);
      else if (tag == "tendon") list(e, path, depth, t_.tendons);
      else if (tag == "actuator") list(e, path, depth, t_.actuators);
      else if (tag == "sensor") list(e, path, depth, t_.sensors);
      else if (tag == "equality") list(e, path, depth, t_.equalities);
      else if (tag == "keyframe") list(e, path, depth, t_.keys);
      else if (tag == "contact") {
        std::vector<ElemLine> all;
        list(e, path, depth, all);
        for (auto& x : all) (x.tag == "exclude" ? t_.excludes : t_.pairs).push_back(x);
      }
    }
  }

  // Files of meshes, height fields and textures (read by MuJoCo: they count as read files).
  void assets(const XMLElement* sec, const std::string& path, int depth) {
    for (const XMLElement* e = sec->child(); e; e = e->next()) {
      if (e->name() == "include") {
        include(e, path, depth, [&](const XMLElement* r, const std::string& p, int d) { assets(r, p, d); });
        continue;
      }
      const xml::Attribute* f = e->attribute("file");
      if (!f) continue;
      fs::path p(f->value);
      if (p.is_relative()) p = fs::path(dir_) / meshdir_ / p;
      std::error_code ec;
      if (fs::is_regular_file(p, ec)) {
        const std::string s = fs::canonical(p, ec).string();
        if (!ec && std::find(t_.files.begin(), t_.files.end(), s) == t_.files.end()) t_.files.push_back(s);
      }
    }
  }

  void list(const XMLElement* sec, const std::string& path, int depth, std::vector<ElemLine>& out) {
    for (const XMLElement* e = sec->child(); e; e = e->next()) {
      if (e->name() == "include") {
        include(e, path, depth, [&](const XMLElement* r, const std::string& p, int d) { list(r, p, d, out); });
        continue;
      }
      out.push_back({path, e->line(), e->name()});
    }
  }

  void body_children(const XMLElement* parent, const std::string& path, int body, int depth) {
    if (t_.bodies.empty()) {
      BodyLines w;
      w.self = {path, parent->line(), "worldbody"};
      t_.bodies.push_back(w);
    }
    for (const XMLElement* e = parent->child(); e; e = e->next()) {
      const std::string tag = e->name();
      const ElemLine here{path, e->line(), tag};
      if (tag == "include") {
        include(e, path, depth, [&](const XMLElement* r, const std::string& p, int d) { body_children(r, p, body, d); });
      } else if (tag == "body") {
        pending_.push_back({e, path, body, depth});
      } else if (tag == "joint" || tag == "freejoint") {
        t_.bodies[size_t(body)].joints.push_back(here);
      } else if (tag == "geom") {
        t_.bodies[size_t(body)].geoms.push_back(here);
      } else if (tag == "site") {
        t_.bodies[size_t(body)].sites.push_back(here);
      } else if (tag == "camera") {
        t_.bodies[size_t(body)].cameras.push_back(here);
      } else if (tag == "light") {
        t_.bodies[size_t(body)].lights.push_back(here);
      } else if (tag == "composite" || tag == "flexcomp" || tag == "replicate" || tag == "frame") {
        if (!t_.composite) { t_.composite = true; t_.composite_at = here; }
      }
    }
    // MuJoCo numbers bodies depth first in document order: a body's own elements first,
    // then its child bodies.
    std::vector<Pending> mine;
    mine.swap(pending_);
    for (const auto& p : mine) {
      BodyLines b;
      b.self = {p.path, p.e->line(), "body"};
      t_.bodies.push_back(b);
      const int id = int(t_.bodies.size()) - 1;
      t_.bodies[size_t(p.parent)].children.push_back(id);
      body_children(p.e, p.path, id, p.depth);
    }
  }

  using Fn = std::function<void(const XMLElement*, const std::string&, int)>;
  void include(const XMLElement* e, const std::string& path, int depth, const Fn& fn) {
    const xml::Attribute* f = e->attribute("file");
    if (!f) throw InputError({path, e->line()}, "include", "missing attribute 'file'");
    fs::path p(f->value);
    if (p.is_relative()) p = fs::path(dir_) / p;
    const std::string inc = p.lexically_normal().string();
    std::error_code ec;
    if (!fs::is_regular_file(inc, ec))
      throw InputError({path, e->line()}, "include", fmt::format("file '{}' does not exist", inc));
    docs_.push_back(std::make_unique<xml::Document>(parse_xml(read_text(inc), inc)));
    if (std::find(t_.files.begin(), t_.files.end(), inc) == t_.files.end()) t_.files.push_back(inc);
    fn(&docs_.back()->root(), inc, depth + 1);
  }

  struct Pending {
    const XMLElement* e;
    std::string path;
    int parent, depth;
  };
  MjcfText& t_;
  std::string dir_, meshdir_;
  std::vector<std::unique_ptr<xml::Document>> docs_;
  std::vector<Pending> pending_;
};

// ------------------------------------------------------------------ MuJoCo
struct ModelDeleter {
  void (*del)(mjModel*) = nullptr;
  void operator()(mjModel* m) const { del(m); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;

std::mutex& mujoco_mutex() {
  static std::mutex m;
  return m;
}

// MuJoCo's message "... Element 'joint', line 12 ..." -> file:line: error: <joint>: ...
[[noreturn]] void throw_mujoco_error(const std::string& file, const std::string& msg, const MjcfText& t) {
  std::string text = msg;
  int line = 1;
  std::string element = "mjcf", where = file;
  for (const char* key : {"line", "Line"}) {
    const size_t i = msg.find(key);
    if (i == std::string::npos) continue;
    size_t j = i + 4;
    while (j < msg.size() && (msg[j] == ' ' || msg[j] == '=' || msg[j] == ':')) ++j;
    size_t k = j;
    while (k < msg.size() && std::isdigit(static_cast<unsigned char>(msg[k]))) ++k;
    if (k > j) { line = std::stoi(msg.substr(j, k - j)); break; }
  }
  if (size_t i = msg.find("Element '"); i != std::string::npos) {
    const size_t j = msg.find('\'', i + 9);
    if (j != std::string::npos) element = msg.substr(i + 9, j - i - 9);
  }
  for (const auto& f : t.files)
    if (f != file && msg.find(fs::path(f).filename().string()) != std::string::npos) where = f;
  if (element == "mjcf" && line > 1) {
    // MuJoCo names the object, not its element: take the element that starts on that line
    std::istringstream in(read_text(where));
    std::string l;
    for (int n = 1; std::getline(in, l); ++n) {
      if (n != line) continue;
      const size_t a = l.find('<');
      if (a != std::string::npos) {
        size_t b = a + 1;
        while (b < l.size() && (std::isalnum(static_cast<unsigned char>(l[b])) || l[b] == '_')) ++b;
        if (b > a + 1) element = l.substr(a + 1, b - a - 1);
      }
      break;
    }
  }
  for (char& c : text) if (c == '\n') c = ' ';
  while (text.find("  ") != std::string::npos) text.replace(text.find("  "), 2, " ");
  while (!text.empty() && text.back() == ' ') text.pop_back();
  throw InputError({where, line}, element, "MuJoCo: " + text);
}

ModelPtr load_mujoco(const std::string& file, const MjcfText& t) {
  std::lock_guard<std::mutex> lock(mujoco_mutex());
  const mujoco_library::Functions& mj = mujoco_library::get(file);  // loaded on first use
  char err[2048] = "";
  ModelPtr m(mj.load_xml(file.c_str(), nullptr, err, sizeof err), ModelDeleter{mj.delete_model});
  if (!m) throw_mujoco_error(file, err, t);
  return m;
}

std::string name_of(const mjModel* m, int adr) { return adr >= 0 ? std::string(m->names + adr) : std::string(); }
std::string body_name(const mjModel* m, int b) { return name_of(m, m->name_bodyadr[b]); }
std::string joint_name(const mjModel* m, int j) { return name_of(m, m->name_jntadr[j]); }

Vec3 v3(const mjtNum* p) { return Vec3(p[0], p[1], p[2]); }
Quat q4(const mjtNum* p) { return Quat(p[0], p[1], p[2], p[3]).normalized(); }
Pose pose(const mjtNum* pos, const mjtNum* quat) { return Pose{v3(pos), q4(quat)}; }
Pose shift(const Vec3& d) { return Pose{d, Quat::Identity()}; }

class MjcfBuilder {
 public:
  MjcfBuilder(const ModelImportRequest& rq, const MjcfText& t, const mjModel* m, ModelImportResult& out)
      : rq_(rq), t_(t), m_(m), out_(out), d_(out.record), names_(d_) {}

  // Lines of MuJoCo's element k of a kind (as listed by the text pass), or the model file.
  SourceLoc body_loc(int b) const { return b < int(t_.bodies.size()) ? t_.bodies[size_t(b)].self.loc() : SourceLoc{rq_.file, 1}; }
  SourceLoc joint_loc(int j) const {
    const int b = m_->jnt_bodyid[j];
    const int k = j - m_->body_jntadr[b];
    if (b < int(t_.bodies.size()) && k >= 0 && k < int(t_.bodies[size_t(b)].joints.size()))
      return t_.bodies[size_t(b)].joints[size_t(k)].loc();
    return body_loc(b);
  }
  SourceLoc geom_loc(int g) const {
    const int b = m_->geom_bodyid[g];
    const int k = g - m_->body_geomadr[b];
    if (b < int(t_.bodies.size()) && k >= 0 && k < int(t_.bodies[size_t(b)].geoms.size()))
      return t_.bodies[size_t(b)].geoms[size_t(k)].loc();
    return body_loc(b);
  }
  static std::string list_tag(const std::vector<ElemLine>& v, int k, const char* fallback) {
    return k < int(v.size()) ? v[size_t(k)].tag : std::string(fallback);
  }
  static SourceLoc list_loc(const std::vector<ElemLine>& v, int k, const SourceLoc& fallback) {
    return k < int(v.size()) ? v[size_t(k)].loc() : fallback;
  }

  void build(int root) {
    MultibodySpec& mb = out_.body;
    mb.name = rq_.name;
    mb.loc = rq_.loc;
    mb.source = rq_.file;
    const int nj = m_->body_jntnum[root];
    const bool free = nj >= 1 && m_->jnt_type[m_->body_jntadr[root]] == mjJNT_FREE;
    const Pose world_body = pose(m_->body_pos + 3 * root, m_->body_quat + 4 * root);
    if (free || nj == 0) {
      if (free && nj > 1) throw InputError(joint_loc(m_->body_jntadr[root] + 1), "joint", "a free joint must be a body's only joint");
      mb.fixed_base = rq_.fixed_base.value_or(!free);
      if (free) {
        const int j = m_->body_jntadr[root];
        const int a = m_->jnt_qposadr[j];
        mb.base_pose = Pose{v3(m_->qpos0 + a), q4(m_->qpos0 + a + 3)};
        if (m_->dof_damping[m_->jnt_dofadr[j]] != 0.0 || m_->dof_armature[m_->jnt_dofadr[j]] != 0.0 ||
            m_->dof_frictionloss[m_->jnt_dofadr[j]] != 0.0)
          d_.warn("free-joint", "freejoint", joint_loc(j), "damping, armature and frictionloss of a free joint are not represented");
      } else {
        mb.base_pose = world_body;
      }
      mb.base_inertial = inertial(root, Pose{});
      geoms(root, Pose{}, mb.base_visuals, mb.base_collisions);
      body_frame_[root] = {-1, Pose{}};
      for (int c : children_of(root)) body(c);
    } else {
      if (rq_.fixed_base && !*rq_.fixed_base)
        throw InputError(body_loc(root), "body",
                         fmt::format("body '{}' hangs from the world on its joints; it cannot have a floating base",
                                     body_name(m_, root)));
      mb.fixed_base = true;
      mb.base_pose = Pose{};
      mb.base_inertial.mass = 0.0;
      mb.base_inertial.inertia = Mat3::Zero();
      mb.base_inertial.loc = body_loc(0);
      body_frame_[0] = {-1, Pose{}};
      body(root);
    }
    if (collisions_skipped_ > 0)
      d_.warn("collision", "geom", first_collision_,
              fmt::format("{} colliding geom{} not imported as collision geometry (collisions are off: give "
                          "collisions=\"true\" to import them; contact then needs Bullet's stepping)",
                          collisions_skipped_, collisions_skipped_ == 1 ? "" : "s"));
    check_masses(mb);
  }

  void warn_model_wide(const std::set<int>& bodies_taken) {
    // Everything MuJoCo compiled that the tree does not hold, once per import.
    for (int i = 0; i < m_->ntendon; ++i)
      d_.warn("tendon", list_tag(t_.tendons, i, "tendon"), list_loc(t_.tendons, i, {rq_.file, 1}),
              fmt::format("tendon '{}' is not represented (no tendon forces, lengths or limits)",
                          name_of(m_, m_->name_tendonadr[i])));
    for (int i = 0; i < m_->neq; ++i)
      d_.warn("equality", list_tag(t_.equalities, i, "equality"), list_loc(t_.equalities, i, {rq_.file, 1}),
              fmt::format("equality constraint '{}' is not represented (the tree moves without it)",
                          name_of(m_, m_->name_eqadr[i])));
    for (int i = 0; i < m_->nsensor; ++i)
      d_.warn("sensor", list_tag(t_.sensors, i, "sensor"), list_loc(t_.sensors, i, {rq_.file, 1}),
              fmt::format("sensor '{}' is not represented (log the plant's channels instead)",
                          name_of(m_, m_->name_sensoradr[i])));
    for (int i = 0; i < m_->nkey; ++i)
      d_.warn("keyframe", "key", list_loc(t_.keys, i, {rq_.file, 1}),
              fmt::format("keyframe '{}' is not used (the initial state is qpos0)", name_of(m_, m_->name_keyadr[i])));
    for (int i = 0; i < m_->npair; ++i)
      d_.warn("contact", "pair", list_loc(t_.pairs, i, {rq_.file, 1}), "explicit contact pairs are not represented");
    for (int i = 0; i < m_->nexclude; ++i)
      d_.warn("contact", "exclude", list_loc(t_.excludes, i, {rq_.file, 1}), "contact exclusions are not represented");
    for (int i = 0; i < m_->nu; ++i) actuator(i, bodies_taken);
    for (int b = 0; b < m_->nbody; ++b) {
      if (!bodies_taken.count(b) && b != 0) continue;
      if (b >= int(t_.bodies.size())) continue;
      const BodyLines& L = t_.bodies[size_t(b)];
      for (const auto& st : L.sites)
        d_.warn("site", "site", st.loc(), "sites are not represented (a site is a named frame)");
      for (const auto& c : L.cameras)
        d_.warn("camera", "camera", c.loc(), "the model's cameras are not represented (give the scene a <camera>)");
      for (const auto& l : L.lights) d_.warn("light", "light", l.loc(), "lights are not represented");
    }
    const mjOption& o = m_->opt;
    const SourceLoc ol = t_.option ? t_.option->loc() : SourceLoc{rq_.file, 1};
    if (o.density != 0.0 || o.viscosity != 0.0 || o.wind[0] != 0.0 || o.wind[1] != 0.0 || o.wind[2] != 0.0)
      d_.warn("option", "option", ol, "fluid forces (density, viscosity, wind) are not represented");
    if (o.disableflags & ~(mjDSBL_CONTACT | mjDSBL_GRAVITY))
      d_.warn("option", "option", ol, fmt::format("disable flags 0x{:x} are not represented", unsigned(o.disableflags)));
    if (o.enableflags != 0)
      d_.warn("option", "option", ol, fmt::format("enable flags 0x{:x} are not represented", unsigned(o.enableflags)));
    if (o.integrator != mjINT_RK4)
      d_.warn("option", "option", ol,
              fmt::format("integrator '{}' is MuJoCo's own; tvsim uses its default (RK4 without contact, Bullet's "
                          "step with contact)", o.integrator == mjINT_EULER ? "Euler" : "implicit"));
    PhysicsSpec ph;
    ph.dt = o.timestep;
    ph.gravity = (o.disableflags & mjDSBL_GRAVITY) ? Vec3::Zero() : v3(o.gravity);
    ph.integrator = o.integrator == mjINT_RK4 ? Integrator::Rk4 : Integrator::Auto;
    ph.loc = ol;
    out_.physics = ph;
  }

 private:
  std::vector<int> children_of(int b) const {
    std::vector<int> out;
    for (int c = b + 1; c < m_->nbody; ++c) if (m_->body_parentid[c] == b) out.push_back(c);
    return out;
  }

  InertialSpec inertial(int b, const Pose& body_in_link) {
    InertialSpec in;
    in.loc = body_loc(b);
    in.mass = m_->body_mass[b];
    const Pose ip = body_in_link * pose(m_->body_ipos + 3 * b, m_->body_iquat + 4 * b);
    in.com = ip.p;
    const Mat3 R = ip.q.toRotationMatrix();
    in.inertia = R * v3(m_->body_inertia + 3 * b).asDiagonal() * R.transpose();
    if (in.mass == 0.0) in.inertia = Mat3::Zero();
    check_inertial(in, fmt::format("body '{}'", body_name(m_, b)), "body");
    return in;
  }

  void geoms(int b, const Pose& body_in_link, std::vector<GeometrySpec>& visuals, std::vector<GeometrySpec>& collisions) {
    for (int g = m_->body_geomadr[b]; g < m_->body_geomadr[b] + m_->body_geomnum[b]; ++g) {
      GeometrySpec s;
      s.loc = geom_loc(g);
      s.origin = body_in_link * pose(m_->geom_pos + 3 * g, m_->geom_quat + 4 * g);
      const mjtNum* sz = m_->geom_size + 3 * g;
      const std::string gname = name_of(m_, m_->name_geomadr[g]);
      const std::string label = gname.empty() ? std::string("a geom") : "geom '" + gname + "'";
      switch (m_->geom_type[g]) {
        case mjGEOM_SPHERE: s.kind = GeometrySpec::Kind::Sphere; s.radius = sz[0]; break;
        case mjGEOM_CAPSULE: s.kind = GeometrySpec::Kind::Capsule; s.radius = sz[0]; s.length = 2 * sz[1]; break;
        case mjGEOM_CYLINDER: s.kind = GeometrySpec::Kind::Cylinder; s.radius = sz[0]; s.length = 2 * sz[1]; break;
        case mjGEOM_BOX: s.kind = GeometrySpec::Kind::Box; s.size = 2.0 * v3(sz); break;
        case mjGEOM_ELLIPSOID:
          d_.warn("geom", "geom", s.loc, fmt::format("{}: ellipsoids are not drawn or collided (its mass counts)", label));
          continue;
        case mjGEOM_MESH:
          d_.warn("geom", "geom", s.loc,
                  fmt::format("{}: mesh geoms are not drawn or collided yet (its mass counts)", label));
          continue;
        default:
          d_.warn("geom", "geom", s.loc, fmt::format("{}: planes and height fields in a body are not represented", label));
          continue;
      }
      const int mat = m_->geom_matid[g];
      const float* c = mat >= 0 ? m_->mat_rgba + 4 * mat : m_->geom_rgba + 4 * g;
      s.rgba = Vec4(c[0], c[1], c[2], c[3]);
      s.rgba_set = true;
      if (s.rgba[3] > 0.0) visuals.push_back(s);
      if (m_->geom_contype[g] != 0 || m_->geom_conaffinity[g] != 0) {
        if (!rq_.collisions) {
          if (collisions_skipped_++ == 0) first_collision_ = s.loc;
        } else {
          collisions.push_back(s);
          if (!contact_warned_) {
            contact_warned_ = true;
            d_.warn("contact", "geom", s.loc,
                    "contact parameters (friction, solref, solimp, condim, margins, contype masks) are not "
                    "represented: Bullet's contact with friction 0.5 between all collision geometry");
          }
        }
      }
    }
  }

  std::string unique_joint_name(int j, int b, int k) {
    std::string n = joint_name(m_, j);
    if (n.empty()) n = fmt::format("{}_joint{}", body_name(m_, b), k);
    return names_.joint(n, "joint", joint_loc(j));
  }

  // One body (not the base) and its subtree.
  void body(int b) {
    MultibodySpec& mb = out_.body;
    const int parent_body = m_->body_parentid[b];
    const auto& [parent_link, parent_body_in_link] = body_frame_.at(parent_body);
    const Pose in_parent = parent_body_in_link * pose(m_->body_pos + 3 * b, m_->body_quat + 4 * b);
    const std::string bname = body_name(m_, b).empty() ? fmt::format("body{}", b) : body_name(m_, b);
    const int nj = m_->body_jntnum[b];
    int parent = parent_link;
    Vec3 anchor = Vec3::Zero();  // the current link's origin in the body frame
    auto add_link = [&](const std::string& name, const SourceLoc& loc, JointSpec joint, bool last) {
      LinkSpec l;
      l.loc = loc;
      l.name = names_.link(name, "body", loc);
      l.parent = parent;
      l.joint = std::move(joint);
      if (last) {
        l.inertial = inertial(b, shift(-anchor));
        geoms(b, shift(-anchor), l.visuals, l.collisions);
      } else {
        l.inertial.mass = 0.0;
        l.inertial.inertia = Mat3::Zero();
        l.inertial.loc = loc;
      }
      mb.links.push_back(std::move(l));
      parent = int(mb.links.size()) - 1;
    };
    if (nj == 0) {
      JointSpec j;
      j.type = JointType::Fixed;
      j.name = names_.joint(bname + "_weld", "body", body_loc(b));
      j.origin = in_parent;
      j.loc = body_loc(b);
      j.actuated = false;
      add_link(bname, body_loc(b), j, true);
    }
    for (int k = 0; k < nj; ++k) {
      const int ji = m_->body_jntadr[b] + k;
      const SourceLoc jl = joint_loc(ji);
      JointSpec j;
      j.loc = jl;
      j.name = unique_joint_name(ji, b, k);
      const Vec3 p = v3(m_->jnt_pos + 3 * ji);
      j.origin = k == 0 ? in_parent * shift(p) : shift(p - anchor);
      anchor = p;
      const int dof = m_->jnt_dofadr[ji];
      const int qa = m_->jnt_qposadr[ji];
      j.viscous = m_->dof_damping[dof];
      j.armature = m_->dof_armature[dof];
      j.coulomb = m_->dof_frictionloss[dof];
      switch (m_->jnt_type[ji]) {
        case mjJNT_FREE:
          throw InputError(jl, "freejoint", "a free joint is allowed only in a top-level body (a floating base)");
        case mjJNT_BALL: {
          j.type = JointType::Spherical;
          j.actuated = false;
          if (m_->jnt_limited[ji])
            d_.warn("limit", "joint", jl, fmt::format("ball joint '{}': its cone limit is not represented", j.name));
          if (m_->jnt_stiffness[ji] != 0.0)
            d_.warn("stiffness", "joint", jl, fmt::format("ball joint '{}': its spring is not represented", j.name));
          if (j.armature != 0.0)
            d_.warn("armature", "joint", jl, fmt::format("ball joint '{}': its armature is not represented", j.name));
          j.armature = 0.0;
          break;
        }
        case mjJNT_SLIDE:
        case mjJNT_HINGE: {
          j.type = m_->jnt_type[ji] == mjJNT_HINGE ? JointType::Revolute : JointType::Prismatic;
          const Vec3 a = v3(m_->jnt_axis + 3 * ji);
          j.axis = a.normalized();
          const double q0 = m_->qpos0[qa];
          if (q0 != 0.0)
            d_.warn("ref", "joint", jl,
                    fmt::format("joint '{}': ref = {:.6g}; tvsim's q is measured from it (q = qpos - ref)", j.name, q0));
          if (m_->jnt_limited[ji]) {
            j.limited = true;
            j.lower = m_->jnt_range[2 * ji] - q0;
            j.upper = m_->jnt_range[2 * ji + 1] - q0;
            if (0.0 < j.lower || 0.0 > j.upper) {
              j.q0 = 0.0 < j.lower ? j.lower : j.upper;
              d_.warn("initial-position", "joint", jl,
                      fmt::format("joint '{}': qpos0 is outside its range; it starts at the nearer end", j.name));
            }
          }
          j.stiffness = m_->jnt_stiffness[ji];
          j.spring_ref = m_->qpos_spring[qa] - q0;
          if (j.coulomb != 0.0)
            d_.warn("frictionloss", "joint", jl,
                    fmt::format("joint '{}': frictionloss {:.6g} is Coulomb friction in tvsim (an explicit torque "
                                "-f sgn(qd), not MuJoCo's soft constraint)", j.name, j.coulomb));
          break;
        }
      }
      const bool last = k == nj - 1;
      add_link(last ? bname : fmt::format("{}_{}", bname, j.name), last ? body_loc(b) : jl, j, last);
      joint_link_[ji] = parent;
    }
    body_frame_[b] = {parent, shift(-anchor)};
    taken_.insert(b);
    for (int c : children_of(b)) body(c);
  }

  void actuator(int i, const std::set<int>& bodies_taken) {
    const SourceLoc al = list_loc(t_.actuators, i, {rq_.file, 1});
    const std::string tag = list_tag(t_.actuators, i, "actuator");
    const std::string an = name_of(m_, m_->name_actuatoradr[i]);
    const std::string label = an.empty() ? fmt::format("actuator {}", i) : "actuator '" + an + "'";
    const bool joint = m_->actuator_trntype[i] == mjTRN_JOINT;
    const int j = joint ? m_->actuator_trnid[2 * i] : -1;
    if (joint && !bodies_taken.count(m_->jnt_bodyid[j])) return;  // another tree's
    const bool motor = joint && m_->actuator_dyntype[i] == mjDYN_NONE && m_->actuator_gaintype[i] == mjGAIN_FIXED &&
                       m_->actuator_biastype[i] == mjBIAS_NONE &&
                       (m_->jnt_type[j] == mjJNT_HINGE || m_->jnt_type[j] == mjJNT_SLIDE);
    if (!motor) {
      d_.warn("actuator", tag, al,
              fmt::format("{} is not represented (only motors on hinge and slide joints are: their joint takes the "
                          "torque)", label));
      return;
    }
    const double gain = m_->actuator_gainprm[i * mjNGAIN] * m_->actuator_gear[6 * i];
    double limit = 0.0;
    if (m_->actuator_forcelimited[i])
      limit = std::max(std::fabs(m_->actuator_forcerange[2 * i]), std::fabs(m_->actuator_forcerange[2 * i + 1]));
    else if (m_->actuator_ctrllimited[i])
      limit = std::fabs(gain) * std::max(std::fabs(m_->actuator_ctrlrange[2 * i]), std::fabs(m_->actuator_ctrlrange[2 * i + 1]));
    const std::string jn = joint_name(m_, j);
    if (auto it = joint_link_.find(j); it != joint_link_.end()) {
      LinkSpec& l = out_.body.links[size_t(it->second)];
      if (limit > 0.0 && (l.joint.effort_limit == 0.0 || limit < l.joint.effort_limit)) l.joint.effort_limit = limit;
      d_.warn("motor", tag, al,
              fmt::format("{} drives joint '{}': a controller's joint torque is the motor's force (gear x gain x ctrl "
                          "= {:.6g} x ctrl){}", label, l.joint.name, gain,
                          limit > 0.0 ? fmt::format(", limited to +-{:.6g}", limit) : std::string()));
      return;
    }
    d_.warn("actuator", tag, al, fmt::format("{}: joint '{}' was not imported", label, jn));
  }

 public:
  const std::set<int>& taken() const { return taken_; }

 private:
  const ModelImportRequest& rq_;
  const MjcfText& t_;
  const mjModel* m_;
  ModelImportResult& out_;
  Diagnostics d_;
  NameTable names_;
  // per MuJoCo body: the spec link that carries it (-1 = base) and the body frame in that link's frame
  std::map<int, std::pair<int, Pose>> body_frame_;
  std::set<int> taken_;
  std::map<int, int> joint_link_;  // MuJoCo joint -> spec link
  int collisions_skipped_ = 0;
  SourceLoc first_collision_;
  bool contact_warned_ = false;
};

MjcfText scan_text(const std::string& file) {
  MjcfText t;
  t.file = file;
  TextScanner s(t, fs::path(file).parent_path().string());
  s.file(file, 0);
  if (t.bodies.empty()) {
    BodyLines w;
    w.self = {file, 1, "worldbody"};
    t.bodies.push_back(w);
  }
  if (t.composite)
    throw InputError(t.composite_at.loc(), t.composite_at.tag,
                     "generated bodies (composite, flexcomp, replicate, frame) are not supported by the import");
  return t;
}

std::vector<int> top_level(const mjModel* m) {
  std::vector<int> out;
  for (int b = 1; b < m->nbody; ++b) if (m->body_parentid[b] == 0) out.push_back(b);
  return out;
}

}  // namespace

bool mjcf_available() {
  try {
    mujoco_library::get("");
    return true;
  } catch (const InputError&) {
    return false;
  }
}

std::vector<std::string> mjcf_trees(const std::string& path) {
  const MjcfText t = scan_text(path);
  ModelPtr m = load_mujoco(path, t);
  std::vector<std::string> out;
  for (int b : top_level(m.get())) out.push_back(body_name(m.get(), b).empty() ? fmt::format("body{}", b) : body_name(m.get(), b));
  return out;
}

ModelImportResult import_mjcf(const ModelImportRequest& rq) {
  ModelImportResult out;
  out.record.format = "mjcf";
  out.record.file = rq.file;
  out.record.loc = rq.loc;
  out.record.bodies.push_back(rq.name);
  const MjcfText t = scan_text(rq.file);
  out.record.files = t.files;
  ModelPtr m = load_mujoco(rq.file, t);
  if (int(t.bodies.size()) != m->nbody)
    throw InputError({rq.file, 1}, "mujoco",
                     fmt::format("MuJoCo compiled {} bodies, the text has {}: cannot tell the elements' lines", m->nbody,
                                 t.bodies.size()));
  const std::vector<int> tops = top_level(m.get());
  int root = -1;
  std::vector<std::string> names;
  for (int b : tops) {
    const std::string n = body_name(m.get(), b).empty() ? fmt::format("body{}", b) : body_name(m.get(), b);
    names.push_back(n);
    if (!rq.root.empty() && n == rq.root) root = b;
  }
  if (tops.empty()) throw InputError({rq.file, 1}, "worldbody", "the model has no body");
  if (rq.root.empty()) {
    if (tops.size() > 1)
      throw InputError(rq.loc.known() ? rq.loc : SourceLoc{rq.file, 1}, "multibody",
                       fmt::format("the model has {} top-level bodies ({}): name one with root=\"...\"", tops.size(),
                                   fmt::join(names, ", ")));
    root = tops.front();
  } else if (root < 0) {
    throw InputError(rq.loc.known() ? rq.loc : SourceLoc{rq.file, 1}, "multibody",
                     fmt::format("the model has no top-level body '{}' (it has: {})", rq.root, fmt::join(names, ", ")));
  }
  out.record.base_links.push_back(names[size_t(std::find(tops.begin(), tops.end(), root) - tops.begin())]);
  MjcfBuilder b(rq, t, m.get(), out);
  b.build(root);
  if (m->body_jntnum[root] == 0 || m->jnt_type[m->body_jntadr[root]] == mjJNT_FREE) {
    // the base is the root body itself
  } else {
    out.record.base_links.back() = "world";
  }
  std::set<int> taken = b.taken();
  taken.insert(root);
  b.warn_model_wide(taken);
  // the world's own geoms (a floor, ...)
  for (int g = m->body_geomadr[0]; g < m->body_geomadr[0] + m->body_geomnum[0]; ++g)
    Diagnostics(out.record).warn("world-geom", "geom", b.geom_loc(g),
                                 "geometry of the world body (a floor, walls) is not imported; give the scene a "
                                 "<ground> for a floor");
  return out;
}

}  // namespace tvsim
