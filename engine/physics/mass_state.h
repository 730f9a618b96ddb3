// The mass state of a tree of rigid bodies (PlantMasses: what effectors change between
// steps as fuel burns, moves or pours; not part of the const model, plant_model.h) and,
// as free functions over its masses and the tree's kinematics (the state's part), the
// mass properties and momentum at one state. BulletPlant computes its Plant quantities
// with these.
//
// Frames and units. Body b (0 = the base, i + 1 = link i) has its frame B_b at its centre
// of mass with principal axes. TreeKinematics holds, for every body and in world axes:
//   R[b]  world_R_B (columns: the principal axes in the world)
//   p[b]  centre of mass position [m]
//   v[b]  centre of mass velocity [m/s]
//   w[b]  angular velocity [rad/s]
// BodyMass holds the mass [kg] and the principal moments about the centre of mass
// [kg m^2]. Every result is in world axes; an inertia is about the composite centre of
// mass unless said otherwise.
#pragma once

#include <vector>

#include "tvsim/types.h"

namespace tvsim {

struct BodyMass {
  double mass = 0.0;             // [kg]
  Vec3 moments = Vec3::Zero();   // [kg m^2] principal, about the body's centre of mass
};

// Mass properties of every body of a plant, the only copy: index b as above (0 the base,
// i + 1 link i). `body` is what the free functions below take; the rest says where each
// body's frame B_b is in its scene link frame L: B_b = L (com[b], axes[b]).
struct PlantMasses {
  std::vector<BodyMass> body;  // mass [kg] and principal moments [kg m^2]
  std::vector<Vec3> com;       // centre of mass [m], scene link frame
  std::vector<Mat3> inertia;   // [kg m^2] about com, scene link axes (as given)
  std::vector<Mat3> axes;      // principal axes (columns) in the scene link frame, a proper rotation
  size_t size() const { return body.size(); }
  MassProperties properties(size_t b) const { return {body[b].mass, com[b], inertia[b]}; }
  // Body b takes mass properties mp with principal axes `principal` and moments `moments`.
  void set(size_t b, const MassProperties& mp, const Mat3& principal, const Vec3& moments) {
    body[b] = {mp.mass, moments};
    com[b] = mp.com;
    inertia[b] = mp.inertia;
    axes[b] = principal;
  }
  void push_back(const MassProperties& mp, const Mat3& principal, const Vec3& moments) {
    body.push_back({mp.mass, moments});
    com.push_back(mp.com);
    inertia.push_back(mp.inertia);
    axes.push_back(principal);
  }
};

struct TreeKinematics {
  std::vector<Mat3> R;
  std::vector<Vec3> p, v, w;
  void resize(size_t n) { R.resize(n); p.resize(n); v.resize(n); w.resize(n); }
  size_t size() const { return p.size(); }
};

// Total mass [kg], centre of mass [m] and inertia about it [kg m^2], world axes.
MassProperties composite_world(const std::vector<BodyMass>& m, const TreeKinematics& k);
// Linear momentum sum m v [kg m/s].
Vec3 linear_momentum(const std::vector<BodyMass>& m, const TreeKinematics& k);
// Angular momentum about the world point `about` [kg m^2/s]:
// sum m (p - about) x v + R diag(moments) R^T w.
Vec3 angular_momentum(const std::vector<BodyMass>& m, const TreeKinematics& k, const Vec3& about);
// Kinetic energy of the rigid bodies [J]: sum 1/2 m |v|^2 + 1/2 w^T R diag(moments) R^T w.
double kinetic_energy(const std::vector<BodyMass>& m, const TreeKinematics& k);
// d/dt of composite_world(...).inertia [kg m^2/s] for constant masses, from the rates in k
// (the bodies' rotation and their motion relative to the moving centre of mass).
Mat3 composite_inertia_rate_world(const std::vector<BodyMass>& m, const TreeKinematics& k);

}  // namespace tvsim
