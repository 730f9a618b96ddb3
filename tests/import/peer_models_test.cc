// Models nobody here wrote, run passive with their joint stops and friction as the files
// give them: DART's robots (dart-doc: the WAM, Atlas, DRC-Hubo, KUKA KR5) and MuJoCo's
// samples without contact (libmujoco-samples: the humanoid, its body from humanoid100,
// the tendon arm, the slider-crank). Each falls under gravity for 5 s from its zero pose;
// its joints swing onto their stops, several at once, bounce and come to rest on them.
// Checked on tvsim's integrators: the run does not fail, no joint is ever beyond a stop,
// and the total energy never rises over a step by more than the integrator's own error
// (these models have no energy source: every impact and all damping take energy).
// Bullet's stepping runs the same models without failing. The comparison with MuJoCo
// with stops and friction off is mujoco_reference_test.cc.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "tvsim/error.h"
#include "engine/import/import.h"
#include "engine/physics/bullet_plant.h"
#include "engine/physics/bullet_world.h"

namespace tvsim {
namespace {

namespace fs = std::filesystem;

const std::string kSamples = "/usr/share/mujoco/model";     // Debian's libmujoco-samples
const std::string kDart = "/usr/share/doc/dart/data";        // Debian's dart-doc

struct Peer {
  std::string name, file, format;
  std::vector<std::string> package_path;
  bool fixed = false;     // MJCF: a fixed base for a free root (the limbs then swing onto their stops)
  std::string root;       // MJCF: the tree, for a file with several
};

std::vector<std::string> wam_packages() {
  // package://herb_description/meshes/wam/...: a package directory on the package path.
  const fs::path pkgs = fs::path(testing::TempDir()) / "tvsim_peer_wam_packages";
  fs::create_directories(pkgs);
  std::error_code ec;
  fs::create_directory_symlink(kDart + "/urdf/wam", pkgs / "herb_description", ec);
  return {pkgs.string()};
}

std::vector<Peer> peers() {
  return {
      {"wam", kDart + "/urdf/wam/wam.urdf", "urdf", wam_packages(), false, ""},
      {"kr5", kDart + "/urdf/KR5/KR5 sixx R650.urdf", "urdf", {}, false, ""},
      {"atlas", kDart + "/sdf/atlas/atlas_v3_no_head.urdf", "urdf", {}, false, ""},
      {"drchubo", kDart + "/urdf/drchubo/drchubo.urdf", "urdf", {kDart + "/urdf"}, false, ""},
      {"humanoid", kSamples + "/humanoid/humanoid.xml", "mjcf", {}, false, ""},
      {"humanoid_fixed", kSamples + "/humanoid/humanoid.xml", "mjcf", {}, true, ""},
      {"humanoid_body_fixed", kSamples + "/humanoid100/humanoid_body.xml", "mjcf", {}, true, ""},
      {"arm26", kSamples + "/tendon_arm/arm26.xml", "mjcf", {}, false, ""},
      {"slider_crank_body1", kSamples + "/slider_crank/slider_crank.xml", "mjcf", {}, false, "body1"},
      {"slider_crank_body3", kSamples + "/slider_crank/slider_crank.xml", "mjcf", {}, false, "body3"},
  };
}

std::unique_ptr<World> peer_world(const Peer& p, Integrator integ, double dt) {
  ModelImportRequest rq;
  rq.file = p.file;
  rq.format = p.format;
  rq.name = "robot";
  rq.package_path = p.package_path;
  rq.root = p.root;
  if (p.format == "urdf" || p.fixed) rq.fixed_base = true;
  ModelImportResult res = import_model(rq);
  SceneSpec s;
  s.physics.dt = dt;
  s.physics.integrator = integ;
  s.physics.gravity = res.physics ? res.physics->gravity : Vec3(0, 0, -9.81);
  s.bodies.push_back(res.body);
  return make_bullet_world(s);
}

struct PeerRun {
  long steps = 0, impacts = 0, stops = 0;
  double worst_rise = 0.0, worst_beyond = 0.0, E0 = 0.0, E1 = 0.0;
};

PeerRun run_peer(const Peer& p, Integrator integ, double dt, double duration) {
  auto world = peer_world(p, integ, dt);
  BulletPlant& plant = *dynamic_cast<BulletPlant*>(world->plants().front());
  PeerRun r;
  r.stops = long(plant.stops().size());
  VecX e;
  plant.truth("energy", e);
  r.E0 = e[0];
  double E = e[0];
  const long steps = std::lround(duration / dt);
  for (long k = 0; k < steps; ++k) {
    world->step(dt);
    EXPECT_TRUE(world->check_finite().empty()) << p.name << " at t = " << world->time();
    plant.truth("energy", e);
    r.worst_rise = std::max(r.worst_rise, e[0] - E);
    E = e[0];
    for (const auto& st : plant.stops()) {
      const double q = plant.state()[st.qi];
      r.worst_beyond = std::max({r.worst_beyond, st.lower - q, q - st.upper});
    }
    ++r.steps;
  }
  r.E1 = E;
  r.impacts = plant.joint_event_stats().impacts;
  return r;
}

class PeerModel : public ::testing::TestWithParam<Peer> {};

// The energy a step may gain from the integrator alone: RK4's local error on these
// models at 1 ms (the light wrists whip at up to 30 rad/s) is below 1e-7 J; an impact that
// added energy would show at the size of the impact (measured losses 1e-3 to 10 J).
constexpr double kRiseTol = 1e-6;

TEST_P(PeerModel, RunsFiveSecondsPassiveWithStopsOnRk4) {
  const Peer& p = GetParam();
  ASSERT_TRUE(fs::exists(p.file)) << p.file << " is not installed (scripts/setup-debian.sh installs dart-doc and libmujoco-samples)";
  PeerRun r;
  try {
    r = run_peer(p, Integrator::Rk4, 1e-3, 5.0);
  } catch (const std::exception& e) {
    FAIL() << e.what();
  }
  std::printf("[ measured ] %s, rk4 1 ms, 5 s: %ld stops, %ld impacts; energy %.4g -> %.4g J, largest rise over a "
              "step %.2e J; farthest beyond a stop %.1e\n", p.name.c_str(), r.stops, r.impacts, r.E0, r.E1,
              r.worst_rise, r.worst_beyond);
  EXPECT_EQ(r.steps, 5000);
  EXPECT_LT(r.worst_rise, kRiseTol);
  EXPECT_LE(r.worst_beyond, 1e-11);
}

TEST_P(PeerModel, RunsTwoSecondsPassiveWithStopsOnDopri5AndBulletStepping) {
  const Peer& p = GetParam();
  ASSERT_TRUE(fs::exists(p.file)) << p.file << " is not installed (scripts/setup-debian.sh installs dart-doc and libmujoco-samples)";
  PeerRun d, b;
  try {
    d = run_peer(p, Integrator::Dopri5, 1e-3, 2.0);
    b = run_peer(p, Integrator::Bullet, 1e-3, 2.0);
  } catch (const std::exception& e) {
    FAIL() << e.what();
  }
  std::printf("[ measured ] %s, 2 s: dopri5 %ld impacts, largest energy rise %.2e J; bullet stepping: largest rise "
              "%.2e J, farthest beyond a stop %.1e\n", p.name.c_str(), d.impacts, d.worst_rise, b.worst_rise,
              b.worst_beyond);
  EXPECT_LT(d.worst_rise, kRiseTol);
  EXPECT_LE(d.worst_beyond, 1e-11);
}

INSTANTIATE_TEST_SUITE_P(DartAndMujocoSamples, PeerModel, ::testing::ValuesIn(peers()),
                         [](const ::testing::TestParamInfo<Peer>& i) { return i.param.name; });

}  // namespace
}  // namespace tvsim
