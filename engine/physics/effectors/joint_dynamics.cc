// <joint_dynamics/>: logs, for every actuated joint k, the effective inertia and the
// disturbance that joint sees (engine/physics/joint_space.h): <body>.link<k>.I [kg m^2 or
// kg] and <body>.link<k>.d [N m or N], I_k qdd_k = tau_k - friction_k + d_k with the other
// joints' held torques. For the seed's two-link arm these are eqs. (34)-(35); for the
// single link with a prescribed slider, I(t) and d(t) - Idot qd of eq. (21). The plant
// answers the same keys through Plant::truth without this element; the element only logs.
// Each logged sample costs n + 2 forward-dynamics evaluations (once per sample time).
#include "engine/physics/effectors/effectors.h"
#include "engine/physics/joint_space.h"

namespace tvsim {

namespace {

class JointDynamicsLog final : public Effector {
 public:
  JointDynamicsLog(const ElementSpec& el, PlantBuild& plant) : plant_(plant) {
    name_ = el.name.empty() ? "joint_dynamics" : el.name;
    el.params.reject_unread();
  }
  const std::string& name() const override { return name_; }
  void apply(StageState&) override {}

  void declare_channels(Channels& ch, const std::function<EffectorState()>&) override {
    const int n = plant_.dof();
    const auto& links = plant_.spec().links;
    std::vector<bool> prismatic;
    for (const auto& l : links)
      if ((l.joint.type == JointType::Revolute || l.joint.type == JointType::Prismatic) && l.joint.actuated)
        prismatic.push_back(l.joint.type == JointType::Prismatic);
    // One group: a sample evaluates the joint-space dynamics once for all joints.
    const ElementKind& K = element_kind("joint_dynamics");
    std::vector<ChannelInfo> info;
    for (int k = 0; k < n; ++k) {
      const std::string b = plant_.name() + ".link" + std::to_string(k + 1) + ".";
      const std::string j = std::to_string(k + 1);
      const bool lin = prismatic[size_t(k)];
      info.push_back({b + "I", K.channel("I").unit_for(lin), K.channel("I").describe(j)});
      info.push_back({b + "d", K.channel("d").unit_for(lin), K.channel("d").describe(j)});
    }
    ch.add_group(info, [this, n](double* out) {
      const auto& s = sample();
      for (int k = 0; k < n; ++k) {
        out[2 * k] = s.first[k];
        out[2 * k + 1] = s.second[k];
      }
    });
  }

 private:
  const std::pair<VecX, VecX>& sample() {
    if (!valid_ || plant_.time() != t_) {
      const JointSpaceDynamics js = plant_.joint_space();
      const int n = plant_.dof();
      cache_.first.resize(n);
      cache_.second.resize(n);
      for (int k = 0; k < n; ++k) {
        const double I = 1.0 / js.Minv(k, k);
        cache_.first[k] = I;
        cache_.second[k] = I * js.qdd[k] - js.tau[k] + js.friction[k];
      }
      t_ = plant_.time();
      valid_ = true;
    }
    return cache_;
  }

  const PlantView& plant_;
  std::string name_;
  // A cache of what the plant's current state gives (not state: recomputed when the
  // plant's time moves on).
  bool valid_ = false;
  double t_ = 0.0;
  std::pair<VecX, VecX> cache_;
};

}  // namespace

std::unique_ptr<Effector> make_joint_dynamics(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant) {
  (void)spec;
  return std::make_unique<JointDynamicsLog>(el, plant);
}

}  // namespace tvsim
