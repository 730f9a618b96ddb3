// Featherstone's articulated-body algorithm (ABA) of tvsim's own, over the const model
// (PlantModel) and the mass state, for trees of revolute, prismatic and fixed joints on a
// fixed or floating base: the forward dynamics that Bullet's
// btMultiBody::computeAccelerationsArticulatedBodyAlgorithmMultiDof computes, with each
// joint's rotor inertia (armature a) added where the algorithm meets the joint,
//   D_i = S_i' I^A_i S_i + a_i,
// which is exactly (M + diag(a)) qdd = f (MuJoCo's armature), in O(n) per evaluation.
//
// Spatial vectors are 6-vectors (angular; linear) in world axes about the world origin
// (Featherstone's Plucker coordinates with every body in one frame, so no transforms
// between links): a revolute joint with unit axis a through the point p moves its link
// with S = (a; p x a), a prismatic one with S = (0; a). Three passes: outward the links'
// poses, velocities v_i = v_parent + S_i qd_i and velocity-product accelerations
// c_i = v_i x S_i qd_i; inward the articulated inertias I^A and bias forces p^A (gravity
// at each centre of mass, the joints' forces tau); outward the accelerations.
//
// The result is Bullet's (tests hold the two to round-off, on every shipped scene's tree
// and on peer models); BulletPlant uses it as the derivative where it applies (no
// spherical joints, no Cartesian loads or effectors, no constrained joint) and Bullet's
// pass everywhere else.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "tvsim/types.h"
#include "engine/physics/mass_state.h"
#include "engine/physics/plant_model.h"

namespace tvsim {

class ArticulatedBody {
 public:
  // Whether every joint of the model is revolute, prismatic or fixed.
  static bool supports(const PlantModel& m);
  explicit ArticulatedBody(const PlantModel& m);
  // Each body's mass, centre of mass and inertia from the mass state (call when it changes).
  void set_masses(const PlantMasses& masses);
  // Accelerations at the state y (the plant's layout, bullet_plant.h) for a fixed base at
  // `base_pose` (the scene base frame; ignored when floating), joint forces tau (one per
  // joint dof, the joints' order), and on a floating base a force at its centre of mass
  // and a torque (both world). acc: the base's angular and linear (of its centre of mass)
  // accelerations, world, then the joints' (6 + dofs, Bullet's order).
  // `locked` (per joint dof, or null): joints held at qd = 0 (a stop or stiction holds them;
  // their qd in y must be 0). Such a joint is rigid in the pass (qdd = 0), and force[dof]
  // receives the generalized force along it that keeps it so (the constraint's).
  void accelerations(const double* y, const Pose& base_pose, const double* tau, const Vec3& base_force,
                     const Vec3& base_torque, double* acc, const unsigned char* locked = nullptr,
                     double* force = nullptr);

 private:
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  struct Link {
    int parent = -1;  // -1 the base
    int kind = 0;     // 0 fixed, 1 revolute, 2 prismatic
    Mat3 R0 = Mat3::Identity();
    Vec3 p0 = Vec3::Zero(), axis = Vec3::UnitZ();
    int qi = 0, dof = 0;
    double armature = 0.0;
  };
  struct Body {
    double m = 0.0;
    Vec3 com = Vec3::Zero();   // scene link frame
    Mat3 I = Mat3::Zero();     // about the centre of mass, scene link axes
  };
  struct Work {
    Mat3 R;
    Vec3 p;
    Vec6 S, v, c, U, pA, a;
    Mat6 IA;
    double D = 0.0, u = 0.0;
    bool locked = false;
    Vec6 pA0;  // a locked joint's subtree bias force before it is passed on
  };
  // Spatial inertia (about the world origin, world axes) of body b at rotation R, origin p.
  // Also its centre of mass c and inertia about it Ic (world axes).
  void spatial_inertia(const Body& b, const Mat3& R, const Vec3& p, Mat6& I, Vec3& c, Mat3& Ic) const;
  static Vec6 body_momentum(double m, const Vec3& c, const Mat3& Ic, const Vec6& v);

  const PlantModel& model_;
  std::vector<Link> links_;
  std::vector<Body> bodies_;  // 0 the base, i + 1 link i
  Mat3 base_axes_ = Mat3::Identity();  // the base's principal axes in its scene frame (its state's attitude is theirs)
  std::vector<Work> work_;
  Work base_;
};

}  // namespace tvsim
