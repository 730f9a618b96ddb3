// The command line on imported models: `tvsim check` prints the imported tree and every
// warning, `tvsim run` runs a bare URDF or MJCF (models from outside this repository:
// Debian's dart-doc and libmujoco-samples) and records the imported files with their
// hashes in the manifest.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/core/sha256.h"
#include "tests/read_file.h"

namespace tvsim {
namespace {

namespace fs = std::filesystem;
const std::string kModels = std::string(TVSIM_TEST_DIR) + "/import/models";
const std::string kKr5 = "/usr/share/doc/dart/data/urdf/KR5/KR5 sixx R650.urdf";
const std::string kHumanoid = "/usr/share/mujoco/model/humanoid/humanoid.xml";

struct Result {
  int rc = -1;
  std::string out;
};

Result sh(const std::string& args) {
  Result r;
  FILE* p = popen((std::string(TVSIM_BINARY) + " " + args + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (fgets(buf, sizeof buf, p)) r.out += buf;
  r.rc = WEXITSTATUS(pclose(p));
  return r;
}

Result sh_cmd(const std::string& command) {
  Result r;
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (fgets(buf, sizeof buf, p)) r.out += buf;
  r.rc = WEXITSTATUS(pclose(p));
  return r;
}

// The command with environment assignments ("NAME=value ") before it.
Result sh_env(const std::string& env, const std::string& args) { return sh_cmd(env + TVSIM_BINARY + " " + args); }

std::string q(const std::string& s) { return "'" + s + "'"; }

using tvsim::testing::read_file;

TEST(ImportCli, CheckPrintsTheTreeMassesAndLimits) {
  const Result r = sh("check " + q(kModels + "/arm.urdf"));
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("imported URDF " + kModels + "/arm.urdf"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("body 'arm': fixed base, 5 links, 4 joint dof"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("base (pedestal)  mass 4 kg"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("fore  mass 1.4 kg  <- revolute 'shoulder_pitch'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("limits [-2.5, 2.5] rad effort 60 N m velocity 4 rad/s damping 0.1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ram  mass 0.6 kg  <- prismatic 'slide'"), std::string::npos) << r.out;
}

TEST(ImportCli, CheckPrintsEveryWarning) {
  const Result r = sh("check " + q(kModels + "/warnings.urdf"));
  ASSERT_EQ(r.rc, 0) << r.out;
  int n = 0;
  for (size_t p = r.out.find(": warning: <"); p != std::string::npos; p = r.out.find(": warning: <", p + 1)) ++n;
  EXPECT_EQ(n, 10) << r.out;
  EXPECT_NE(r.out.find(kModels + "/warnings.urdf:51: warning: <transmission>: [transmission]"), std::string::npos) << r.out;
}

TEST(ImportCli, RunsAUrdfFromOutsideTheRepository) {
  const fs::path out = fs::path(::testing::TempDir()) / "tvsim_run_kr5";
  fs::remove_all(out);
  const Result r = sh("run " + q(kKr5) + " --quiet --no-frames --out " + q(out.string()));
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto summary = nlohmann::json::parse(read_file(out / "summary.json"));
  EXPECT_EQ(summary["status"], "done");
  EXPECT_TRUE(fs::exists(out / "log.csv"));
  EXPECT_TRUE(fs::exists(out / "plots"));
  const auto manifest = nlohmann::json::parse(read_file(out / "manifest.json"));
  ASSERT_EQ(manifest["imports"].size(), 1u);
  const auto& im = manifest["imports"][0];
  EXPECT_EQ(im["format"], "urdf");
  // the URDF and its seven STL meshes, each with the SHA-256 of its bytes
  ASSERT_EQ(im["files"].size(), 8u);
  for (const auto& f : im["files"]) {
    const std::string path = f["file"];
    EXPECT_EQ(f["sha256"], sha256_hex(read_file(path))) << path;
  }
}

TEST(ImportCli, RunsAnMjcfFromOutsideTheRepository) {
  const fs::path out = fs::path(::testing::TempDir()) / "tvsim_run_humanoid";
  fs::remove_all(out);
  const Result r = sh("run " + q(kHumanoid) + " --no-frames --out " + q(out.string()));
  ASSERT_EQ(r.rc, 0) << r.out;
  // the warnings are printed at the start
  EXPECT_NE(r.out.find(kHumanoid + ":65: warning: <camera>: [camera]"), std::string::npos) << r.out;
  const auto summary = nlohmann::json::parse(read_file(out / "summary.json"));
  EXPECT_EQ(summary["status"], "done");
  const auto manifest = nlohmann::json::parse(read_file(out / "manifest.json"));
  // its world's floor collides: contact, on Bullet's stepping (tests/import/mjcf_world_test.cc)
  EXPECT_NE(std::string(manifest["stepper"]).find("bullet"), std::string::npos);
  EXPECT_DOUBLE_EQ(double(manifest["dt"]), 0.005);  // the MJCF's <option timestep>
  ASSERT_EQ(manifest["imports"].size(), 1u);
  // 21 motor, 3 camera, 2 light, 1 option, 1 contact (no world-geom: the floor is imported;
  // no collision: the geoms collide)
  EXPECT_EQ(manifest["imports"][0]["warnings"].size(), 28u);
  // the model file, with the hash of the bytes MuJoCo was given
  ASSERT_EQ(manifest["imports"][0]["files"].size(), 1u);
  EXPECT_EQ(manifest["imports"][0]["files"][0]["sha256"], sha256_hex(read_file(kHumanoid)));
}

// MuJoCo is loaded only when an MJCF model is imported: tvsim itself links no MuJoCo
// library, and without one a scene runs while MJCF import says what it needs.
TEST(ImportCli, MujocoIsLoadedOnlyForMjcf) {
  const std::string none = "TVSIM_MUJOCO_LIBRARY=/nonexistent/libmujoco.so.2.2.2 ";
  const Result mjcf = sh_env(none, "check " + q(kHumanoid));
  EXPECT_EQ(mjcf.rc, 2) << mjcf.out;
  EXPECT_NE(mjcf.out.find(kHumanoid + ":1: error: <mjcf>: MJCF import needs MuJoCo 2.2.2"), std::string::npos)
      << mjcf.out;
  const Result urdf = sh_env(none, "check " + q(kModels + "/arm.urdf"));
  EXPECT_EQ(urdf.rc, 0) << urdf.out;
  const Result ldd = sh_cmd("ldd " + q(TVSIM_BINARY));
  ASSERT_EQ(ldd.rc, 0) << ldd.out;
  EXPECT_NE(ldd.out.find("libc.so"), std::string::npos) << ldd.out;  // ldd listed the libraries
  EXPECT_EQ(ldd.out.find("mujoco"), std::string::npos) << ldd.out;
}

TEST(ImportCli, ASceneHoldingAUrdf) {
  const fs::path dir = fs::path(::testing::TempDir()) / "tvsim_scene_urdf";
  fs::create_directories(dir);
  fs::copy_file(kModels + "/arm.urdf", dir / "arm.urdf", fs::copy_options::overwrite_existing);
  std::ofstream(dir / "scene.xml") << "<tvsim>\n  <physics dt=\"0.001\" duration=\"0.2\"/>\n"
                                      "  <multibody name=\"left\" urdf=\"arm.urdf\" pos=\"0 0.5 0\"/>\n"
                                      "  <multibody name=\"right\" urdf=\"arm.urdf\" pos=\"0 -0.5 0\"/>\n"
                                      "  <controller name=\"hold\" type=\"pd\" body=\"left\" Kp=\"50\" Kd=\"5\"/>\n"
                                      "</tvsim>\n";
  const Result c = sh("check " + q((dir / "scene.xml").string()));
  ASSERT_EQ(c.rc, 0) << c.out;
  EXPECT_NE(c.out.find("body 'left'"), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("body 'right'"), std::string::npos) << c.out;
  const fs::path out = dir / "run";
  fs::remove_all(out);
  const Result r = sh("run " + q((dir / "scene.xml").string()) + " --quiet --no-frames --out " + q(out.string()));
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto manifest = nlohmann::json::parse(read_file(out / "manifest.json"));
  EXPECT_EQ(manifest["imports"].size(), 2u);
}

}  // namespace
}  // namespace tvsim
