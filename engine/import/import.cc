#include "engine/import/import.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "tvsim/error.h"
#include "engine/import/common.h"
#include "engine/spec/initial_state.h"

namespace tvsim {

namespace fs = std::filesystem;

std::string model_format(const std::string& path) {
  // The root element's name: the first '<' not followed by '?' or '!'.
  const std::string head = import_detail::read_model_file_head(path, 8192);
  for (size_t i = head.find('<'); i != std::string::npos; i = head.find('<', i + 1)) {
    if (i + 1 >= head.size()) break;
    const char c = head[i + 1];
    if (c == '?' || c == '!') {
      if (head.compare(i, 4, "<!--") == 0) {
        const size_t e = head.find("-->", i);
        if (e == std::string::npos) return "";
        i = e;
      }
      continue;
    }
    size_t j = i + 1;
    while (j < head.size() && (std::isalnum(static_cast<unsigned char>(head[j])) || head[j] == '_' || head[j] == ':')) ++j;
    const std::string name = head.substr(i + 1, j - i - 1);
    if (name == "robot") return "urdf";
    if (name == "mujoco") return "mjcf";
    return "";
  }
  return "";
}

ModelImportResult import_model(const ModelImportRequest& rq) {
  if (rq.format == "urdf") return import_urdf(rq);
  if (rq.format == "mjcf") return import_mjcf(rq);
  throw InputError(rq.loc, "multibody", fmt::format("unknown model format '{}'", rq.format));
}

#ifndef TVSIM_HAVE_MUJOCO
bool mjcf_available() { return false; }

ModelImportResult import_mjcf(const ModelImportRequest& rq) {
  throw InputError(rq.loc.known() ? rq.loc : SourceLoc{rq.file, 1}, "mjcf",
                   fmt::format("'{}': this tvsim was built without MuJoCo (libmujoco-dev), which reads MJCF", rq.file));
}

std::vector<std::string> mjcf_trees(const ModelImportRequest& rq, bool*) {
  throw InputError({rq.file, 1}, "mjcf",
                   fmt::format("'{}': this tvsim was built without MuJoCo (libmujoco-dev), which reads MJCF", rq.file));
}
#endif

std::vector<std::string> ros_package_path() {
  std::vector<std::string> out;
  const char* env = std::getenv("ROS_PACKAGE_PATH");
  if (!env) return out;
  std::stringstream ss(env);
  std::string item;
  while (std::getline(ss, item, ':'))
    if (!item.empty()) out.push_back(item);
  return out;
}

namespace {

// The points a geometry covers, for a bounding box: its corners (box), its extreme
// points along the axes (sphere, cylinder, capsule), its vertices (an inline mesh), its
// origin (a mesh file, not loaded here).
void geometry_points(const GeometrySpec& g, const Pose& X, std::vector<Vec3>& out) {
  const Pose W = X * g.origin;
  auto add_box = [&](const Vec3& h) {
    for (int k = 0; k < 8; ++k) out.push_back(W.apply(Vec3((k & 1 ? 1 : -1) * h.x(), (k & 2 ? 1 : -1) * h.y(), (k & 4 ? 1 : -1) * h.z())));
  };
  switch (g.kind) {
    case GeometrySpec::Kind::Box: add_box(0.5 * g.size); break;
    case GeometrySpec::Kind::Sphere: add_box(Vec3::Constant(g.radius)); break;
    case GeometrySpec::Kind::Cylinder: add_box(Vec3(g.radius, g.radius, 0.5 * g.length)); break;
    case GeometrySpec::Kind::Capsule: add_box(Vec3(g.radius, g.radius, 0.5 * g.length + g.radius)); break;
    case GeometrySpec::Kind::Mesh:
      if (g.mesh_data) for (const Vec3& v : g.mesh_data->vertices) out.push_back(W.apply(v));
      else out.push_back(W.p);
      break;
    case GeometrySpec::Kind::Plane: break;  // unbounded
  }
}

// A bounding box of one multibody at its initial state (link frames, centres of mass and
// visuals; joints at q = 0, q0 of spherical joints ignored) [m].
void body_points(const MultibodySpec& mb, std::vector<Vec3>& out) {
  std::vector<Pose> X(mb.links.size());
  out.push_back(mb.base_pose.p);
  out.push_back(mb.base_pose.apply(mb.base_inertial.com));
  for (const auto& g : mb.base_visuals) geometry_points(g, mb.base_pose, out);
  for (size_t k = 0; k < mb.links.size(); ++k) {
    const LinkSpec& l = mb.links[k];
    Pose m;
    if (l.joint.type == JointType::Revolute) m.q = Quat(Eigen::AngleAxisd(l.joint.q0, l.joint.axis.normalized()));
    if (l.joint.type == JointType::Prismatic) m.p = l.joint.q0 * l.joint.axis.normalized();
    X[k] = (l.parent < 0 ? mb.base_pose : X[size_t(l.parent)]) * l.joint.origin * m;
    out.push_back(X[k].p);
    out.push_back(X[k].apply(l.inertial.com));
    for (const auto& g : l.visuals) geometry_points(g, X[k], out);
  }
}

// The default camera of a bare model: it frames the model's bounding box at the start
// (bodies and bounded world geometry) from the front right, above. A model with a
// floating base may move far: the camera follows its centre of mass and keeps its
// visuals at 60 % of the image height. A fixed-base model's camera stays, looking at the
// middle of everything its links can reach (a sphere about each base of the tree's
// length) and sized to hold it.
CameraSpec framing_camera(const SceneSpec& s, const std::string& path) {
  CameraSpec cam;
  cam.name = "view";
  cam.loc = {path, 1};
  const Vec3 dir = Vec3(1.6, -1.6, 0.9).normalized();
  const double half = std::tan(0.5 * cam.fovy) * 0.9;  // the image height's half-angle, a margin kept
  std::vector<Vec3> pts;
  bool floating = false;
  for (const auto& b : s.bodies) {
    body_points(b, pts);
    floating |= !b.fixed_base;
    if (b.fixed_base) {  // the reach about the base: the farthest point of the tree from it
      std::vector<Vec3> own;
      body_points(b, own);
      double reach = 0;
      for (const Vec3& p : own) reach = std::max(reach, (p - b.base_pose.p).norm());
      for (int k = 0; k < 3; ++k)
        for (double sgn : {-1.0, 1.0}) pts.push_back(b.base_pose.p + sgn * reach * Vec3::Unit(k));
    }
  }
  for (const auto& g : s.statics) geometry_points(g, Pose{}, pts);
  for (const auto& g : s.static_visuals) geometry_points(g, Pose{}, pts);
  Vec3 lo = pts.front(), hi = pts.front();
  for (const Vec3& p : pts) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
  const Vec3 centre = 0.5 * (lo + hi);
  const double radius = std::max(0.25, 0.5 * (hi - lo).norm());
  const double distance = radius / std::sin(half);
  if (floating) {
    const MultibodySpec* b = nullptr;
    for (const auto& x : s.bodies) if (!x.fixed_base && !b) b = &x;
    cam.mode = CameraSpec::Mode::Follow;
    cam.body = b->name;
    cam.track = CameraSpec::Track::Com;
    cam.eye = dir * distance;
    cam.fit = 0.6;
  } else {
    cam.mode = CameraSpec::Mode::Fixed;
    cam.target = centre;
    cam.eye = centre + dir * distance;
  }
  return cam;
}

}  // namespace

SceneSpec model_scene(const std::string& path, const ModelSceneOptions& o) {
  const std::string format = model_format(path);
  if (format.empty()) {
    throw InputError({path, 1}, "import", "not a URDF (<robot>) or MJCF (<mujoco>) model");
  }
  SceneSpec s;
  s.file = path;
  s.title = fs::path(path).stem().string();
  s.description = fmt::format("{} model {} run passively under gravity", format == "urdf" ? "URDF" : "MJCF", path);
  s.physics.dt = o.dt;
  s.physics.duration = o.duration;
  s.physics.loc = {path, 1};
  ModelImportRequest rq;
  rq.file = path;
  rq.format = format;
  rq.collisions = o.collisions.value_or(false);
  rq.fixed_base = o.fixed_base;
  rq.package_path = o.package_path;
  rq.allowed_roots = o.allowed_roots;
  rq.key = o.key;
  rq.loc = {};
  if (!o.key.empty() && format != "mjcf")
    throw InputError({}, "--key", "keyframes are MJCF's; a URDF has none (give --q0 and --qd0)");
  std::vector<std::string> roots{""};
  if (format == "mjcf") {
    bool world_contact = false;
    roots = mjcf_trees(rq, &world_contact);
    if (roots.empty()) throw InputError({path, 1}, "mjcf", "the model has no body that moves or has mass");
    // A model whose world has geoms that collide (a floor) is a world with contact: its
    // bodies collide too, unless asked otherwise.
    rq.collisions = o.collisions.value_or(world_contact);
  }
  bool first = true;
  for (const auto& root : roots) {
    ModelImportRequest r = rq;
    r.root = root;
    r.name = import_detail::clean_name(root.empty() ? s.title : root);
    if (r.name.empty()) r.name = "robot";
    for (int k = 2; s.body(r.name); ++k) r.name = fmt::format("{}_{}", import_detail::clean_name(root), k);
    ModelImportResult res = import_model(r);
    res.body.name = r.name;
    if (o.place) {
      res.body.base_pose = *o.place * res.body.base_pose;
      res.body.base_linear_velocity = o.place->q * res.body.base_linear_velocity;
    }
    if (first && res.physics) {
      s.physics.dt = res.physics->dt;
      s.physics.gravity = res.physics->gravity;
      s.physics.integrator = res.physics->integrator;
    }
    if (first) {  // the world's geoms, once for all trees
      for (GeometrySpec g : res.world_collisions) {
        if (o.place) g.origin = *o.place * g.origin;
        s.statics.push_back(std::move(g));
      }
      for (GeometrySpec g : res.world_visuals) {
        if (o.place) g.origin = *o.place * g.origin;
        s.static_visuals.push_back(std::move(g));
      }
    }
    first = false;
    for (size_t k = 0; k < res.record.files.size(); ++k) {
      const std::string& f = res.record.files[k];
      if (std::find(s.files.begin(), s.files.end(), f) != s.files.end()) continue;
      s.files.push_back(f);
      s.file_hashes.push_back(k < res.record.file_hashes.size() ? res.record.file_hashes[k] : std::string());
    }
    if (!s.imports.empty() && s.imports.back().file == res.record.file) {
      // several trees of one MJCF: one record
      ImportSpec& rec = s.imports.back();
      rec.bodies.push_back(r.name);
      for (const auto& b : res.record.base_links) rec.base_links.push_back(b);
      for (auto& w : res.record.warnings) {
        bool dup = false;
        for (const auto& x : rec.warnings)
          if (x.code == w.code && x.loc.line == w.loc.line && x.loc.file == w.loc.file && x.message == w.message) dup = true;
        if (!dup) rec.warnings.push_back(std::move(w));
      }
    } else {
      res.record.bodies = {r.name};
      s.imports.push_back(std::move(res.record));
    }
    s.bodies.push_back(std::move(res.body));
  }
  // The initial state given on the command line, by joint name over every tree.
  std::vector<MultibodySpec*> all;
  for (auto& b : s.bodies) all.push_back(&b);
  if (!o.q0.empty()) set_joint_values(all, parse_joint_values(o.q0, {}, "--q0", "--q0"), false, {}, "--q0", "--q0");
  if (!o.qd0.empty()) set_joint_values(all, parse_joint_values(o.qd0, {}, "--qd0", "--qd0"), true, {}, "--qd0", "--qd0");
  if (o.velocity || o.angular_velocity) {
    const char* opt = o.velocity ? "--velocity" : "--angular-velocity";
    std::vector<MultibodySpec*> floating;
    for (auto* b : all) if (!b->fixed_base) floating.push_back(b);
    if (floating.size() != 1)
      throw InputError({}, opt,
                       fmt::format("the model has {} floating bases; {} sets the one floating base's velocity (write a "
                                   "scene for several)", floating.size(), opt));
    if (o.velocity) floating.front()->base_linear_velocity = *o.velocity;
    if (o.angular_velocity) floating.front()->base_angular_velocity = *o.angular_velocity;
  }
  s.cameras.push_back(framing_camera(s, path));
  if (!s.statics.empty() || rq.collisions) {
    // contact: Bullet's stepping, whatever the model's integrator
    if (s.physics.integrator != Integrator::Auto && !s.imports.empty())
      s.imports.front().warnings.push_back(
          {"contact", "option", "the model has contact (its world's geoms collide): it runs on Bullet's stepping "
                                "(semi-implicit Euler at its timestep), not RK4; --collisions false runs it without "
                                "contact on RK4", {path, 1}});
    s.physics.integrator = Integrator::Auto;
  }
  for (const auto& body : s.bodies) {
    bool joints = false;
    for (const auto& l : body.links) joints |= l.joint.type == JointType::Revolute || l.joint.type == JointType::Prismatic;
    if (joints) {
      PlotSpec q;
      q.name = body.name + "_q";
      q.title = body.name + ": joint positions";
      q.channels = {body.name + ".*.q"};
      q.loc = {path, 1};
      s.plots.push_back(q);
      PlotSpec qd = q;
      qd.name = body.name + "_qd";
      qd.title = body.name + ": joint rates";
      qd.channels = {body.name + ".*.qd"};
      s.plots.push_back(qd);
    }
    if (!body.fixed_base) {
      PlotSpec z;
      z.name = body.name + "_base";
      z.title = body.name + ": base position";
      z.channels = {body.name + ".base.x", body.name + ".base.y", body.name + ".base.z"};
      z.loc = {path, 1};
      s.plots.push_back(z);
    }
  }
  return s;
}

std::string format_warning(const ImportWarningSpec& w) {
  const std::string where = w.loc.known() ? (w.loc.line > 0 ? fmt::format("{}:{}: ", w.loc.file, w.loc.line)
                                                            : fmt::format("{}: ", w.loc.file))
                                          : std::string();
  return fmt::format("{}warning: <{}>: [{}] {}", where, w.element, w.code, w.message);
}

namespace {

const char* joint_type_name(JointType t) {
  switch (t) {
    case JointType::Revolute: return "revolute";
    case JointType::Prismatic: return "prismatic";
    case JointType::Spherical: return "spherical";
    case JointType::Fixed: return "fixed";
  }
  return "?";
}

}  // namespace

std::string import_report(const SceneSpec& spec) {
  std::string out;
  for (const auto& rec : spec.imports) {
    out += fmt::format("imported {} {} ({} file{} read, {} warning{})\n", rec.format == "urdf" ? "URDF" : "MJCF",
                       rec.file, rec.files.size(), rec.files.size() == 1 ? "" : "s", rec.warnings.size(),
                       rec.warnings.size() == 1 ? "" : "s");
    for (size_t bi = 0; bi < rec.bodies.size(); ++bi) {
      const MultibodySpec* mb = spec.body(rec.bodies[bi]);
      if (!mb) continue;
      double total = mb->base_inertial.mass;
      for (const auto& l : mb->links) total += l.inertial.mass;
      const long dof = mb->joint_dofs();
      out += fmt::format("  body '{}': {} base, {} links, {} joint dof{}, total mass {:.6g} kg\n", mb->name,
                         mb->fixed_base ? "fixed" : "floating", mb->links.size(), dof, mb->fixed_base ? "" : " + 6",
                         total);
      const std::string base_link = bi < rec.base_links.size() ? rec.base_links[bi] : "";
      out += fmt::format("    base{}  mass {:.6g} kg\n", base_link.empty() ? "" : " (" + base_link + ")",
                         mb->base_inertial.mass);
      std::vector<int> depth(mb->links.size(), 0);
      for (size_t k = 0; k < mb->links.size(); ++k) {
        const LinkSpec& l = mb->links[k];
        depth[k] = l.parent < 0 ? 1 : depth[size_t(l.parent)] + 1;
        const JointSpec& j = l.joint;
        std::string what = fmt::format("{} '{}'", joint_type_name(j.type), j.name);
        if (j.type == JointType::Revolute || j.type == JointType::Prismatic) {
          const char* u = j.type == JointType::Revolute ? "rad" : "m";
          what += fmt::format(" axis ({:.4g} {:.4g} {:.4g})", j.axis.x(), j.axis.y(), j.axis.z());
          if (j.limited) what += fmt::format(" limits [{:.6g}, {:.6g}] {}", j.lower, j.upper, u);
          if (j.effort_limit > 0) what += fmt::format(" effort {:.6g} {}", j.effort_limit, j.type == JointType::Revolute ? "N m" : "N");
          if (j.velocity_limit > 0) what += fmt::format(" velocity {:.6g} {}/s", j.velocity_limit, u);
          if (j.viscous > 0) what += fmt::format(" damping {:.6g}", j.viscous);
          if (j.coulomb > 0) what += fmt::format(" friction {:.6g}", j.coulomb);
          if (j.stiffness > 0) what += fmt::format(" stiffness {:.6g} (ref {:.6g})", j.stiffness, j.spring_ref);
          if (j.armature > 0) what += fmt::format(" armature {:.6g}", j.armature);
        }
        out += fmt::format("    {}{}  mass {:.6g} kg  <- {}\n", std::string(size_t(2 * depth[k] - 2), ' '), l.name,
                           l.inertial.mass, what);
      }
    }
    for (const auto& w : rec.warnings) out += format_warning(w) + "\n";
  }
  return out;
}

}  // namespace tvsim
