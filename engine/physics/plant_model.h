// PlantModel: the static model of one multibody tree of a scene, built once from its
// MultibodySpec (and completed by the loads and effectors attached while the world is
// built), then const for the whole run. What changes during a run is not here: the state
// vector (the world's), the mass state (mass_state.h, PlantMasses: what burning or moving
// fuel changes between steps) and BulletPlant's run data (held commands, held stops,
// statistics, caches).
//
// Indices and frames are those of bullet_plant.h: link i of the spec, -1 the base; each
// link's scene frame L (joint at its origin); offsets into the plant's state vector y.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "tvsim/types.h"
#include "tvsim/source.h"
#include "engine/spec/spec.h"

namespace tvsim {

// One link and its joint to the parent (the base: name "base", no joint).
struct PlantLink {
  std::string name, joint;
  int parent = -1;             // -1 the base
  JointType type = JointType::Fixed;
  Pose origin;                 // parent scene frame -> this scene frame at q = 0
  Vec3 axis = Vec3::UnitZ();   // unit, scene link frame (revolute, prismatic)
  double viscous = 0.0, coulomb = 0.0;              // joint friction [N m s/rad or N s/m], [N m or N]
  double stiffness = 0.0, spring_ref = 0.0;         // joint spring (1-dof joints)
  double armature = 0.0;                            // added joint-space inertia, every dof
  double effort_limit = 0.0, velocity_limit = 0.0;  // actuator limits, 0 = none
  int qi = 0, vi = 0;          // offsets into the position part of y / the joint rates (after the base's 6)
  int nqv = 0, ndof = 0;       // number of positions (1 or 4) and of rates (1 or 3) of the joint
  int actuated = -1;           // index in Plant::q(), or -1
  SourceLoc loc;               // the <link> element (the base: its <inertial>, else the <multibody>)
};

// A limited 1-dof joint's stop (BulletPlant::stop_impact; engine/physics/joint_stops.h).
struct PlantStop {
  int link = -1;
  int qi = 0, vi = 0;          // offsets of q and qd in the plant's state vector
  double lower = 0.0, upper = 0.0, restitution = 0.0;
};

// A 1-dof joint whose motion has events (engine/physics/joint_events.h): one with stops,
// Coulomb friction, or both. Its mode (free, stuck, held at a stop) is run data of the plant.
struct PlantEventJoint {
  int link = -1;
  int qi = 0, vi = 0;          // offsets of q and qd in the plant's state vector
  int dof = 0;                 // the joint's dof among the joints' rates (Bullet's order, after the base's 6)
  bool limited = false;
  double lower = 0.0, upper = 0.0, restitution = 0.0;  // [rad or m], [rad or m], [-]
  double coulomb = 0.0;        // [N m or N]
};

// A load of the scene on a link, a function of time.
struct PlantLoad {
  LoadSpec::Kind kind;
  LoadSpec::Frame frame;
  int link;          // -1 base
  Vec3 point;        // scene link frame
  TimeFunction f;
};

struct PlantModel {
  std::string name;                    // the body's name
  MultibodySpec spec;                  // what it was built from
  Vec3 gravity = Vec3::Zero();         // [m/s^2], world
  bool floating = false;
  PlantLink base;
  std::vector<PlantLink> links;
  std::vector<int> actuated;           // link index of each actuated 1-dof joint
  std::vector<int> actuated_q, actuated_qd;  // where each one's position and rate are in y
  // State layout: nq positions, nv rates (6 base + joints when floating), ne effector states.
  int nq = 0, nv = 0, ne = 0;
  std::vector<PlantStop> stops;
  std::vector<PlantEventJoint> event_joints;  // in link order
  std::vector<int> event_joint_of_link;       // per link: its index in event_joints, or -1
  std::vector<int> armature_dofs;      // Bullet joint dof indices with armature
  std::vector<double> armature;        // [kg m^2 or kg], same order
  std::vector<int> armature_link;      // the link of each, same order
  bool has_springs = false;            // some joint has a spring
  std::vector<int> friction_links;     // links whose joint has viscous or Coulomb friction
  bool has_limits = false;             // some joint has an effort or velocity limit
  double clamp = 0.0;                  // Bullet's coordinate-velocity clamp, less 1e-12 of it
  std::vector<PlantLoad> loads;
  // Effectors, in the order they were added: the offset of each one's states in the
  // effector part of y, and the scene element it came from (line, kind; named in errors).
  std::vector<int> effector_offset;
  std::vector<std::pair<SourceLoc, std::string>> effector_elements;
  // Their discrete states (run data beside y): each one's offset in the block, and its size nd.
  std::vector<int> effector_discrete;
  int nd = 0;
  std::vector<int> effector_record;   // ... and of their stage records, nr in all
  int nr = 0;
  // Reservoirs that effectors hold (PlantBuild::add_reservoir): the holder, the indices of
  // its mass [kg] and burnt mass [kg] in the effector part of y, its capacity [kg].
  struct Reservoir {
    std::string name;
    int effector = -1, mass = 0, burnt = 0;
    double capacity = 0.0;
    SourceLoc loc;
  };
  std::vector<Reservoir> reservoirs;
  // References to reservoirs by name (PlantBuild::reservoir), resolved to an index of
  // `reservoirs` when the model is complete.
  struct ReservoirRef { std::string name; SourceLoc loc; std::string element; int index = -1; };
  std::vector<ReservoirRef> reservoir_refs;
  // Flows between reservoir references: `to` = -1 for a burn (the mass leaves).
  struct Flow { int from = -1, to = -1; };
  std::vector<Flow> flows;

  const PlantLink& link(int i) const { return i < 0 ? base : links.at(size_t(i)); }
  int state_size() const { return nq + nv + ne; }
  int joint_rate_offset() const { return nq + (floating ? 6 : 0); }  // of the joint rates in y

  // Validates the spec and lays out the state (InputError at the offending element's line).
  PlantModel(const MultibodySpec& spec, const PhysicsSpec& physics);
};

// Every field of the model, doubles exact (hexadecimal), one per line: two models are the
// same model exactly when their texts are equal. The spec it was built from is given by
// what was built from it (links, joints, stops, loads), not field by field.
std::string to_text(const PlantModel& m);

}  // namespace tvsim
