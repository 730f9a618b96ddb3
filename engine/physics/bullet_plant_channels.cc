// BulletPlant, what the run reads: log channels, finiteness checks, link poses,
// drawables, actuator-limit and velocity-clamp events, metrics.
#include "engine/physics/bullet_plant_internal.h"
#include "engine/spec/element_catalog.h"

namespace tvsim {

// ------------------------------------------------------------------ logs, checks, poses
// The body's channels in three groups, each sampled by one call (Channels::add_group): the
// joints, the base, the composite mass properties and momentum; the energy on its own
// (it costs a pass over the tree). Names, units and meanings: the element catalog's
// body_channels() (engine/spec/element_catalog.cc).
void BulletPlant::declare_channels(Channels& ch) {
  const PlantModel& pm = *model_;
  const ElementKind& K = body_channels();
  const std::string b = pm.name + ".";
  // Joints: what each value is.
  struct JointValue { enum Kind { Q, Qd, Tau, Quat, Rate } kind; int link, c; };
  std::vector<ChannelInfo> joints;
  std::vector<JointValue> values;
  auto joint = [&](const std::string& name, const char* key, bool lin, const std::string& comp, JointValue v) {
    const ChannelDecl& d = K.channel(key);
    joints.push_back({name, d.unit_for(lin), d.describe(comp)});
    values.push_back(v);
  };
  for (size_t i = 0; i < pm.links.size(); ++i) {
    const PlantLink& L = pm.links[i];
    const int li = int(i);
    const std::string j = b + L.joint + ".";
    if (L.nqv == 1) {
      const bool lin = L.type == JointType::Prismatic;
      joint(j + "q", "q", lin, "", {JointValue::Q, li, 0});
      joint(j + "qd", "qd", lin, "", {JointValue::Qd, li, 0});
      if (L.actuated >= 0) joint(j + "tau", "tau", lin, "", {JointValue::Tau, L.actuated, 0});
    } else if (L.nqv == 4) {
      // Joint rotation and rate in the scene's link frame.
      const char* qn[4] = {"w", "x", "y", "z"};
      for (int c = 0; c < 4; ++c) joint(j + "q" + qn[c], "joint_q<c>", false, qn[c], {JointValue::Quat, li, c});
      for (int c = 0; c < 3; ++c) joint(j + "w" + qn[c + 1], "joint_w<c>", false, qn[c + 1], {JointValue::Rate, li, c});
    }
  }
  if (!joints.empty())
    ch.add_group(joints, [this, values](double* out) {
      for (size_t i = 0; i < values.size(); ++i) {
        const JointValue& v = values[i];
        switch (v.kind) {
          case JointValue::Q: out[i] = joint_position(v.link); break;
          case JointValue::Qd: out[i] = joint_rate(v.link); break;
          case JointValue::Tau: out[i] = applied_torques()[v.link]; break;
          case JointValue::Quat: {
            const Mat3& P = masses_.axes[size_t(v.link + 1)];
            const double* q = y_ + model_->links[size_t(v.link)].qi;  // w x y z
            const Quat qs(Mat3(P * Quat(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix() * P.transpose()));
            out[i] = v.c == 0 ? qs.w() : qs.vec()[v.c - 1];
            break;
          }
          case JointValue::Rate: {
            const double* w = y_ + model_->joint_rate_offset() + model_->links[size_t(v.link)].vi;
            out[i] = (masses_.axes[size_t(v.link + 1)] * Vec3(w[0], w[1], w[2]))[v.c];
            break;
          }
        }
      }
    });
  const char* xyz[3] = {"x", "y", "z"};
  if (pm.floating) {
    std::vector<ChannelInfo> base;
    auto add = [&](const std::string& name, const char* key, const std::string& comp) {
      const ChannelDecl& d = K.channel(key);
      base.push_back({name, d.unit, d.describe(comp)});
    };
    for (int c = 0; c < 3; ++c) add(b + "base." + xyz[c], "base.<c>", xyz[c]);
    const char* wxyz[4] = {"w", "x", "y", "z"};
    for (int c = 0; c < 4; ++c) add(b + "base.q" + wxyz[c], "base.q<c>", wxyz[c]);
    for (int c = 0; c < 3; ++c) add(b + "base.v" + xyz[c], "base.v<c>", xyz[c]);
    for (int c = 0; c < 3; ++c) add(b + "base.w" + xyz[c], "base.w<c>", xyz[c]);
    for (int c = 0; c < 3; ++c) add(b + "base.tau_" + xyz[c], "base.tau_<c>", xyz[c]);
    ch.add_group(base, [this](double* out) {
      const Pose& X = base_pose_ref();
      for (int c = 0; c < 3; ++c) out[c] = X.p[c];
      out[3] = X.q.w();
      for (int c = 0; c < 3; ++c) out[4 + c] = X.q.vec()[c];
      base_twist();
      for (int c = 0; c < 3; ++c) out[7 + c] = derived_.base_v[c];
      for (int c = 0; c < 3; ++c) out[10 + c] = derived_.base_w[c];
      for (int c = 0; c < 3; ++c) out[13 + c] = base_torque_delivered_[c];
    });
  }
  std::vector<ChannelInfo> mass;
  auto add = [&](const std::string& name, const char* key, const std::string& comp) {
    const ChannelDecl& d = K.channel(key);
    mass.push_back({name, d.unit, d.describe(comp)});
  };
  add(b + "mass", "mass", "");
  for (int c = 0; c < 3; ++c) add(b + "com." + xyz[c], "com.<c>", xyz[c]);
  const char* in[6] = {"xx", "yy", "zz", "xy", "xz", "yz"};
  for (int c = 0; c < 6; ++c) add(b + "I." + in[c], "I.<c>", in[c]);
  for (int c = 0; c < 3; ++c) add(b + "L." + xyz[c], "L.<c>", xyz[c]);
  ch.add_group(mass, [this](double* out) {
    const MassProperties& m = composite_ref();
    out[0] = m.mass;
    for (int c = 0; c < 3; ++c) out[1 + c] = m.com[c];
    const int ij[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
    for (int c = 0; c < 6; ++c) out[4 + c] = m.inertia(ij[c][0], ij[c][1]);
    const Vec3& L = angular_momentum_ref();
    for (int c = 0; c < 3; ++c) out[10 + c] = L[c];
  });
  const ChannelDecl& e = K.channel("energy");
  ch.add(b + "energy", e.unit, e.description, [this] { energies(); return derived_.kinetic + derived_.potential; });
  for (size_t k = 0; k < effectors_.size(); ++k) {
    try {
      effectors_[k]->declare_channels(ch, [this, k] { return effector_state(k); });
    } catch (const std::invalid_argument& x) {  // a channel name taken already
      const auto& [loc, kind] = pm.effector_elements[k];
      throw InputError(loc, kind.empty() ? "element" : kind,
                       fmt::format("{} (an element's channels are named after it: give each element of body '{}' a "
                                   "name of its own)", x.what(), pm.name));
    }
  }
}

bool BulletPlant::finite() const {
  // x * 0 is 0 for every finite x and NaN for an infinity or a NaN, and a NaN stays in a
  // sum: one pass, no branches; two sums, so that neighbouring adds do not wait on each other.
  const double* y = y_;
  const int n = state_size();
  double a = 0.0, b = 0.0;
  int k = 0;
  for (; k + 2 <= n; k += 2) { a += y[k] * 0.0; b += y[k + 1] * 0.0; }
  if (k < n) a += y[k] * 0.0;
  return a + b == 0.0;
}

std::string BulletPlant::check_finite() const {
  const PlantModel& pm = *model_;
  if (effectors_.empty() && finite()) return {};  // effectors may also refuse finite states
  // Straight from the state the next step starts from: no copy.
  auto bad = [&](const std::string& where, const std::string& what) {
    return "body '" + pm.name + "' " + where + ": " + what + " is not finite";
  };
  auto fin = [](const double* v, int n) {
    for (int k = 0; k < n; ++k) if (!std::isfinite(v[k])) return false;
    return true;
  };
  if (pm.floating) {
    if (!fin(y_, 3)) return bad("base", "position");
    if (!fin(y_ + 3, 4)) return bad("base", "attitude quaternion");
    if (!fin(y_ + pm.nq, 3)) return bad("base", "linear velocity");
    if (!fin(y_ + pm.nq + 3, 3)) return bad("base", "angular velocity");
  }
  const int vj = pm.joint_rate_offset();
  for (const PlantLink& L : pm.links) {
    if (!fin(y_ + L.qi, L.nqv)) return bad("link '" + L.name + "'", "joint position q");
    if (!fin(y_ + vj + L.vi, L.ndof)) return bad("link '" + L.name + "'", "joint rate qd");
  }
  for (size_t e = 0; e < effectors_.size(); ++e) {
    const double* x = y_ + pm.nq + pm.nv + pm.effector_offset[e];
    std::string s = effectors_[e]->check_finite(x);
    if (!s.empty()) return "body '" + pm.name + "' effector '" + effectors_[e]->name() + "': " + s;
    // Whatever the effector's own check looks at, none of its states may be non-finite.
    const int n = effectors_[e]->state_size();
    for (int k = 0; k < n; ++k)
      if (!std::isfinite(x[k]))
        return fmt::format("body '{}' effector '{}': state {} of {} is not finite", pm.name, effectors_[e]->name(), k, n);
  }
  return {};
}

void BulletPlant::drawables(Drawables& out) const {
  for (size_t e = 0; e < effectors_.size(); ++e) effectors_[e]->drawables(out, effector_state(e));
}

void BulletPlant::link_poses(std::vector<LinkPose>& out) const {
  const PlantModel& pm = *model_;
  out.push_back({pm.name, -1, link_pose(-1)});
  for (int i = 0; i < num_links(); ++i) out.push_back({pm.name, i, link_pose(i)});
}

void BulletPlant::check_actuator_limits_now(double t, double dt) {
  const PlantModel& pm = *model_;
  for (size_t j = 0; j < pm.actuated.size(); ++j) {
    const PlantLink& L = pm.links[size_t(pm.actuated[j])];
    LimitStats& s = limit_stats_[j];
    const Eigen::Index k = Eigen::Index(j);
    if (L.effort_limit > 0.0 && std::abs(tau_cmd_[k]) > L.effort_limit) {
      s.effort_time += dt;
      if (!s.effort_reported) {
        s.effort_reported = true;
        events_.push_back(fmt::format("body '{}' joint '{}': commanded torque {:.6g} clipped to the effort limit {:.6g} at t = {:.6g} s",
                          pm.name, L.joint, tau_cmd_[k], L.effort_limit, t));
      }
    }
    if (L.velocity_limit > 0.0) {
      const double r = std::abs(joint_rate(pm.actuated[j])) / L.velocity_limit;
      s.peak_speed_ratio = std::max(s.peak_speed_ratio, r);
      if (r > 1.0) {
        s.velocity_time += dt;
        if (!s.velocity_reported) {
          s.velocity_reported = true;
          events_.push_back(fmt::format("body '{}' joint '{}': joint speed {:.6g} exceeds the velocity limit {:.6g} at t = {:.6g} s",
                            pm.name, L.joint, r * L.velocity_limit, L.velocity_limit, t));
        }
      }
    }
  }
}

void BulletPlant::finish(Metrics& metrics) {
  const PlantModel& pm = *model_;
  for (size_t j = 0; j < pm.actuated.size(); ++j) {
    const PlantLink& L = pm.links[size_t(pm.actuated[j])];
    const LimitStats& s = limit_stats_[j];
    const std::string b = pm.name + "." + L.joint + ".";
    if (L.effort_limit > 0.0) metrics.set(b + "effort_limited_time", s.effort_time, "s");
    if (L.velocity_limit > 0.0) {
      metrics.set(b + "over_velocity_limit_time", s.velocity_time, "s");
      metrics.set(b + "peak_speed_over_velocity_limit", s.peak_speed_ratio, "");
    }
  }
  // Joint stops and friction under tvsim's integrators (joint_events.h).
  if (event_stats_.stepped) {
    const JointEventStats& e = event_stats_;
    const std::string b = pm.name + ".joint_events.";
    metrics.set(b + "impacts", double(e.impacts), "");
    metrics.set(b + "holds", double(e.holds), "");
    metrics.set(b + "sticks", double(e.sticks), "");
    metrics.set(b + "impact_energy_lost", e.energy_lost, "J");
    if (e.impacts > 0) metrics.set(b + "largest_impact_energy_change", e.worst_gain, "J");
  }
}

std::string BulletPlant::velocity_at_clamp() const {
  const PlantModel& pm = *model_;
  if (!at_velocity_clamp()) return {};  // the rates of the state (read back from the step) first
  const double c = pm.clamp;
  const btScalar* v = mb_->getVelocityVector();  // 6 base (angular, linear; world), then joints
  if (pm.floating)
    for (int k = 0; k < 6; ++k)
      if (std::abs(v[k]) >= c)
        return fmt::format("body '{}': base {} velocity component {} = {:.6g}", pm.name, k < 3 ? "angular" : "linear",
                           "xyz"[k % 3], v[k]);
  for (size_t i = 0; i < pm.links.size(); ++i) {
    const PlantLink& L = pm.links[i];
    for (int d = 0; d < L.ndof; ++d)
      if (std::abs(v[6 + L.vi + d]) >= c)
        return fmt::format("body '{}' joint '{}': rate {:.6g}", pm.name, L.joint, v[6 + L.vi + d]);
  }
  return {};
}

}  // namespace tvsim
