// Scenes of a small spacecraft built in code, for the spacecraft tests.
#pragma once

#include <functional>
#include <initializer_list>
#include <map>
#include <memory>
#include <string>
#include <utility>

#include "engine/physics/bullet_plant.h"
#include "engine/physics/bullet_world.h"
#include "engine/physics/effectors/fuel_tank.h"
#include "engine/spec/spec.h"
#include "engine/core/world.h"
#include "tvsim/controller.h"

namespace tvsim::test {

using Params = std::initializer_list<std::pair<const char*, std::string>>;

inline ElementSpec element(const std::string& kind, const std::string& name, Params params,
                           std::initializer_list<ElementSpec> children = {}) {
  ElementSpec e;
  e.kind = kind;
  e.name = name;
  e.body = "sc";
  e.link = "base";
  e.loc = {"test.xml", 1};
  e.params = ParamMap(kind, e.loc);
  for (const auto& [k, v] : params) e.params.set(k, ParamValue{v, e.loc});
  e.children = children;
  for (auto& c : e.children) { c.body = "sc"; c.link = "base"; }
  return e;
}

// A floating hub: mass [kg], inertia about its COM at the base origin, no gravity, RK4.
inline SceneSpec hub_scene(double mass, const Mat3& inertia, double dt, const Vec3& w0 = Vec3::Zero()) {
  SceneSpec s;
  s.file = "test.xml";
  s.physics.dt = dt;
  s.physics.gravity = Vec3::Zero();
  s.physics.integrator = Integrator::Rk4;
  MultibodySpec mb;
  mb.name = "sc";
  mb.fixed_base = false;
  mb.base_inertial.mass = mass;
  mb.base_inertial.inertia = inertia;
  mb.base_angular_velocity = w0;
  s.bodies.push_back(mb);
  return s;
}

// A plant's channels by name, read when asked (what the log would sample at that moment).
struct ChannelGetters : Channels {
  std::map<std::string, std::function<double()>> get;
  using Channels::add;
  void add(const std::string& name, const std::string&, const std::string&, std::function<double()> g) override {
    get[name] = std::move(g);
  }
};

inline BulletPlant& plant_of(World& w) { return *dynamic_cast<BulletPlant*>(w.plants().front()); }

template <class T>
T* effector(BulletPlant& p, const std::string& name) {
  for (const auto& e : p.effectors())
    if (e->name() == name) return dynamic_cast<T*>(e.get());
  return nullptr;
}

inline Mat3 small_products() {
  Mat3 I;
  I << 30, 0.4, -0.3, 0.4, 35, 0.5, -0.3, 0.5, 25;
  return I;
}

}  // namespace tvsim::test
