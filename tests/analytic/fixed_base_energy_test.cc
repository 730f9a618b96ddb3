// The energy channel of a fixed-base plant: the base is welded to the world, so its mass
// (1 kg unless the scene gives one) is not part of the system and contributes nothing; the
// energy is the links' m g z and kinetic energy alone. (It used to add the base's constant
// m_base g z_base: 19.62 J for a 1 kg base at z = 2 m.)
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "engine/physics/bullet_world.h"
#include "engine/scene/load.h"
#include "tvsim/plant.h"

namespace tvsim {
namespace {

SceneSpec pendulum(const std::string& base_inertial) {
  return parse_scene_string(R"(<tvsim>
  <physics dt="0.001" duration="1" gravity="0 0 -9.81" integrator="rk4"/>
  <multibody name="arm" base="fixed">
    <base pos="0 0 2">)" + base_inertial + R"(</base>
    <link name="l1" parent="base">
      <joint name="j1" type="revolute" axis="0 1 0" q0="0.7"/>
      <inertial mass="1.5" com="0.4 0 0" diag="0.01 0.02 0.02"/>
    </link>
  </multibody>
</tvsim>)",
                            "fixed_base_energy.xml");
}

double energy(const Plant& p) {
  VecX e;
  EXPECT_TRUE(p.truth("energy", e));
  return e[0];
}

TEST(FixedBaseEnergy, IsTheLinksEnergyWhateverTheBasesMass) {
  // The link's COM at 0.4 m along x rotated by q = 0.7 about y: z = 2 - 0.4 sin(0.7)
  // (a positive rotation about y takes x towards -z).
  const double m = 1.5, g = 9.81, z = 2.0 - 0.4 * std::sin(0.7);
  for (const std::string& base : {std::string(""), std::string(R"(<inertial mass="250" diag="1 1 1"/>)")}) {
    auto w = make_bullet_world(pendulum(base));
    const Plant& p = *w->plant("arm");
    EXPECT_NEAR(energy(p), m * g * z, 1e-9) << "base: '" << base << "'";
    VecX pot;
    ASSERT_TRUE(p.truth("potential", pot));
    EXPECT_NEAR(pot[0], m * g * z, 1e-9);
    // Released, it swings: the total stays, and stays the links' alone.
    const double E0 = energy(p);
    for (int k = 0; k < 500; ++k) w->step(0.001);
    EXPECT_NEAR(energy(p), E0, 1e-8 * E0);
  }
}

}  // namespace
}  // namespace tvsim
