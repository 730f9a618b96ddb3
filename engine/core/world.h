// What the run loop steps: a Bullet world or an analytic plant. Built from a SceneSpec
// (engine/sim/build_world.h),
// advanced one physics step at a time with the commands that controllers left on its
// plants (held constant over the step), and asked for channels, poses and checks.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "tvsim/types.h"
#include "tvsim/controller.h"
#include "tvsim/plant.h"

namespace tvsim {

// World pose of one link of one body, for rendering and overlays.
struct LinkPose {
  std::string body;
  int link = -1;      // -1 = the base
  Pose world_T_link;  // the link frame of the scene (not Bullet's principal-axes frame)
};

// What frames show besides the scene's visuals: state the physics holds, at the current
// time, in world coordinates [m]. World::drawables fills it once per frame. Sizes are
// physical; the renderer chooses colours, and the drawn length of plumes.
struct Drawables {
  struct Body {          // a body's centre of mass (cameras that follow it)
    std::string name;
    Vec3 com = Vec3::Zero();
  };
  struct Spheres {       // many free spheres of one radius (particles)
    std::string name;    // "<body>.<element>"
    double radius = 0.0;
    std::vector<Vec3> centers;
  };
  struct Container {     // a tank or an open cup and the liquid in it
    enum class Shape { Sphere, Cylinder };
    std::string name;
    Shape shape = Shape::Sphere;
    Pose pose;           // world_T_container: its centre; a cylinder's axis is z
    double radius = 0.0, length = 0.0;  // length: cylinders only
    double fill = 0.0;   // liquid volume / container volume, in [0, 1]
    Vec3 up = Vec3::UnitZ();  // unit, world: the free surface is normal to it, the liquid below
    bool open_top = false;    // a cup: no lid at +z
  };
  struct Mass {          // a lumped moving mass (slosh pendulum bob, spring-mass)
    std::string name;
    Vec3 position = Vec3::Zero();
    Vec3 anchor = Vec3::Zero();  // pendulum pivot, or the spring's rest position
    double mass = 0.0;           // [kg]
    double radius = 0.0;         // of a sphere of that mass at the liquid's density
  };
  struct Stream {        // a free liquid jet: centre line and radius at each point
    std::string name;
    std::vector<Vec3> points;
    std::vector<double> radii;
  };
  struct Plume {         // a thruster's exhaust
    std::string name;
    Vec3 origin = Vec3::Zero();     // nozzle
    Vec3 direction = Vec3::UnitX(); // unit, the exhaust's (against the force)
    double throttle = 0.0;          // [0, 1]; 0 = not firing
    double thrust_max = 0.0;        // [N] at throttle 1
  };
  std::vector<Body> bodies;
  std::vector<Spheres> spheres;
  std::vector<Container> containers;
  std::vector<Mass> masses;
  std::vector<Stream> streams;
  std::vector<Plume> plumes;
  void clear() {
    bodies.clear(); spheres.clear(); containers.clear(); masses.clear(); streams.clear(); plumes.clear();
  }
};

class World {
 public:
  virtual ~World() = default;

  // Advance by dt [s] with the held commands; loads given as functions of time are
  // evaluated inside the step (at every integrator stage).
  virtual void step(double dt) = 0;
  // The world's clock (engine/core/clock.h), the run's only time: t = t0 + k dt after k
  // steps. The run loop, the plants and the analytic models read it.
  virtual double time() const = 0;  // [s]
  virtual long steps() const = 0;   // k, the steps taken

  virtual std::vector<Plant*> plants() = 0;
  Plant* plant(const std::string& name) {
    for (Plant* p : plants()) if (p->name() == name) return p;
    return nullptr;
  }

  // Log channels of the physics: joint q/qd/tau, base pose and twist, composite mass
  // properties, momentum and energy, effector states.
  virtual void declare_channels(Channels& channels) = 0;

  // Empty when every state is finite, else e.g. "body 'arm' link 'l2': joint rate qd is nan".
  virtual std::string check_finite() const = 0;
  // check_finite(...).empty(), which a world may answer faster: the run asks this after
  // every step and calls check_finite for the words only when it says false.
  virtual bool state_ok() const { return check_finite().empty(); }

  virtual void link_poses(std::vector<LinkPose>& out) const = 0;

  // What frames show besides the visuals (appends to out). The default gives each plant's
  // centre of mass; worlds with effectors add what these hold.
  virtual void drawables(Drawables& out) {
    for (Plant* p : plants()) out.bodies.push_back({p->name(), p->composite().com});
  }

  // Messages the world wants in the log of events (a tank ran dry at t = ...).
  virtual std::vector<std::string> take_events() { return {}; }
  // False when take_events would give nothing (the run asks this after every step).
  virtual bool has_events() const { return true; }

  // Summary metrics of the physics (effectors' fits and totals), at the end of the run.
  virtual void finish(Metrics& metrics) { (void)metrics; }

  // One-line description of the stepping used, for the manifest ("rk4 over Bullet ...").
  virtual std::string stepper_description() const = 0;

  // The dynamic state: the vector the integrators advance, every plant's part in turn
  // (a Bullet plant's layout is in engine/physics/bullet_plant.h: positions, rates,
  // effector states, in Bullet's frames; an analytic model's is its own). state_names()
  // gives each element a name ("arm.joint1.q", "craft.base.q_principal.w", "link.x[0]").
  // get_state copies it out (state_size() numbers); set_state replaces it and drops all
  // that was computed from the old one (caches, an integrator's carried derivative), so
  // the next step starts from y with the commands held now. Between steps only.
  virtual int state_size() const { return 0; }
  virtual void get_state(double* y) const { (void)y; }
  virtual void set_state(const double* y) { (void)y; }
  virtual std::vector<std::string> state_names() const { return {}; }
  // Why that stepping was chosen (integrator="auto": what needs contact, or that nothing
  // can touch), for the summary and the manifest; "" when there is nothing to say.
  virtual std::string stepper_reason() const { return ""; }
};

}  // namespace tvsim
