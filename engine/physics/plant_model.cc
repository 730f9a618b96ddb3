// PlantModel: the static model of a multibody tree, from its spec.
#include "engine/physics/plant_model.h"

#include <fmt/format.h>

#include "tvsim/error.h"
#include "engine/spec/multibody_checks.h"

namespace tvsim {

PlantModel::PlantModel(const MultibodySpec& s, const PhysicsSpec& physics)
    : name(s.name), spec(s), gravity(physics.gravity), floating(!s.fixed_base) {
  // The limits every multibody is held to, however it arrived (a spec built in code too).
  check_joint_dofs(s, s.loc, "multibody");
  check_composite_finite(s);
  const int n = int(s.links.size());
  base.name = "base";
  base.loc = s.base_inertial.loc.known() ? s.base_inertial.loc : s.loc;
  if (floating) { nq = 7; nv = 6; }
  links.resize(size_t(n));
  for (int i = 0; i < n; ++i) {
    const LinkSpec& ls = s.links[size_t(i)];
    PlantLink& L = links[size_t(i)];
    L.name = ls.name;
    L.joint = ls.joint.name.empty() ? ls.name : ls.joint.name;
    L.parent = ls.parent;
    L.type = ls.joint.type;
    L.origin = ls.joint.origin;
    L.viscous = ls.joint.viscous;
    L.coulomb = ls.joint.coulomb;
    L.stiffness = ls.joint.stiffness;
    L.spring_ref = ls.joint.spring_ref;
    L.armature = ls.joint.armature;
    L.effort_limit = ls.joint.effort_limit;
    L.velocity_limit = ls.joint.velocity_limit;
    L.loc = ls.loc;
    if (ls.parent < -1 || ls.parent >= i)
      throw InputError(ls.loc, "link", "parent of link '" + ls.name + "' must come before it");
    if (L.type == JointType::Revolute || L.type == JointType::Prismatic) {
      const double an = ls.joint.axis.norm();
      if (!(an > 1e-12)) throw InputError(ls.joint.loc, "joint", "axis of joint '" + L.joint + "' must not be zero");
      L.axis = ls.joint.axis / an;
      L.nqv = 1; L.ndof = 1;
      if (ls.joint.actuated) { L.actuated = int(actuated.size()); actuated.push_back(i); }
    } else if (L.type == JointType::Spherical) {
      L.nqv = 4; L.ndof = 3;
    }
    if (ls.joint.viscous < 0 || ls.joint.coulomb < 0)
      throw InputError(ls.joint.loc, "joint", "friction of joint '" + L.joint + "' must be >= 0");
    const JointSpec& js = ls.joint;
    auto refuse = [&](const std::string& what) {
      throw InputError(js.loc, "joint", "joint '" + L.joint + "': " + what);
    };
    const bool one_dof = L.type == JointType::Revolute || L.type == JointType::Prismatic;
    if (js.limited && !one_dof) refuse("limits need a revolute or prismatic joint");
    if (js.limited && !(js.lower <= js.upper)) refuse("lower must not exceed upper");
    if (js.limited && (js.q0 < js.lower || js.q0 > js.upper)) refuse("q0 is outside [lower, upper]");
    if (!(js.restitution >= 0.0 && js.restitution <= 1.0)) refuse("restitution must be in [0, 1]");
    if (!(js.stiffness >= 0.0)) refuse("stiffness must be >= 0");
    if (js.stiffness > 0.0 && !one_dof) refuse("a joint spring needs a revolute or prismatic joint");
    if (!(js.armature >= 0.0)) refuse("armature must be >= 0");
    if (js.armature > 0.0 && L.type == JointType::Fixed) refuse("a fixed joint has no armature");
    if (!(js.effort_limit >= 0.0) || !(js.velocity_limit >= 0.0)) refuse("actuator limits must be >= 0");
    if (js.stiffness > 0.0) has_springs = true;
    if (L.ndof > 0 && (js.viscous > 0.0 || js.coulomb > 0.0)) friction_links.push_back(i);
    if (js.limited) {
      PlantStop st;
      st.link = i;
      st.lower = js.lower; st.upper = js.upper; st.restitution = js.restitution;
      stops.push_back(st);
    }
    L.qi = nq; L.vi = nv - (floating ? 6 : 0);
    nq += L.nqv; nv += L.ndof;
  }
  for (PlantStop& st : stops) {
    const PlantLink& L = links[size_t(st.link)];
    st.qi = L.qi;
    st.vi = joint_rate_offset() + L.vi;
  }
  event_joint_of_link.assign(links.size(), -1);
  for (size_t i = 0; i < links.size(); ++i) {
    const PlantLink& L = links[i];
    const JointSpec& js = s.links[i].joint;
    if (L.ndof != 1 || !(js.limited || L.coulomb > 0.0)) continue;
    PlantEventJoint e;
    e.link = int(i);
    e.qi = L.qi;
    e.vi = joint_rate_offset() + L.vi;
    e.dof = L.vi;
    e.limited = js.limited;
    if (js.limited) { e.lower = js.lower; e.upper = js.upper; e.restitution = js.restitution; }
    e.coulomb = L.coulomb;
    event_joint_of_link[i] = int(event_joints.size());
    event_joints.push_back(e);
  }
  for (size_t i = 0; i < links.size(); ++i) {
    const PlantLink& L = links[i];
    if (L.armature > 0.0)
      for (int d = 0; d < L.ndof; ++d) {
        armature_dofs.push_back(L.vi + d);
        armature.push_back(L.armature);
        armature_link.push_back(int(i));
      }
  }
  clamp = physics.max_coordinate_velocity * (1.0 - 1e-12);
  for (const PlantLink& L : links) has_limits |= L.effort_limit > 0.0 || L.velocity_limit > 0.0;
  for (int i : actuated) {
    actuated_q.push_back(links[size_t(i)].qi);
    actuated_qd.push_back(joint_rate_offset() + links[size_t(i)].vi);
  }
}

namespace {

std::string exact(double x) { return fmt::format("{:a}", x); }

template <class M>
std::string exact(const Eigen::MatrixBase<M>& v) {
  std::string out = "[";
  for (Eigen::Index k = 0; k < v.size(); ++k) out += (k ? " " : "") + exact(double(v.derived().data()[k]));
  return out + "]";
}

std::string exact(const Pose& p) { return exact(p.p) + " " + exact(p.q.coeffs()); }

std::string exact(const SourceLoc& loc) { return loc.file + ":" + std::to_string(loc.line); }

std::string exact(const TimeFunction& f) {
  std::string out = fmt::format("kind {} offset {} amplitude {} frequency {} phase {} at {} times", int(f.kind),
                                exact(f.offset), exact(f.amplitude), exact(f.frequency), exact(f.phase), exact(f.loc));
  for (double t : f.times) out += " " + exact(t);
  out += " values";
  for (const VecX& v : f.values) out += " " + exact(v);
  return out;
}

template <class T>
std::string exact(const std::vector<T>& v) {
  std::string out = "[";
  for (size_t k = 0; k < v.size(); ++k) {
    if constexpr (std::is_floating_point_v<T>) out += (k ? " " : "") + exact(v[k]);
    else out += (k ? " " : "") + std::to_string(v[k]);
  }
  return out + "]";
}

std::string exact(const PlantLink& L) {
  return fmt::format("{} joint {} parent {} type {} origin {} axis {} viscous {} coulomb {} stiffness {} spring_ref {} "
                     "armature {} effort_limit {} velocity_limit {} qi {} vi {} nqv {} ndof {} actuated {} at {}",
                     L.name, L.joint, L.parent, int(L.type), exact(L.origin), exact(L.axis), exact(L.viscous),
                     exact(L.coulomb), exact(L.stiffness), exact(L.spring_ref), exact(L.armature), exact(L.effort_limit),
                     exact(L.velocity_limit), L.qi, L.vi, L.nqv, L.ndof, L.actuated, exact(L.loc));
}

}  // namespace

std::string to_text(const PlantModel& m) {
  std::string out = fmt::format("name {}\ngravity {}\nfloating {}\nnq {} nv {} ne {}\nbase {}\n", m.name,
                                exact(m.gravity), m.floating, m.nq, m.nv, m.ne, exact(m.base));
  for (size_t i = 0; i < m.links.size(); ++i) out += fmt::format("link {} {}\n", i, exact(m.links[i]));
  out += "actuated " + exact(m.actuated) + "\n";
  out += "actuated_q " + exact(m.actuated_q) + " actuated_qd " + exact(m.actuated_qd) + "\n";
  for (const PlantStop& s : m.stops)
    out += fmt::format("stop link {} qi {} vi {} lower {} upper {} restitution {}\n", s.link, s.qi, s.vi,
                       exact(s.lower), exact(s.upper), exact(s.restitution));
  for (const PlantEventJoint& e : m.event_joints)
    out += fmt::format("event joint link {} qi {} vi {} dof {} limited {} lower {} upper {} restitution {} coulomb {}\n",
                       e.link, e.qi, e.vi, e.dof, e.limited, exact(e.lower), exact(e.upper), exact(e.restitution),
                       exact(e.coulomb));
  out += "event_joint_of_link " + exact(m.event_joint_of_link) + "\n";
  out += "armature_dofs " + exact(m.armature_dofs) + "\narmature " + exact(m.armature) + "\narmature_link " +
         exact(m.armature_link) + "\n";
  out += fmt::format("has_springs {} has_limits {} clamp {}\n", m.has_springs, m.has_limits, exact(m.clamp));
  out += "friction_links " + exact(m.friction_links) + "\n";
  for (const PlantLoad& l : m.loads)
    out += fmt::format("load kind {} frame {} link {} point {} f {}\n", int(l.kind), int(l.frame), l.link,
                       exact(l.point), exact(l.f));
  out += "effector_offset " + exact(m.effector_offset) + "\n";
  for (const auto& [loc, kind] : m.effector_elements) out += "effector " + kind + " at " + exact(loc) + "\n";
  out += "effector_discrete " + exact(m.effector_discrete) + fmt::format(" nd {}\n", m.nd);
  out += "effector_record " + exact(m.effector_record) + fmt::format(" nr {}\n", m.nr);
  for (const auto& r : m.reservoirs)
    out += fmt::format("reservoir {} effector {} mass {} burnt {} capacity {} at {}\n", r.name, r.effector, r.mass,
                       r.burnt, exact(r.capacity), exact(r.loc));
  for (const auto& r : m.reservoir_refs)
    out += fmt::format("reservoir_ref {} by {} at {} index {}\n", r.name, r.element, exact(r.loc), r.index);
  for (const auto& f : m.flows) out += fmt::format("flow from {} to {}\n", f.from, f.to);
  return out;
}

}  // namespace tvsim
