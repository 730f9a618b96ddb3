#include "engine/physics/joint_space.h"

#include <charconv>
#include <cmath>
#include <string>

#include "engine/physics/bullet_plant.h"

namespace tvsim {

namespace {
// "link<k>.I" / "link<k>.d" -> k (1-based) and the letter; 0 when the key is not of that form.
int link_key(std::string_view key, char& what) {
  if (key.size() < 7 || key.substr(0, 4) != "link") return 0;
  const size_t dot = key.find('.');
  if (dot == std::string_view::npos || dot + 2 != key.size()) return 0;
  what = key[dot + 1];
  if (what != 'I' && what != 'd') return 0;
  int k = 0;
  auto [p, ec] = std::from_chars(key.data() + 4, key.data() + dot, k);
  if (ec != std::errc() || p != key.data() + dot) return 0;
  return k;
}
}  // namespace

JointSpaceDynamics joint_space_dynamics(BulletPlant& plant) {
  JointSpaceDynamics out;
  const int n = plant.dof();
  const double t = plant.time();
  const VecX commanded = plant.commanded_joint_torques();
  out.tau = plant.joint_torques();  // as delivered (effort limits)
  out.qdd = plant.joint_accelerations(t);
  plant.set_effort_clipping(false);  // unit probes must reach the dynamics unclipped
  plant.set_joint_torques(VecX::Zero(n));
  const VecX a0 = plant.joint_accelerations(t);
  out.Minv.resize(n, n);
  for (int i = 0; i < n; ++i) {
    plant.set_joint_torques(VecX::Unit(n, i));
    out.Minv.col(i) = plant.joint_accelerations(t) - a0;
  }
  plant.set_effort_clipping(true);
  plant.set_joint_torques(commanded);
  out.Minv = 0.5 * (out.Minv + out.Minv.transpose());  // symmetric up to round-off
  out.M = out.Minv.inverse();
  out.bias = -out.M * a0;
  const VecX qd = plant.qd();
  const auto& links = plant.spec().links;
  out.friction = VecX::Zero(n);
  int j = 0;
  for (const auto& l : links) {
    const bool one_dof = l.joint.type == JointType::Revolute || l.joint.type == JointType::Prismatic;
    if (!one_dof || !l.joint.actuated) continue;
    out.friction[j] = l.joint.viscous * qd[j] + l.joint.coulomb * sgn(qd[j]);
    ++j;
  }
  return out;
}

bool joint_space_truth(BulletPlant& plant, std::string_view key, VecX& value) {
  char what = 0;
  const int k = link_key(key, what);
  const bool known = key == "M" || key == "bias" || key == "friction" || (k >= 1 && k <= plant.dof());
  if (!known || plant.dof() == 0) return false;
  const JointSpaceDynamics js = joint_space_dynamics(plant);
  const int n = plant.dof();
  if (key == "M") value = Eigen::Map<const VecX>(js.M.data(), n * n);
  else if (key == "bias") value = js.bias;
  else if (key == "friction") value = js.friction;
  else {
    const int i = k - 1;
    const double I = 1.0 / js.Minv(i, i);
    value = VecX::Constant(1, what == 'I' ? I : I * js.qdd[i] - js.tau[i] + js.friction[i]);
  }
  return true;
}

}  // namespace tvsim
