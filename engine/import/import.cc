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

namespace tvsim {

namespace fs = std::filesystem;

std::string model_format(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  // The root element's name: the first '<' not followed by '?' or '!'.
  std::string head(8192, '\0');
  in.read(head.data(), std::streamsize(head.size()));
  head.resize(size_t(in.gcount()));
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

std::vector<std::string> mjcf_trees(const std::string& path) {
  throw InputError({path, 1}, "mjcf",
                   fmt::format("'{}': this tvsim was built without MuJoCo (libmujoco-dev), which reads MJCF", path));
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

// Largest distance from the base origin of any link origin or centre of mass at q = 0 [m].
double extent(const MultibodySpec& mb) {
  std::vector<Pose> X(mb.links.size());
  double r = mb.base_inertial.com.norm();
  for (size_t k = 0; k < mb.links.size(); ++k) {
    const LinkSpec& l = mb.links[k];
    const Pose parent = l.parent < 0 ? Pose{} : X[size_t(l.parent)];
    X[k] = parent * l.joint.origin;
    r = std::max({r, X[k].p.norm(), X[k].apply(l.inertial.com).norm()});
  }
  return r;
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
  rq.collisions = o.collisions;
  rq.fixed_base = o.fixed_base;
  rq.package_path = o.package_path;
  rq.allowed_roots = o.allowed_roots;
  rq.loc = {};
  std::vector<std::string> roots{""};
  if (format == "mjcf") {
    roots = mjcf_trees(path);
    if (roots.empty()) throw InputError({path, 1}, "mjcf", "the model has no body that moves or has mass");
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
    if (first && res.physics) {
      s.physics.dt = res.physics->dt;
      s.physics.gravity = res.physics->gravity;
      s.physics.integrator = res.physics->integrator;
    }
    first = false;
    for (const auto& f : res.record.files)
      if (std::find(s.files.begin(), s.files.end(), f) == s.files.end()) s.files.push_back(f);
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
  const MultibodySpec& b = s.bodies.front();
  CameraSpec cam;
  cam.name = "view";
  cam.mode = CameraSpec::Mode::LookAt;
  cam.body = b.name;
  const double r = std::max(0.5, extent(b));
  cam.eye = b.base_pose.p + Vec3(1.6 * r, -1.6 * r, 0.9 * r);
  cam.loc = {path, 1};
  s.cameras.push_back(cam);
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
