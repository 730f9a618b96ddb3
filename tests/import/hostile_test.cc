// Hostile model files, generated here (too large to keep in the repository): no
// recursion whose depth grows with the model, the joint-dof limit on every way a model
// arrives, and include chains bounded. Each must end in a clear error (or a model that
// runs), never a crash. Small hostile fixtures live in tests/import/malformed.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <sys/wait.h>

#include "tvsim/error.h"
#include "engine/import/import.h"
#include "engine/physics/bullet_world.h"

namespace tvsim {
namespace {

namespace fs = std::filesystem;

const char* kInertial = "<inertial><origin xyz=\"0 0 -0.01\"/><mass value=\"0.1\"/>"
                        "<inertia ixx=\"1e-4\" ixy=\"0\" ixz=\"0\" iyy=\"1e-4\" iyz=\"0\" izz=\"1e-4\"/></inertial>";

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("tvsim_hostile_" + name);
  fs::create_directories(d);
  return d;
}

// A chain of n links below a root: `type` joints, the last one `last` (revolute or fixed).
std::string chain_urdf(int n, const std::string& type, const std::string& last) {
  std::string s = "<robot name=\"chain\">\n<link name=\"l0\">" + std::string(kInertial) + "</link>\n";
  for (int i = 1; i <= n; ++i) {
    s += "<link name=\"l" + std::to_string(i) + "\">" + kInertial + "</link>\n";
    const std::string t = i == n ? last : type;
    s += "<joint name=\"j" + std::to_string(i) + "\" type=\"" + t + "\"><parent link=\"l" + std::to_string(i - 1) +
         "\"/><child link=\"l" + std::to_string(i) + "\"/><origin xyz=\"0 0 -0.01\"/>" +
         (t == "continuous" ? "<axis xyz=\"0 1 0\"/>" : "") + "</joint>\n";
  }
  return s + "</robot>\n";
}

std::string write(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
  return p.string();
}

struct Result {
  int rc = -1;
  bool signalled = false;
  std::string out;
};

Result tvsim(const std::string& args) {
  Result r;
  FILE* p = popen((std::string(TVSIM_BINARY) + " " + args + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (fgets(buf, sizeof buf, p)) r.out += buf;
  const int st = pclose(p);
  r.signalled = WIFSIGNALED(st) || (WIFEXITED(st) && WEXITSTATUS(st) >= 128);
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

ModelImportRequest request(const std::string& file, const std::string& format) {
  ModelImportRequest rq;
  rq.file = file;
  rq.format = format;
  rq.name = "m";
  return rq;
}

// 10,000 revolute joints in a chain: refused by the dof limit at the model file, with no
// recursion on the way there (it crashed the importer before).
TEST(HostileModel, UrdfChainOf10000LinksIsRefusedByTheDofLimit) {
  const std::string f = write(temp_dir("chain") / "chain10000.urdf", chain_urdf(10000, "continuous", "continuous"));
  try {
    import_model(request(f, "urdf"));
    FAIL() << "a 10,000-dof chain was imported";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(f + ":1: error: <robot>: "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("10000 joint degrees of freedom"), std::string::npos) << e.what();
  }
}

// One moving link under 6,000 fixed joints: 1 dof, a legal model; it imports (depth first,
// in file order) and `check` builds its world.
TEST(HostileModel, UrdfLinkUnder6000FixedJointsImportsAndChecks) {
  const std::string f = write(temp_dir("fixed") / "fixed6000.urdf", chain_urdf(6000, "fixed", "continuous"));
  const ModelImportResult r = import_model(request(f, "urdf"));
  ASSERT_EQ(r.body.links.size(), 6000u);
  EXPECT_EQ(r.body.joint_dofs(), 1);
  for (size_t k = 0; k < r.body.links.size(); ++k) ASSERT_EQ(r.body.links[k].parent, int(k) - 1);
  EXPECT_EQ(r.body.links.back().name, "l6000");
  const Result c = tvsim("check '" + f + "'");
  EXPECT_FALSE(c.signalled) << c.out;
  EXPECT_EQ(c.rc, 0) << c.out;
}

// A bare model (`tvsim run MODEL`) is held to the dof limit as a scene's multibody is.
TEST(HostileModel, BareModelOver4096DofIsRefused) {
  const std::string f = write(temp_dir("bare") / "chain5000.urdf", chain_urdf(5000, "continuous", "continuous"));
  for (const char* cmd : {"check", "run --quiet --no-frames --out '" }) {
    std::string args = std::string(cmd);
    if (args.rfind("run", 0) == 0) args += (temp_dir("bare") / "run").string() + "'";
    const Result r = tvsim(args + " '" + f + "'");
    EXPECT_FALSE(r.signalled) << r.out;
    EXPECT_EQ(r.rc, 2) << cmd << ": " << r.out;
    EXPECT_NE(r.out.find("5000 joint degrees of freedom"), std::string::npos) << r.out;
  }
}

// A SceneSpec made in code meets the same limit when its world is built.
TEST(HostileModel, SpecInCodeOver4096DofIsRefusedByThePhysics) {
  SceneSpec s;
  s.physics.dt = 1e-3;
  s.physics.duration = 1e-3;
  MultibodySpec mb;
  mb.name = "long";
  for (int i = 0; i < 5000; ++i) {
    LinkSpec l;
    l.name = "l" + std::to_string(i);
    l.parent = i - 1;
    l.joint.name = "j" + std::to_string(i);
    l.inertial.mass = 0.1;
    l.inertial.inertia = 1e-4 * Mat3::Identity();
    mb.links.push_back(l);
  }
  s.bodies.push_back(mb);
  try {
    make_bullet_world(s);
    FAIL() << "a 5000-dof multibody was built";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("5000 joint degrees of freedom"), std::string::npos) << e.what();
  }
}

#ifdef TVSIM_HAVE_MUJOCO
// A chain of includes 40 deep (each file includes the next): refused at the include that
// goes too deep, before MuJoCo sees it.
TEST(HostileModel, MjcfIncludeChainIsBounded) {
  const fs::path d = temp_dir("includes");
  const int n = 40;
  for (int i = 0; i < n; ++i) {
    std::string s = "<mujoco>\n";
    if (i + 1 < n) s += "  <include file=\"part" + std::to_string(i + 1) + ".xml\"/>\n";
    else s += "  <worldbody><body name=\"b\"><joint type=\"hinge\"/><geom size=\"0.1\"/></body></worldbody>\n";
    s += "</mujoco>\n";
    write(d / ("part" + std::to_string(i) + ".xml"), s);
  }
  try {
    import_model(request((d / "part0.xml").string(), "mjcf"));
    FAIL() << "40 nested includes were imported";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(":2: error: <include>: "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("includes nested deeper than"), std::string::npos) << e.what();
  }
}

// Two files including each other: the cycle is named at the include that closes it.
TEST(HostileModel, MjcfIncludeCycleOfTwoFiles) {
  const fs::path d = temp_dir("cycle");
  write(d / "a.xml", "<mujoco>\n  <include file=\"b.xml\"/>\n  <worldbody><body name=\"x\"><joint/><geom size=\"0.1\"/></body></worldbody>\n</mujoco>\n");
  write(d / "b.xml", "<mujoco>\n\n  <include file=\"a.xml\"/>\n</mujoco>\n");
  try {
    import_model(request((d / "a.xml").string(), "mjcf"));
    FAIL() << "an include cycle was imported";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind((d / "b.xml").string() + ":3: error: <include>: ", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find("include cycle"), std::string::npos) << e.what();
  }
}
#endif

}  // namespace
}  // namespace tvsim
