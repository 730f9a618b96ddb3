// The plant's model is independent of the run: a spacecraft of scenes/spacecraft_slosh.xml
// burns fuel (its mass state changes as the thruster's flow says) while its PlantModel stays
// equal, field by field, to the model of a freshly built world of the same scene.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include "engine/physics/bullet_plant.h"
#include "engine/physics/plant_model.h"
#include "engine/scene/load.h"
#include "engine/sim/build_world.h"
#include "engine/core/world.h"

namespace tvsim {
namespace {

// The model is reachable only as const: writing it does not compile.
static_assert(std::is_same_v<decltype(std::declval<const BulletPlant&>().model()), const PlantModel&>);
static_assert(std::is_same_v<decltype(std::declval<BulletPlant&>().model()), const PlantModel&>);

constexpr double kG0 = 9.80665;
// The scene's main thruster: 22 N at an Isp of 220 s, from t1 and t2.
constexpr double kThrust = 22.0, kIsp = 220.0;

// The burn from t = 0 to 50 s; no controller (the thruster couples fire nothing).
SceneSpec burning_spacecraft() {
  LoadOptions o;
  o.overrides["burn_start"] = "0";
  o.overrides["burn_end"] = "50";
  return load_scene(std::string(TVSIM_SOURCE_DIR) + "/scenes/spacecraft_slosh.xml", o);
}

BulletPlant& plant_of(World& w) { return dynamic_cast<BulletPlant&>(*w.plants().front()); }

double total_mass(const PlantMasses& m) {
  return std::accumulate(m.body.begin(), m.body.end(), 0.0, [](double s, const BodyMass& b) { return s + b.mass; });
}

TEST(PlantModel, StaysEqualToAFreshModelWhileTheBurnChangesTheMassState) {
  const SceneSpec spec = burning_spacecraft();
  auto w = build_world(spec);
  BulletPlant& p = plant_of(*w);
  const PlantMasses m0 = p.masses();
  const double M0 = total_mass(m0);
  ASSERT_GT(p.model().links.size(), 0u);  // the slosh modes are links
  ASSERT_GT(p.model().ne, 0);             // the tanks' states
  const double dt = spec.physics.dt, mdot = kThrust / (kIsp * kG0);
  double worst = 0.0;
  const int steps = 300;
  for (int k = 1; k <= steps; ++k) {
    w->step(dt);
    // The mass state loses the thruster's flow, exactly (sums of per-step flows).
    const double t = k * dt;
    worst = std::max(worst, std::abs(total_mass(p.masses()) - (M0 - mdot * t)) / M0);
  }
  EXPECT_LT(worst, 1e-13);
  EXPECT_NEAR(p.exhaust_total().mass, mdot * steps * dt, 1e-12 * M0);
  // The fuel is shared between the bus and the slosh modes' links (whose masses follow the
  // fill): both kinds of body changed, and their centres of mass and inertias with them.
  int changed = 0;
  bool moved = false;
  for (size_t b = 0; b < m0.size(); ++b) {
    changed += p.masses().body[b].mass != m0.body[b].mass;
    moved |= p.masses().com[b] != m0.com[b] || p.masses().inertia[b] != m0.inertia[b];
  }
  EXPECT_NE(p.masses().body[0].mass, m0.body[0].mass);
  EXPECT_GE(changed, 2);
  EXPECT_TRUE(moved);

  // The model is the one a fresh build of the same scene makes, field by field.
  auto fresh = build_world(spec);
  EXPECT_EQ(to_text(p.model()), to_text(plant_of(*fresh).model()));
  // And the fresh world's mass state is the scene's, as the run's was at the start.
  EXPECT_EQ(total_mass(plant_of(*fresh).masses()), M0);
}

// to_text tells two models apart by any one field, down to the last bit of a double.
TEST(PlantModel, TextDiffersWhenOneFieldDiffersByOneBit) {
  auto w = build_world(burning_spacecraft());
  const PlantModel& m = plant_of(*w).model();
  const std::string text = to_text(m);
  PlantModel other = m;
  EXPECT_EQ(to_text(other), text);
  other.links.back().spring_ref = std::nextafter(other.links.back().spring_ref, 1.0);
  EXPECT_NE(to_text(other), text);
  other = m;
  other.effector_offset.back() += 1;
  EXPECT_NE(to_text(other), text);
  other = m;
  other.gravity.z() = -0.0;  // -0 and +0 are different bits
  EXPECT_NE(to_text(other), text);
}

// Loads and effectors complete the model while the world is built; once the state is bound
// to a world, or a step finished, the model is const and adding to it is refused.
TEST(PlantModel, AddingLoadsAfterTheBuildIsAnError) {
  const SceneSpec spec = burning_spacecraft();
  const BulletPlant::Load load{LoadSpec::Kind::Torque, LoadSpec::Frame::World, -1, Vec3::Zero(), TimeFunction{}};
  auto w = build_world(spec);
  BulletPlant& p = plant_of(*w);
  const size_t loads = p.model().loads.size();
  EXPECT_THROW(p.add_load(load), std::logic_error);
  EXPECT_EQ(p.model().loads.size(), loads);

  BulletPlant alone(spec.bodies.front(), spec.physics);  // in no world
  alone.add_load(load);
  EXPECT_EQ(alone.model().loads.size(), 1u);
  alone.finish_step(0.0, 0.0);
  EXPECT_THROW(alone.add_load(load), std::logic_error);
  EXPECT_EQ(alone.model().loads.size(), 1u);
}

}  // namespace
}  // namespace tvsim
