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
//   geoms                              visuals (and collisions when asked for); mesh
//                                      geoms carry MuJoCo's compiled triangles
//   geoms of the world body            static geometry (ModelImportResult::world_*)
//   the keyframe named by key=         the initial state (qpos, qvel, the free joint)
//   motor actuators on joints          the joint's torque input, effort limit from the
//                                      force or control range
//   tendons, equality constraints, other actuators, sensors, sites, cameras, lights,
//   other keyframes, contact pairs     named warnings
// MuJoCo reads the model's files from tvsim's copies (mjcf_files.h), never from disk.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <cstring>
#include <functional>
#include <limits>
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
#include "engine/spec/multibody_checks.h"
#include "engine/import/mujoco/mjcf_files.h"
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
  TextScanner(MjcfText& t, const mjcf::ModelFiles& files) : t_(t), files_(files) {}

  // The model file (read and checked with everything it includes by mjcf::ModelFiles).
  void file() {
    for (const auto& f : files_.files()) t_.files.push_back(f.path);
    section_children(&files_.root(), files_.files().front().path, 0);
  }

 private:
  // children of <mujoco> (or of an included file's root)
  void section_children(const XMLElement* root, const std::string& path, int depth) {
    for (const XMLElement* e = root->child(); e; e = e->next()) {
      const std::string tag = e->name();
      if (tag == "include") include(e, path, depth, [&](const XMLElement* r, const std::string& p, int d) { section_children(r, p, d); });
      else if (tag == "worldbody") body_children(e, path, 0, depth);
      else if (tag == "option") { if (!t_.option) t_.option = ElemLine{path, e->line(), tag}; }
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
  void include(const XMLElement* e, const std::string&, int depth, const Fn& fn) {
    const mjcf::SourceFile& f = files_.included(e);
    fn(&f.doc->root(), f.path, depth + 1);
  }

  struct Pending {
    const XMLElement* e;
    std::string path;
    int parent, depth;
  };
  MjcfText& t_;
  const mjcf::ModelFiles& files_;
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
[[noreturn]] void throw_mujoco_error(const std::string& file, const std::string& msg, const mjcf::ModelFiles& files) {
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
  const std::string* bytes = &files.files().front().bytes;
  for (const auto& f : files.files())
    if (f.path != file && msg.find(fs::path(f.path).filename().string()) != std::string::npos) {
      where = f.path;
      bytes = &f.bytes;
    }
  if (element == "mjcf" && line > 1) {
    // MuJoCo names the object, not its element: take the element that starts on that line
    std::istringstream in(*bytes);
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

// MuJoCo compiles the model from tvsim's copies of its files (mjcf::ModelFiles), handed
// over in its virtual file system: it opens no file itself. Its warnings come back as
// import warnings (code "mujoco") instead of going to stdout and MUJOCO_LOG.TXT.
ModelPtr load_mujoco(const std::string& file, const mjcf::ModelFiles& files,
                     std::vector<std::string>* warnings) {
  std::lock_guard<std::mutex> lock(mujoco_mutex());
  const mujoco_library::Functions& mj = mujoco_library::get(file);  // loaded on first use
  auto vfs = std::make_unique<mjVFS>();  // 2 MB: not on the stack
  mj.default_vfs(vfs.get());
  struct VfsGuard {
    const mujoco_library::Functions& mj;
    mjVFS* vfs;
    ~VfsGuard() { mj.delete_vfs(vfs); }
  } guard{mj, vfs.get()};
  for (const auto& f : files.files()) {
    const std::string& bytes = f.vfs_bytes;
    if (bytes.empty() || bytes.size() > size_t(std::numeric_limits<int>::max()))
      throw InputError({f.path, 1}, "mjcf", fmt::format("'{}': {} bytes cannot be handed to MuJoCo", f.path, bytes.size()));
    if (mj.make_empty_file_vfs(vfs.get(), f.vfs_name.c_str(), int(bytes.size())) != 0)
      throw InputError({f.path, 1}, "mjcf", fmt::format("'{}': MuJoCo's virtual file system refused it", f.path));
    std::memcpy(vfs->filedata[vfs->nfile - 1], bytes.data(), bytes.size());
  }
  static std::vector<std::string>* sink = nullptr;  // under mujoco_mutex
  sink = warnings;
  void (*previous)(const char*) = *mj.user_warning;
  *mj.user_warning = [](const char* msg) { if (sink) sink->push_back(msg); };
  char err[2048] = "";
  ModelPtr m(mj.load_xml(files.vfs_model_path().c_str(), vfs.get(), err, sizeof err), ModelDeleter{mj.delete_model});
  *mj.user_warning = previous;
  sink = nullptr;
  if (warnings)
    for (auto& w : *warnings) w = files.translate(w);
  if (!m) throw_mujoco_error(file, files.translate(err), files);
  if (err[0] && warnings) warnings->push_back(files.translate(err));  // the compiler's warning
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
      if (i != used_key_)
        d_.warn("keyframe", "key", list_loc(t_.keys, i, {rq_.file, 1}),
                fmt::format("keyframe '{}' is not used ({}; key=\"NAME\" on the <multibody>, or --key NAME, starts "
                            "from one)", name_of(m_, m_->name_keyadr[i]),
                            used_key_ >= 0 ? "the state starts from another" : "the state starts from qpos0"));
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
      if (!shape(g, s, "")) continue;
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

  // Geom g's kind, size and colour into s; false (with a warning) for what tvsim cannot
  // represent. `world`: "" for a body's geom, else how a world geom is named.
  bool shape(int g, GeometrySpec& s, const char* world) {
    const mjtNum* sz = m_->geom_size + 3 * g;
    const std::string gname = name_of(m_, m_->name_geomadr[g]);
    const std::string label = (*world ? std::string(world) + " " : std::string()) +
                              (gname.empty() ? std::string("a geom") : "geom '" + gname + "'");
    const char* code = *world ? "world-geom" : "geom";
    switch (m_->geom_type[g]) {
      case mjGEOM_SPHERE: s.kind = GeometrySpec::Kind::Sphere; s.radius = sz[0]; break;
      case mjGEOM_CAPSULE: s.kind = GeometrySpec::Kind::Capsule; s.radius = sz[0]; s.length = 2 * sz[1]; break;
      case mjGEOM_CYLINDER: s.kind = GeometrySpec::Kind::Cylinder; s.radius = sz[0]; s.length = 2 * sz[1]; break;
      case mjGEOM_BOX: s.kind = GeometrySpec::Kind::Box; s.size = 2.0 * v3(sz); break;
      case mjGEOM_PLANE:
        if (!*world) {
          d_.warn("geom", "geom", s.loc, fmt::format("{}: planes in a body are not represented", label));
          return false;
        }
        s.kind = GeometrySpec::Kind::Plane;  // MuJoCo's planes collide as unbounded ones
        break;
      case mjGEOM_ELLIPSOID:
        d_.warn(code, "geom", s.loc, fmt::format("{}: ellipsoids are not drawn or collided{}", label,
                                                 *world ? "" : " (its mass counts)"));
        return false;
      case mjGEOM_MESH: {
        // MuJoCo's compiled mesh (its vertices in the geom's frame, which MuJoCo moved to
        // the mesh's centre and principal axes); drawn, and collided as its convex hull
        // as MuJoCo does
        const int id = m_->geom_dataid[g];
        if (id < 0 || m_->mesh_vertnum[id] == 0) {
          d_.warn(code, "geom", s.loc, fmt::format("{}: its mesh has no vertices", label));
          return false;
        }
        auto& data = meshes_[id];
        if (!data) {
          auto md = std::make_shared<MeshData>();
          const float* v = m_->mesh_vert + 3 * size_t(m_->mesh_vertadr[id]);
          for (int k = 0; k < m_->mesh_vertnum[id]; ++k)
            md->vertices.emplace_back(double(v[3 * k]), double(v[3 * k + 1]), double(v[3 * k + 2]));
          const int* f = m_->mesh_face + 3 * size_t(m_->mesh_faceadr[id]);
          for (int k = 0; k < m_->mesh_facenum[id]; ++k) md->faces.push_back({f[3 * k], f[3 * k + 1], f[3 * k + 2]});
          data = md;
        }
        s.kind = GeometrySpec::Kind::Mesh;
        s.mesh_data = data;
        s.mesh = fmt::format("mesh '{}' of {}", name_of(m_, m_->name_meshadr[id]), rq_.file);
        break;
      }
      default:
        d_.warn(code, "geom", s.loc, fmt::format("{}: height fields are not represented", label));
        return false;
    }
    const int mat = m_->geom_matid[g];
    const float* c = mat >= 0 ? m_->mat_rgba + 4 * mat : m_->geom_rgba + 4 * g;
    s.rgba = Vec4(c[0], c[1], c[2], c[3]);
    s.rgba_set = true;
    return true;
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
                      fmt::format("joint '{}': its start qpos0 = {:.6g} is outside its range [{:.6g}, {:.6g}]; tvsim's "
                                  "stops are rigid: it starts at the nearer end, qpos = {:.6g} (q = {:.6g})", j.name, q0,
                                  m_->jnt_range[2 * ji], m_->jnt_range[2 * ji + 1], q0 + j.q0, j.q0));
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

  // The keyframe the state starts from (rq.key: its name, or its index when no key has
  // that name): every imported joint's qpos and qvel, and the free joint's pose and twist.
  void apply_key(int root) {
    if (rq_.key.empty()) return;
    const SourceLoc at = rq_.key_loc.known() ? rq_.key_loc : (rq_.loc.known() ? rq_.loc : SourceLoc{rq_.file, 1});
    int k = -1;
    std::vector<std::string> names;
    for (int i = 0; i < m_->nkey; ++i) {
      const std::string n = name_of(m_, m_->name_keyadr[i]);
      names.push_back(n.empty() ? fmt::format("#{} (unnamed)", i) : n);
      if (n == rq_.key) k = i;
    }
    if (k < 0 && !rq_.key.empty() && std::all_of(rq_.key.begin(), rq_.key.end(), ::isdigit) && rq_.key.size() < 6 &&
        std::stoi(rq_.key) < m_->nkey)
      k = std::stoi(rq_.key);
    if (k < 0)
      throw InputError(at, rq_.key_loc.known() ? "multibody" : "--key",
                       m_->nkey == 0 ? fmt::format("key '{}': the model has no keyframes", rq_.key)
                                     : fmt::format("key '{}': the model has no such keyframe (keyframes: {})", rq_.key,
                                                   fmt::join(names, ", ")));
    used_key_ = k;
    const SourceLoc kl = list_loc(t_.keys, k, {rq_.file, 1});
    const mjtNum* qpos = m_->key_qpos + size_t(k) * size_t(m_->nq);
    const mjtNum* qvel = m_->key_qvel + size_t(k) * size_t(m_->nv);
    MultibodySpec& mb = out_.body;
    const int nj = m_->body_jntnum[root];
    if (nj >= 1 && m_->jnt_type[m_->body_jntadr[root]] == mjJNT_FREE) {
      const int j = m_->body_jntadr[root];
      const int a = m_->jnt_qposadr[j], v = m_->jnt_dofadr[j];
      mb.base_pose = Pose{v3(qpos + a), q4(qpos + a + 3)};
      mb.base_linear_velocity = v3(qvel + v);       // MuJoCo's free joint: world frame
      mb.base_angular_velocity = v3(qvel + v + 3);  // body frame
    }
    for (const auto& [j, li] : joint_link_) {
      JointSpec& js = mb.links[size_t(li)].joint;
      const int a = m_->jnt_qposadr[j], v = m_->jnt_dofadr[j];
      if (m_->jnt_type[j] == mjJNT_BALL) {
        js.q0_spherical = q4(qpos + a);
        js.w0_spherical = v3(qvel + v);
        continue;
      }
      const double q = qpos[a] - m_->qpos0[a];
      js.qd0 = qvel[v];
      js.q0 = q;
      if (js.limited && (q < js.lower || q > js.upper)) {
        js.q0 = std::clamp(q, js.lower, js.upper);
        d_.warn("initial-position", "key", kl,
                fmt::format("keyframe '{}': joint '{}' starts at qpos = {:.6g}, outside its range [{:.6g}, {:.6g}]; "
                            "tvsim's stops are rigid: it starts at the nearer end, qpos = {:.6g}", names[size_t(k)],
                            js.name, qpos[a], js.lower + m_->qpos0[a], js.upper + m_->qpos0[a],
                            js.q0 + m_->qpos0[a]));
      }
    }
    if (m_->key_time[k] != 0.0)
      d_.warn("keyframe", "key", kl,
              fmt::format("keyframe '{}': its time {:.6g} s is not used (a run starts at t = 0)", names[size_t(k)],
                          m_->key_time[k]));
    auto nonzero = [](const mjtNum* p, int n) { for (int i = 0; i < n; ++i) if (p[i] != 0.0) return true; return false; };
    if (nonzero(m_->key_act + size_t(k) * size_t(m_->na), m_->na) || nonzero(m_->key_ctrl + size_t(k) * size_t(m_->nu), m_->nu))
      d_.warn("keyframe", "key", kl,
              fmt::format("keyframe '{}': its actuator activations and controls are not used (controllers set the "
                          "torques)", names[size_t(k)]));
  }
  int used_key() const { return used_key_; }

  // The world body's geoms: static geometry, colliding (when collisions are on and the
  // geom has contype or conaffinity) or only drawn.
  void world_geoms() {
    int drawn_only = 0;
    SourceLoc first_drawn;
    for (int g = m_->body_geomadr[0]; g < m_->body_geomadr[0] + m_->body_geomnum[0]; ++g) {
      const SourceLoc gl = geom_loc(g);
      if (!rq_.world) {
        d_.warn("world-geom", "geom", gl, "geometry of the world body is not imported (world=\"false\")");
        continue;
      }
      GeometrySpec s;
      s.loc = gl;
      s.origin = pose(m_->geom_pos + 3 * g, m_->geom_quat + 4 * g);
      if (!shape(g, s, "the world's")) continue;
      const bool collides = m_->geom_contype[g] != 0 || m_->geom_conaffinity[g] != 0;
      if (collides && rq_.collisions) {
        out_.world_collisions.push_back(s);
        if (!contact_warned_) {
          contact_warned_ = true;
          d_.warn("contact", "geom", s.loc,
                  "contact parameters (friction, solref, solimp, condim, margins, contype masks) are not "
                  "represented: Bullet's contact with friction 0.5 between all collision geometry");
        }
      } else if (s.rgba[3] > 0.0) {
        out_.world_visuals.push_back(s);
        if (collides && drawn_only++ == 0) first_drawn = gl;
      }
    }
    if (drawn_only > 0)
      d_.warn("world-geom", "geom", first_drawn,
              fmt::format("{} colliding geom{} of the world drawn but not collided (collisions are off: give "
                          "collisions=\"true\", or --collisions true, for contact)", drawn_only,
                          drawn_only == 1 ? "" : "s"));
  }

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
  int used_key_ = -1;
  std::map<int, std::shared_ptr<const MeshData>> meshes_;  // per MuJoCo mesh
};

MjcfText scan_text(const mjcf::ModelFiles& files) {
  MjcfText t;
  t.file = files.files().front().path;
  TextScanner s(t, files);
  s.file();
  if (t.bodies.empty()) {
    BodyLines w;
    w.self = {t.file, 1, "worldbody"};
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

std::vector<std::string> mjcf_trees(const ModelImportRequest& rq, bool* world_contact) {
  const mjcf::ModelFiles files(rq);
  const MjcfText t = scan_text(files);
  ModelPtr m = load_mujoco(rq.file, files, nullptr);
  if (world_contact) {
    *world_contact = false;
    for (int g = m->body_geomadr[0]; g < m->body_geomadr[0] + m->body_geomnum[0]; ++g) {
      const int ty = m->geom_type[g];
      const bool shape = ty == mjGEOM_PLANE || ty == mjGEOM_SPHERE || ty == mjGEOM_CAPSULE || ty == mjGEOM_CYLINDER ||
                         ty == mjGEOM_BOX || ty == mjGEOM_MESH;
      if (shape && (m->geom_contype[g] != 0 || m->geom_conaffinity[g] != 0)) *world_contact = true;
    }
  }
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
  const mjcf::ModelFiles files(rq);
  const MjcfText t = scan_text(files);
  for (const auto& f : files.files()) {
    out.record.files.push_back(f.path);
    out.record.file_hashes.push_back(f.sha256);
  }
  std::vector<std::string> mujoco_warnings;
  ModelPtr m = load_mujoco(rq.file, files, &mujoco_warnings);
  for (const auto& w : mujoco_warnings)
    Diagnostics(out.record).warn("mujoco", "mujoco", {rq.file, 1}, "MuJoCo: " + w);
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
  b.apply_key(root);
  check_joint_dofs(out.body, b.body_loc(root), "body");
  check_composite_finite(out.body);
  if (m->body_jntnum[root] == 0 || m->jnt_type[m->body_jntadr[root]] == mjJNT_FREE) {
    // the base is the root body itself
  } else {
    out.record.base_links.back() = "world";
  }
  std::set<int> taken = b.taken();
  taken.insert(root);
  b.warn_model_wide(taken);
  b.world_geoms();  // the world's own geoms (a floor, walls)
  return out;
}

}  // namespace tvsim
