// URDF -> MultibodySpec with urdfdom. urdfdom gives the model but no line numbers and
// ignores what it does not know (transmissions, gazebo extensions, ...): a pass over the
// same text with engine/xml finds every element's line, checks what urdfdom would refuse
// with a vague message (so the error names the line), and reports what urdfdom or tvsim
// leave out. Mapping (scenes/README.md, "Imported models"):
//   root link                  the base (a massless root "world" with one fixed or floating
//                              joint is dropped: its child is the base, at the joint's origin)
//   link                       a link: its parent joint, inertial, visuals, collisions
//   revolute / continuous      revolute joint, with / without position limits
//   prismatic / fixed          prismatic / fixed joint
//   floating                   only from the root: a floating base
//   planar                     refused
//   limit effort / velocity    actuator limits (effort_limit, velocity_limit)
//   dynamics damping/friction  viscous / Coulomb joint friction
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>

#include <console_bridge/console.h>
#include <fmt/format.h>
#include <urdf_parser/urdf_parser.h>

#include "tvsim/error.h"
#include "engine/import/common.h"
#include "engine/import/import.h"
#include "engine/spec/multibody_checks.h"

namespace tvsim {
namespace {

namespace fs = std::filesystem;
using namespace import_detail;
using XMLElement = xml::Element;

// ------------------------------------------------------------------ lines of the text
struct GeomLines {
  int line = 0;       // <visual> / <collision>
  int mesh = 0;       // its <mesh>, if any
  int material = 0;   // <material> inside a visual
};

struct LinkLines {
  int line = 0, inertial = 0, inertia = 0;
  std::vector<GeomLines> visuals, collisions;
};

struct JointLines {
  int line = 0;
  std::string type, parent, child;
  std::map<std::string, int> children;  // first line of each child element by tag
};

struct UrdfText {
  std::string file;
  int robot = 1;
  std::map<std::string, LinkLines> links;
  std::map<std::string, JointLines> joints;
  std::vector<std::string> link_order, joint_order;
};

std::string attr(const XMLElement* e, const char* name) {
  const xml::Attribute* a = e->attribute(name);
  return a ? a->value : "";
}

std::optional<std::vector<double>> numbers(const std::string& text) {
  std::vector<double> out;
  std::istringstream is(text);
  std::string tok;
  while (is >> tok) {
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end != '\0' || !std::isfinite(v)) return std::nullopt;
    out.push_back(v);
  }
  return out;
}

// Checks a numeric attribute urdfdom would read (count numbers, or 1); absent is fine.
void check_number(const XMLElement* e, const std::string& file, const char* name, int count = 1) {
  const xml::Attribute* a = e->attribute(name);
  if (!a) return;
  auto n = numbers(a->value);
  if (!n || int(n->size()) != count)
    throw InputError({file, a->line}, e->name(),
                     count == 1 ? fmt::format("attribute '{}': expected a finite number, got '{}'", name, a->value)
                                : fmt::format("attribute '{}': expected {} numbers, got '{}'", name, count, a->value));
}

void require_attr(const XMLElement* e, const std::string& file, const char* name, const std::string& why = "") {
  if (!e->attribute(name))
    throw InputError({file, e->line()}, e->name(), fmt::format("missing attribute '{}'{}", name, why));
}

void check_origin(const XMLElement* parent, const std::string& file) {
  if (const XMLElement* o = parent->child("origin")) {
    check_number(o, file, "xyz", 3);
    check_number(o, file, "rpy", 3);
  }
}

GeomLines geometry_lines(const XMLElement* g, const std::string& file, Diagnostics& d, bool visual) {
  GeomLines out;
  out.line = g->line();
  check_origin(g, file);
  const XMLElement* geo = g->child("geometry");
  if (!geo) throw InputError({file, g->line()}, g->name(), "missing <geometry>");
  const XMLElement* shape = geo->child();
  if (!shape) throw InputError({file, geo->line()}, "geometry", "expected <box>, <cylinder>, <sphere> or <mesh>");
  const std::string k = shape->name();
  const SourceLoc at{file, shape->line()};
  if (k == "box") {
    require_attr(shape, file, "size");
    check_number(shape, file, "size", 3);
  } else if (k == "cylinder") {
    require_attr(shape, file, "radius");
    require_attr(shape, file, "length");
    check_number(shape, file, "radius");
    check_number(shape, file, "length");
  } else if (k == "sphere") {
    require_attr(shape, file, "radius");
    check_number(shape, file, "radius");
  } else if (k == "mesh") {
    require_attr(shape, file, "filename");
    check_number(shape, file, "scale", 3);
    out.mesh = shape->line();
  } else {
    throw InputError(at, k, "unknown geometry (URDF has box, cylinder, sphere and mesh)");
  }
  if (shape->next())
    d.warn("geometry", shape->next()->name(), {file, shape->next()->line()},
           "a second shape in one <geometry>: only the first is used");
  for (const XMLElement* c = g->child(); c; c = c->next()) {
    const std::string t = c->name();
    if (t == "origin" || t == "geometry") continue;
    if (t == "material" && visual) {
      out.material = c->line();
      if (const XMLElement* col = c->child("color")) check_number(col, file, "rgba", 4);
      continue;
    }
    d.warn("unknown-element", t, {file, c->line()}, fmt::format("not part of URDF's <{}>; ignored", g->name()));
  }
  return out;
}

// Attributes urdfdom reads, per element; any other is reported (it would be ignored).
void check_attributes(const XMLElement* root, const std::string& file, Diagnostics& d) {
  static const std::map<std::string, std::set<std::string>> known{
      {"robot", {"name", "version"}},
      {"link", {"name"}},
      {"joint", {"name", "type"}},
      {"origin", {"xyz", "rpy"}},
      {"mass", {"value"}},
      {"inertia", {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"}},
      {"axis", {"xyz"}},
      {"limit", {"lower", "upper", "effort", "velocity"}},
      {"dynamics", {"damping", "friction"}},
      {"parent", {"link"}},
      {"child", {"link"}},
      {"mimic", {"joint", "multiplier", "offset"}},
      {"safety_controller", {"soft_lower_limit", "soft_upper_limit", "k_position", "k_velocity"}},
      {"calibration", {"rising", "falling", "reference_position"}},
      {"visual", {"name"}},
      {"collision", {"name"}},
      {"geometry", {}},
      {"inertial", {}},
      {"box", {"size"}},
      {"cylinder", {"radius", "length"}},
      {"sphere", {"radius"}},
      {"mesh", {"filename", "scale"}},
      {"material", {"name"}},
      {"color", {"rgba"}},
      {"texture", {"filename"}},
  };
  std::function<void(const XMLElement*)> walk = [&](const XMLElement* e) {
    const std::string tag = e->name();
    if (tag == "gazebo" || tag == "transmission") return;  // reported whole
    auto it = known.find(tag);
    if (it != known.end()) {
      for (const xml::Attribute& a : e->attributes()) {
        const std::string& n = a.name;
        if (it->second.count(n) || n.rfind("xmlns", 0) == 0 || n.find(':') != std::string::npos) continue;
        d.warn("unknown-attribute", tag, {file, a.line},
               fmt::format("attribute '{}' is not part of URDF's <{}>; ignored", n, tag));
      }
    }
    for (const XMLElement* c = e->child(); c; c = c->next()) walk(c);
  };
  walk(root);
}

UrdfText scan(const XMLElement* robot, const std::string& file, Diagnostics& d) {
  check_attributes(robot, file, d);
  UrdfText t;
  t.file = file;
  t.robot = robot->line();
  require_attr(robot, file, "name");
  for (const XMLElement* e = robot->child(); e; e = e->next()) {
    const std::string tag = e->name();
    const SourceLoc at{file, e->line()};
    if (tag == "link") {
      require_attr(e, file, "name");
      const std::string name = attr(e, "name");
      if (t.links.count(name))
        throw InputError(at, "link", fmt::format("a second link named '{}' (first at line {})", name, t.links[name].line));
      LinkLines L;
      L.line = e->line();
      for (const XMLElement* c = e->child(); c; c = c->next()) {
        const std::string ct = c->name();
        if (ct == "inertial") {
          if (L.inertial)
            d.warn("inertial", "inertial", {file, c->line()}, "a second <inertial> in one link: only the first is used");
          L.inertial = c->line();
          check_origin(c, file);
          const XMLElement* m = c->child("mass");
          if (!m) throw InputError({file, c->line()}, "inertial", "missing <mass value=\"...\"/>");
          require_attr(m, file, "value");
          check_number(m, file, "value");
          const XMLElement* in = c->child("inertia");
          if (!in) throw InputError({file, c->line()}, "inertial", "missing <inertia ixx= ixy= ixz= iyy= iyz= izz=/>");
          for (const char* a : {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"}) {
            require_attr(in, file, a);
            check_number(in, file, a);
          }
          L.inertia = in->line();
        } else if (ct == "visual") {
          L.visuals.push_back(geometry_lines(c, file, d, true));
        } else if (ct == "collision") {
          L.collisions.push_back(geometry_lines(c, file, d, false));
        } else {
          d.warn("unknown-element", ct, {file, c->line()}, "not part of URDF's <link>; ignored");
        }
      }
      t.links[name] = L;
      t.link_order.push_back(name);
    } else if (tag == "joint") {
      require_attr(e, file, "name");
      require_attr(e, file, "type");
      const std::string name = attr(e, "name");
      if (t.joints.count(name))
        throw InputError(at, "joint", fmt::format("a second joint named '{}' (first at line {})", name, t.joints[name].line));
      JointLines J;
      J.line = e->line();
      J.type = attr(e, "type");
      static const std::set<std::string> types{"revolute", "continuous", "prismatic", "fixed", "floating", "planar"};
      if (!types.count(J.type))
        throw InputError({file, e->attribute("type")->line}, "joint",
                         fmt::format("attribute 'type': unknown joint type '{}' (expected revolute, continuous, "
                                     "prismatic, fixed, floating or planar)", J.type));
      if (J.type == "planar")
        throw InputError(at, "joint",
                         fmt::format("joint '{}': planar joints are not supported (tvsim's joints are revolute, "
                                     "prismatic, spherical, fixed and a floating base)", name));
      for (const XMLElement* c = e->child(); c; c = c->next()) {
        const std::string ct = c->name();
        if (!J.children.count(ct)) J.children[ct] = c->line();
        if (ct == "parent") { require_attr(c, file, "link"); J.parent = attr(c, "link"); }
        else if (ct == "child") { require_attr(c, file, "link"); J.child = attr(c, "link"); }
        else if (ct == "origin") { check_number(c, file, "xyz", 3); check_number(c, file, "rpy", 3); }
        else if (ct == "axis") {
          check_number(c, file, "xyz", 3);
          if (auto n = numbers(attr(c, "xyz")); n && n->size() == 3 && (*n)[0] == 0 && (*n)[1] == 0 && (*n)[2] == 0)
            throw InputError({file, c->line()}, "axis", "the joint axis has zero length");
        } else if (ct == "limit") {
          for (const char* a : {"lower", "upper", "effort", "velocity"}) check_number(c, file, a);
        } else if (ct == "dynamics") {
          check_number(c, file, "damping");
          check_number(c, file, "friction");
        } else if (ct == "mimic") {
          require_attr(c, file, "joint");
        } else if (ct == "safety_controller") {
          require_attr(c, file, "k_velocity");
        } else if (ct == "calibration") {
        } else {
          d.warn("unknown-element", ct, {file, c->line()}, "not part of URDF's <joint>; ignored");
        }
      }
      if (!J.children.count("parent")) throw InputError(at, "joint", fmt::format("joint '{}': missing <parent link=\"...\"/>", name));
      if (!J.children.count("child")) throw InputError(at, "joint", fmt::format("joint '{}': missing <child link=\"...\"/>", name));
      if ((J.type == "revolute" || J.type == "prismatic") && !J.children.count("limit"))
        throw InputError(at, "joint",
                         fmt::format("joint '{}': a {} joint needs <limit lower=\"...\" upper=\"...\" effort=\"...\" "
                                     "velocity=\"...\"/> (use type=\"continuous\" for an unlimited revolute joint)",
                                     name, J.type));
      if (J.children.count("limit")) {
        const XMLElement* lim = e->child("limit");
        if (J.type == "revolute" || J.type == "prismatic" || J.type == "continuous") {
          require_attr(lim, file, "effort");
          require_attr(lim, file, "velocity");
        }
      }
      t.joints[name] = J;
      t.joint_order.push_back(name);
    } else if (tag == "material") {
      require_attr(e, file, "name");
      if (const XMLElement* col = e->child("color")) check_number(col, file, "rgba", 4);
    } else if (tag == "transmission") {
      d.warn("transmission", tag, at,
             fmt::format("transmission '{}' is not represented: every joint takes a torque directly (no gear "
                         "ratio, no actuator model)", attr(e, "name")));
    } else if (tag == "gazebo") {
      d.warn("gazebo", tag, at, "Gazebo extensions are not represented");
    } else {
      d.warn("unknown-element", tag, at, "not part of URDF's <robot>; ignored");
    }
  }
  if (t.links.empty()) throw InputError({file, t.robot}, "robot", "the robot has no <link>");
  // The tree: every joint's links exist, each link has at most one parent, one root.
  std::map<std::string, std::string> parent_of;
  for (const auto& jn : t.joint_order) {
    const JointLines& J = t.joints[jn];
    for (const auto& [which, name] : {std::pair<const char*, std::string>{"parent", J.parent}, {"child", J.child}})
      if (!t.links.count(name))
        throw InputError({file, J.children.at(which)}, which,
                         fmt::format("joint '{}': no link named '{}'", jn, name));
    if (J.parent == J.child)
      throw InputError({file, J.line}, "joint", fmt::format("joint '{}' connects link '{}' to itself", jn, J.child));
    if (parent_of.count(J.child))
      throw InputError({file, J.line}, "joint",
                       fmt::format("joint '{}': link '{}' already has a parent joint (a URDF is a tree)", jn, J.child));
    parent_of[J.child] = jn;
  }
  std::vector<std::string> roots;
  for (const auto& l : t.link_order) if (!parent_of.count(l)) roots.push_back(l);
  if (roots.size() > 1)
    throw InputError({file, t.links[roots[1]].line}, "link",
                     fmt::format("link '{}' is a second root (it is no joint's child; the first root is '{}')", roots[1],
                                 roots[0]));
  // Every link must hang from the root. With one parent per link and one root, a link
  // the root does not reach lies on a loop or below one: find the loop by walking up
  // from the first such link (iteratively) and name it at its first joint in the file.
  std::set<std::string> reached;
  if (!roots.empty()) {
    std::map<std::string, std::vector<std::string>> children;
    for (const auto& jn : t.joint_order) children[t.joints[jn].parent].push_back(t.joints[jn].child);
    std::vector<std::string> stack{roots[0]};
    while (!stack.empty()) {
      const std::string l = stack.back();
      stack.pop_back();
      if (!reached.insert(l).second) continue;
      for (const auto& c : children[l]) stack.push_back(c);
    }
  }
  for (const auto& start : t.link_order) {
    if (reached.count(start)) continue;
    std::vector<std::string> path;
    std::map<std::string, size_t> seen;
    std::string l = start;
    while (!seen.count(l)) {
      seen[l] = path.size();
      path.push_back(l);
      l = t.joints[parent_of.at(l)].parent;
    }
    // path[seen[l]..] is the loop, each link the parent's child: list it parent first
    std::vector<std::string> loop(path.begin() + long(seen[l]), path.end());
    std::reverse(loop.begin(), loop.end());
    int line = 0;
    std::string first;
    for (const auto& c : loop) {
      const JointLines& J = t.joints[parent_of.at(c)];
      if (line == 0 || J.line < line) { line = J.line; first = parent_of.at(c); }
    }
    // start the list at the first joint's parent
    const auto from = std::find(loop.begin(), loop.end(), t.joints[first].parent);
    if (from != loop.end()) std::rotate(loop.begin(), from, loop.end());
    std::string chain;
    for (const auto& c : loop) chain += "'" + c + "' -> ";
    chain += "'" + loop.front() + "'";
    throw InputError({file, line}, "joint",
                     roots.empty()
                         ? fmt::format("joint '{}': links {} form a loop and the robot has no root link (a URDF is a "
                                       "tree)", first, chain)
                         : fmt::format("joint '{}': links {} form a loop apart from the root link '{}' (a URDF is a "
                                       "tree; the loop and what hangs from it are not reached from the root)",
                                       first, chain, roots[0]));
  }
  return t;
}

// ------------------------------------------------------------------ urdfdom's messages
class Capture : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages.push_back(text);
  }
  std::vector<std::string> messages;
};

std::mutex& urdfdom_mutex() {
  static std::mutex m;
  return m;
}

urdf::ModelInterfaceSharedPtr parse_with_urdfdom(const std::string& text, std::vector<std::string>& messages) {
  std::lock_guard<std::mutex> lock(urdfdom_mutex());
  Capture cap;
  console_bridge::useOutputHandler(&cap);
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_WARN);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(text);
  } catch (const std::exception& e) {
    cap.messages.push_back(e.what());
  }
  console_bridge::restorePreviousOutputHandler();
  messages = cap.messages;
  return model;
}

// The line an urdfdom message is about: the first "[name]" in it that names a link or a joint.
int line_of_message(const std::string& msg, const UrdfText& t) {
  for (size_t i = msg.find('['); i != std::string::npos; i = msg.find('[', i + 1)) {
    const size_t j = msg.find(']', i);
    if (j == std::string::npos) break;
    const std::string name = msg.substr(i + 1, j - i - 1);
    if (auto it = t.joints.find(name); it != t.joints.end()) return it->second.line;
    if (auto it = t.links.find(name); it != t.links.end()) return it->second.line;
  }
  return t.robot;
}

// ------------------------------------------------------------------ mapping
Pose pose_of(const urdf::Pose& p) {
  Pose out;
  out.p = Vec3(p.position.x, p.position.y, p.position.z);
  out.q = Quat(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized();
  return out;
}

class UrdfBuilder {
 public:
  UrdfBuilder(const ModelImportRequest& rq, const UrdfText& t, const urdf::ModelInterface& m, ModelImportResult& out)
      : rq_(rq), t_(t), m_(m), out_(out), d_(out.record), names_(d_) {}

  void build() {
    MultibodySpec& mb = out_.body;
    mb.name = rq_.name;
    mb.loc = rq_.loc;
    mb.source = rq_.file;
    urdf::LinkConstSharedPtr root = m_.getRoot();
    // A massless, shapeless root with one fixed or floating joint is a name for the world.
    urdf::LinkConstSharedPtr base = root;
    std::optional<bool> fixed_by_model;
    if (!root->inertial && root->visual_array.empty() && root->collision_array.empty() &&
        root->child_joints.size() == 1 &&
        (root->child_joints[0]->type == urdf::Joint::FIXED || root->child_joints[0]->type == urdf::Joint::FLOATING)) {
      const urdf::JointSharedPtr& j = root->child_joints[0];
      base = m_.getLink(j->child_link_name);
      mb.base_pose = pose_of(j->parent_to_joint_origin_transform);
      fixed_by_model = j->type == urdf::Joint::FIXED;
    }
    base_name_ = base->name;
    mb.fixed_base = rq_.fixed_base.value_or(fixed_by_model.value_or(true));
    const LinkLines& BL = t_.links.at(base->name);
    mb.base_inertial = inertial(*base, BL);
    geometries(*base, BL, mb.base_visuals, mb.base_collisions);
    children(*base, -1);
    for (const auto& jn : t_.joint_order) {
      const urdf::JointConstSharedPtr j = m_.getJoint(jn);
      if (j && j->type == urdf::Joint::FLOATING && !(base != root && root->child_joints[0]->name == jn))
        throw InputError({t_.file, t_.joints.at(jn).line}, "joint",
                         fmt::format("joint '{}': a floating joint must join the root link to its only child (a "
                                     "floating base); tvsim has no 6-dof joint inside a tree", jn));
    }
    if (collisions_skipped_ > 0)
      d_.warn("collision", "collision", first_collision_,
              fmt::format("{} <collision> element{} not imported (collisions are off: give collisions=\"true\" to "
                          "import them; contact then needs Bullet's stepping)", collisions_skipped_,
                          collisions_skipped_ == 1 ? "" : "s"));
    check_masses(mb);
    check_joint_dofs(mb, {t_.file, t_.robot}, "robot");
    check_composite_finite(mb);
  }

  const std::string& base_name() const { return base_name_; }

 private:
  SourceLoc at(int line) const { return {t_.file, line}; }

  InertialSpec inertial(const urdf::Link& l, const LinkLines& L) {
    InertialSpec in;
    in.loc = at(L.inertial ? L.inertial : L.line);
    if (!l.inertial) {
      in.mass = 0.0;
      in.inertia = Mat3::Zero();
      return in;
    }
    const urdf::Inertial& u = *l.inertial;
    const Pose p = pose_of(u.origin);
    in.mass = u.mass;
    in.com = p.p;
    Mat3 I;
    I << u.ixx, u.ixy, u.ixz, u.ixy, u.iyy, u.iyz, u.ixz, u.iyz, u.izz;
    const Mat3 R = p.q.toRotationMatrix();
    in.inertia = R * I * R.transpose();
    if (in.mass == 0.0) {
      if (I.cwiseAbs().maxCoeff() > 0.0)
        d_.warn("inertia", "inertial", in.loc,
                fmt::format("link '{}' has mass 0 and a non-zero inertia: it is taken as massless", l.name));
      in.inertia = Mat3::Zero();
    }
    check_inertial(in, fmt::format("link '{}'", l.name), "inertial");
    return in;
  }

  GeometrySpec shape(const urdf::Geometry& g, const Pose& origin, const GeomLines& lines, const std::string& element) {
    GeometrySpec s;
    s.loc = at(lines.line);
    s.origin = origin;
    switch (g.type) {
      case urdf::Geometry::BOX: {
        const auto& b = static_cast<const urdf::Box&>(g);
        s.kind = GeometrySpec::Kind::Box;
        s.size = Vec3(b.dim.x, b.dim.y, b.dim.z);
        if (!(s.size.minCoeff() > 0.0)) throw InputError(s.loc, element, "box size must be > 0 in every direction");
        break;
      }
      case urdf::Geometry::SPHERE:
        s.kind = GeometrySpec::Kind::Sphere;
        s.radius = static_cast<const urdf::Sphere&>(g).radius;
        if (!(s.radius > 0.0)) throw InputError(s.loc, element, "sphere radius must be > 0");
        break;
      case urdf::Geometry::CYLINDER: {
        const auto& c = static_cast<const urdf::Cylinder&>(g);
        s.kind = GeometrySpec::Kind::Cylinder;
        s.radius = c.radius;
        s.length = c.length;
        if (!(s.radius > 0.0 && s.length > 0.0)) throw InputError(s.loc, element, "cylinder radius and length must be > 0");
        break;
      }
      case urdf::Geometry::MESH: {
        const auto& m = static_cast<const urdf::Mesh&>(g);
        s.kind = GeometrySpec::Kind::Mesh;
        const SourceLoc ml = at(lines.mesh ? lines.mesh : lines.line);
        s.mesh = resolve_asset(m.filename, rq_.file, rq_, ml, "mesh");
        s.scale = Vec3(m.scale.x, m.scale.y, m.scale.z);
        if (!(s.scale.minCoeff() > 0.0))
          throw InputError(ml, "mesh", "scale must be > 0 in every direction (tvsim does not mirror meshes)");
        if (std::find(out_.record.files.begin(), out_.record.files.end(), s.mesh) == out_.record.files.end())
          out_.record.files.push_back(s.mesh);
        break;
      }
    }
    return s;
  }

  void geometries(const urdf::Link& l, const LinkLines& L, std::vector<GeometrySpec>& visuals,
                  std::vector<GeometrySpec>& collisions) {
    for (size_t k = 0; k < l.visual_array.size(); ++k) {
      const urdf::Visual& v = *l.visual_array[k];
      const GeomLines lines = k < L.visuals.size() ? L.visuals[k] : GeomLines{L.line, 0, 0};
      if (!v.geometry) continue;
      GeometrySpec g = shape(*v.geometry, pose_of(v.origin), lines, "visual");
      if (v.material) {
        const urdf::Color& c = v.material->color;
        g.rgba = Vec4(c.r, c.g, c.b, c.a);
        g.rgba_set = true;
        if (!v.material->texture_filename.empty())
          d_.warn("texture", "material", at(lines.material ? lines.material : lines.line),
                  fmt::format("texture '{}' is not drawn (tvsim colours visuals by rgba only)",
                              v.material->texture_filename));
      }
      visuals.push_back(std::move(g));
    }
    for (size_t k = 0; k < l.collision_array.size(); ++k) {
      const urdf::Collision& c = *l.collision_array[k];
      const GeomLines lines = k < L.collisions.size() ? L.collisions[k] : GeomLines{L.line, 0, 0};
      if (!c.geometry) continue;
      if (!rq_.collisions) {
        if (collisions_skipped_++ == 0) first_collision_ = at(lines.line);
        continue;
      }
      collisions.push_back(shape(*c.geometry, pose_of(c.origin), lines, "collision"));
    }
  }

  // The links below `link` (spec index parent, -1 = base), depth first in the order their
  // joints appear in the file. An explicit stack, not recursion: a chain of 10,000 links
  // must not take 10,000 stack frames.
  void children(const urdf::Link& link, int parent) {
    struct Pending {
      urdf::JointSharedPtr joint;
      int parent;
    };
    std::vector<Pending> stack;
    auto push_children = [&](const urdf::Link& l, int p) {
      std::vector<urdf::JointSharedPtr> js = l.child_joints;
      std::sort(js.begin(), js.end(), [&](const auto& a, const auto& b) {
        return t_.joints.at(a->name).line < t_.joints.at(b->name).line;
      });
      for (auto it = js.rbegin(); it != js.rend(); ++it) stack.push_back({*it, p});  // the first on top
    };
    push_children(link, parent);
    while (!stack.empty()) {
      const Pending top = std::move(stack.back());
      stack.pop_back();
      const urdf::JointSharedPtr& j = top.joint;
      if (j->type == urdf::Joint::FLOATING) continue;  // refused in build() unless it made the base
      const urdf::LinkConstSharedPtr child = m_.getLink(j->child_link_name);
      const JointLines& JL = t_.joints.at(j->name);
      const LinkLines& LL = t_.links.at(child->name);
      LinkSpec ls;
      ls.loc = at(LL.line);
      ls.name = names_.link(child->name, "link", ls.loc);
      ls.parent = top.parent;
      ls.joint = joint(*j, JL);
      ls.inertial = inertial(*child, LL);
      geometries(*child, LL, ls.visuals, ls.collisions);
      out_.body.links.push_back(std::move(ls));
      push_children(*child, int(out_.body.links.size()) - 1);
    }
  }

  JointSpec joint(const urdf::Joint& j, const JointLines& JL) {
    JointSpec s;
    s.loc = at(JL.line);
    s.name = names_.joint(j.name, "joint", s.loc);
    s.origin = pose_of(j.parent_to_joint_origin_transform);
    auto child_line = [&](const char* tag) {
      auto it = JL.children.find(tag);
      return at(it == JL.children.end() ? JL.line : it->second);
    };
    switch (j.type) {
      case urdf::Joint::REVOLUTE: case urdf::Joint::CONTINUOUS: s.type = JointType::Revolute; break;
      case urdf::Joint::PRISMATIC: s.type = JointType::Prismatic; break;
      default: s.type = JointType::Fixed; break;
    }
    const bool moving = s.type != JointType::Fixed;
    s.actuated = moving;
    if (moving) {
      Vec3 a(j.axis.x, j.axis.y, j.axis.z);
      if (!(a.norm() > 1e-12)) throw InputError(child_line("axis"), "axis", fmt::format("joint '{}': zero axis", j.name));
      s.axis = a.normalized();
    }
    if (j.limits && moving) {
      const urdf::JointLimits& L = *j.limits;
      if (j.type != urdf::Joint::CONTINUOUS) {
        if (L.lower > L.upper)
          throw InputError(child_line("limit"), "limit",
                           fmt::format("joint '{}': upper ({}) is below lower ({})", j.name, L.upper, L.lower));
        s.limited = true;
        s.lower = L.lower;
        s.upper = L.upper;
        if (0.0 < L.lower || 0.0 > L.upper) {
          s.q0 = 0.0 < L.lower ? L.lower : L.upper;
          d_.warn("initial-position", "limit", child_line("limit"),
                  fmt::format("joint '{}': q = 0 is outside [{}, {}]; it starts at {}", j.name, L.lower, L.upper, s.q0));
        }
        if (L.lower == L.upper)
          d_.warn("limit", "limit", child_line("limit"),
                  fmt::format("joint '{}': lower = upper = {}: the joint is held at one position", j.name, L.lower));
      }
      if (L.effort < 0 || L.velocity < 0)
        throw InputError(child_line("limit"), "limit", fmt::format("joint '{}': effort and velocity must be >= 0", j.name));
      s.effort_limit = L.effort;
      s.velocity_limit = L.velocity;
    }
    if (j.dynamics && moving) {
      if (j.dynamics->damping < 0 || j.dynamics->friction < 0)
        throw InputError(child_line("dynamics"), "dynamics",
                         fmt::format("joint '{}': damping and friction must be >= 0", j.name));
      s.viscous = j.dynamics->damping;
      s.coulomb = j.dynamics->friction;
    }
    if (j.mimic)
      d_.warn("mimic", "mimic", child_line("mimic"),
              fmt::format("joint '{}' mimics '{}' in the file; in tvsim it moves on its own", j.name, j.mimic->joint_name));
    if (j.safety)
      d_.warn("safety_controller", "safety_controller", child_line("safety_controller"),
              fmt::format("joint '{}': the safety controller (soft limits, k_position, k_velocity) is not represented",
                          j.name));
    if (j.calibration)
      d_.warn("calibration", "calibration", child_line("calibration"),
              fmt::format("joint '{}': calibration (reference positions) is not represented", j.name));
    return s;
  }

  const ModelImportRequest& rq_;
  const UrdfText& t_;
  const urdf::ModelInterface& m_;
  ModelImportResult& out_;
  Diagnostics d_;
  NameTable names_;
  std::string base_name_;
  int collisions_skipped_ = 0;
  SourceLoc first_collision_;
};

}  // namespace

ModelImportResult import_urdf(const ModelImportRequest& rq) {
  ModelImportResult out;
  out.record.format = "urdf";
  out.record.file = rq.file;
  out.record.loc = rq.loc;
  out.record.files.push_back(rq.file);
  out.record.bodies.push_back(rq.name);
  const std::string text = read_text(rq.file);
  const xml::Document doc = parse_xml(text, rq.file);
  const XMLElement* robot = &doc.root();
  if (robot->name() != "robot")
    throw InputError({rq.file, robot->line()}, robot->name(), "the root element of a URDF must be <robot>");
  Diagnostics d(out.record);
  const UrdfText t = scan(robot, rq.file, d);
  std::vector<std::string> messages;
  urdf::ModelInterfaceSharedPtr model = parse_with_urdfdom(text, messages);
  if (!model) {
    std::string msg;
    int line = t.robot;
    for (const auto& m : messages) {
      msg += (msg.empty() ? "" : "; ") + m;
      if (line == t.robot) line = line_of_message(m, t);
    }
    if (msg.empty()) msg = "urdfdom could not read the file";
    throw InputError({rq.file, line}, "robot", "urdfdom: " + msg);
  }
  for (const auto& m : messages) d.warn("urdfdom", "robot", {rq.file, line_of_message(m, t)}, "urdfdom: " + m);
  UrdfBuilder b(rq, t, *model, out);
  b.build();
  out.record.base_links.push_back(b.base_name());
  return out;
}

}  // namespace tvsim
