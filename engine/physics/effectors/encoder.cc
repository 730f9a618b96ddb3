// <sensor type="encoder" counts="156400" joints="1 2"/>: joint encoders (resolvers) that
// quantise what a controller reads through Plant::q(): q_meas = round(q / c) c with
// c = 2 pi / counts [rad] for revolute joints (counts = 0: exact), or c = resolution [m] for prismatic ones.
// `joints` are 1-based indices into the plant's actuated joints (default all). Rates (qd)
// stay exact (the seed's experiment differentiates nothing itself). The plant's channels
// and state stay the truth; the measured positions are logged as <body>.<name>.q<k>.
// One encoder per plant: the first one found quantises q().
#include <cmath>
#include <sstream>

#include "tvsim/error.h"
#include "engine/physics/effectors/effectors.h"

namespace tvsim {

namespace {

class JointEncoder final : public Effector {
 public:
  JointEncoder(const ElementSpec& el, PlantBuild& plant) : plant_(plant) {
    const ParamMap& p = el.params;
    name_ = el.name.empty() ? "encoder" : el.name;
    (void)p.string("type");
    const int n = plant.dof();
    if (p.has("joints")) {
      std::istringstream is(p.string("joints"));
      long k;
      while (is >> k) {
        if (k < 1 || k > n) p.fail("joints", "expected joint numbers 1.." + std::to_string(n));
        joints_.push_back(int(k - 1));
      }
      if (!is.eof()) p.fail("joints", "expected 1-based joint numbers");
    } else {
      for (int k = 0; k < n; ++k) joints_.push_back(k);
    }
    const auto actuated = actuated_links(plant);
    bool any_revolute = false, any_prismatic = false;
    for (int j : joints_) {
      const JointType t = plant.spec().links[size_t(actuated[size_t(j)])].joint.type;
      (t == JointType::Prismatic ? any_prismatic : any_revolute) = true;
    }
    if (any_revolute) {
      const long counts = p.integer("counts");
      if (counts < 0) p.fail("counts", "expected counts per revolution >= 0 (0 = exact)");
      step_rev_ = counts > 0 ? 2.0 * M_PI / double(counts) : 0.0;
    }
    if (any_prismatic) step_lin_ = p.positive("resolution");
    for (int j : joints_) {
      const JointType t = plant.spec().links[size_t(actuated[size_t(j)])].joint.type;
      step_.push_back(t == JointType::Prismatic ? step_lin_ : step_rev_);
    }
    p.reject_unread();
  }

  static std::vector<int> actuated_links(const PlantView& plant) {
    std::vector<int> out;
    const auto& links = plant.spec().links;
    for (size_t i = 0; i < links.size(); ++i) {
      const auto& j = links[i].joint;
      if ((j.type == JointType::Revolute || j.type == JointType::Prismatic) && j.actuated) out.push_back(int(i));
    }
    return out;
  }

  const std::string& name() const override { return name_; }
  void apply(StageState&) override {}

  bool map_joint_positions(VecX& q) const override {
    for (size_t a = 0; a < joints_.size(); ++a) {
      const int j = joints_[a];
      if (step_[a] > 0.0) q[j] = std::round(q[j] / step_[a]) * step_[a];
    }
    return true;
  }

  void declare_channels(Channels& ch, const std::function<EffectorState()>&) override {
    const std::string b = plant_.name() + "." + name_ + ".q";
    const auto actuated = actuated_links(plant_);
    for (int j : joints_) {
      const bool lin = plant_.spec().links[size_t(actuated[size_t(j)])].joint.type == JointType::Prismatic;
      add_channel(ch, element_kind("sensor"), "joint_q<c>", b + std::to_string(j + 1), [this, j] { return plant_.q()[j]; },
                  lin, std::to_string(j + 1));
    }
  }

 private:
  const PlantView& plant_;
  std::string name_;
  std::vector<int> joints_;
  std::vector<double> step_;
  double step_rev_ = 0.0, step_lin_ = 0.0;
};

}  // namespace

std::unique_ptr<Effector> make_joint_encoder(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant) {
  (void)spec;
  return std::make_unique<JointEncoder>(el, plant);
}

}  // namespace tvsim
