// The files of an MJCF model: tvsim resolves every path MuJoCo would open (includes,
// meshes, textures, height fields, with meshdir and texturedir), refuses what lies
// outside the allowed roots, what is not a regular file and what is too large, and hands
// MuJoCo its own copies through MuJoCo's virtual file system. The compiled model is held
// to MuJoCo's own load of the same files from disk.
#ifdef TVSIM_HAVE_MUJOCO
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <nlohmann/json.hpp>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tvsim/error.h"
#include "engine/core/sha256.h"
#include "engine/import/import.h"
#include "tests/read_file.h"

namespace tvsim {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("tvsim_mjcf_files_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return fs::canonical(d);
}

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// A binary STL box of the given half-extents, centred on the origin.
std::string stl_box(float hx, float hy, float hz) {
  const float v[8][3] = {{-hx, -hy, -hz}, {hx, -hy, -hz}, {hx, hy, -hz}, {-hx, hy, -hz},
                         {-hx, -hy, hz},  {hx, -hy, hz},  {hx, hy, hz},  {-hx, hy, hz}};
  const int f[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                        {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  std::string s(80, ' ');
  const std::uint32_t n = 12;
  s.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : f) {
    const float normal[3] = {0, 0, 0};
    s.append(reinterpret_cast<const char*>(normal), 12);
    for (int k : t) s.append(reinterpret_cast<const char*>(v[k]), 12);
    s.append(2, '\0');
  }
  return s;
}

ModelImportRequest request(const fs::path& file, std::vector<std::string> roots) {
  ModelImportRequest rq;
  rq.file = file.string();
  rq.format = "mjcf";
  rq.name = "m";
  rq.allowed_roots = std::move(roots);
  return rq;
}

std::string import_error(const ModelImportRequest& rq) {
  try {
    import_mjcf(rq);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(imported)";
}

const char* kBody = "<worldbody><body name=\"b\"><joint type=\"hinge\"/><geom size=\"0.1\"/></body></worldbody>";

struct Result {
  int rc = -1;
  std::string out;
};

Result sh(const std::string& command) {
  Result r;
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (fgets(buf, sizeof buf, p)) r.out += buf;
  const int st = pclose(p);
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

TEST(MjcfFiles, IncludeOutsideTheAllowedRootsIsRefused) {
  const fs::path d = fresh_dir("include_outside");
  write(d / "outside" / "part.xml", std::string("<mujoco>") + kBody + "</mujoco>");
  write(d / "model" / "robot.xml", "<mujoco>\n  <include file=\"../outside/part.xml\"/>\n</mujoco>\n");
  const std::string e = import_error(request(d / "model" / "robot.xml", {(d / "model").string()}));
  EXPECT_EQ(e.rfind((d / "model" / "robot.xml").string() + ":2: error: <include>: ", 0), 0u) << e;
  EXPECT_NE(e.find("outside the allowed roots"), std::string::npos) << e;
}

TEST(MjcfFiles, AbsoluteMeshAndMeshdirOutsideTheRootsAreRefused) {
  const fs::path d = fresh_dir("mesh_outside");
  write(d / "a.xml", "<mujoco>\n  <asset>\n    <mesh name=\"m\" file=\"/etc/passwd\"/>\n  </asset>\n  " +
                         std::string(kBody) + "\n</mujoco>\n");
  std::string e = import_error(request(d / "a.xml", {d.string()}));
  EXPECT_EQ(e.rfind((d / "a.xml").string() + ":3: error: <mesh>: ", 0), 0u) << e;
  EXPECT_NE(e.find("'/etc/passwd' resolves to '/etc/passwd', outside the allowed roots"), std::string::npos) << e;
  write(d / "b.xml", "<mujoco>\n  <compiler meshdir=\"/etc\"/>\n  <asset>\n    <mesh name=\"m\" file=\"passwd\"/>\n"
                     "  </asset>\n  " + std::string(kBody) + "\n</mujoco>\n");
  e = import_error(request(d / "b.xml", {d.string()}));
  EXPECT_EQ(e.rfind((d / "b.xml").string() + ":4: error: <mesh>: ", 0), 0u) << e;
  EXPECT_NE(e.find("outside the allowed roots"), std::string::npos) << e;
}

TEST(MjcfFiles, SymbolicLinkOutOfTheRootsIsRefused) {
  const fs::path d = fresh_dir("symlink");
  write(d / "secret" / "part.xml", std::string("<mujoco>") + kBody + "</mujoco>");
  fs::create_directories(d / "model");
  fs::create_symlink(d / "secret" / "part.xml", d / "model" / "part.xml");
  write(d / "model" / "robot.xml", "<mujoco>\n  <include file=\"part.xml\"/>\n</mujoco>\n");
  const std::string e = import_error(request(d / "model" / "robot.xml", {(d / "model").string()}));
  EXPECT_NE(e.find(":2: error: <include>: 'part.xml' resolves to '" + (d / "secret" / "part.xml").string() +
                   "', outside the allowed roots"), std::string::npos) << e;
}

// A FIFO named as a texture: refused without opening it (opening would wait for a writer
// for ever). The command runs under `timeout`, so a hang fails the test instead of
// stopping the suite.
TEST(MjcfFiles, FifoIsRefusedWithoutOpeningIt) {
  const fs::path d = fresh_dir("fifo");
  ASSERT_EQ(::mkfifo((d / "grid.png").c_str(), 0600), 0);
  write(d / "robot.xml", "<mujoco>\n  <asset>\n    <texture name=\"t\" type=\"2d\" file=\"grid.png\"/>\n  </asset>\n  " +
                             std::string(kBody) + "\n</mujoco>\n");
  const Result r = sh("timeout 20 " + std::string(TVSIM_BINARY) + " check '" + (d / "robot.xml").string() + "'");
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find((d / "robot.xml").string() + ":3: error: <texture>: 'grid.png': '" + (d / "grid.png").string() +
                       "' is not a regular file (a FIFO)"), std::string::npos) << r.out;
}

// A file above the size cap (a sparse file: no disk space) is refused before it is read.
TEST(MjcfFiles, FileAboveTheSizeCapIsRefused) {
  const fs::path d = fresh_dir("size");
  {
    std::ofstream(d / "huge.stl").put('x');
  }
  fs::resize_file(d / "huge.stl", (256u << 20) + 1);
  write(d / "robot.xml", "<mujoco>\n  <asset>\n    <mesh file=\"huge.stl\"/>\n  </asset>\n  " + std::string(kBody) +
                             "\n</mujoco>\n");
  const std::string e = import_error(request(d / "robot.xml", {}));
  EXPECT_NE(e.find(":3: error: <mesh>: '" + (d / "huge.stl").string() + "' is 268435457 bytes; a model's files may be "
                   "at most 268435456 bytes"), std::string::npos) << e;
}

// Two meshes called a.stl in two directories (MuJoCo's virtual file system tells files
// by base name alone), one of them unnamed (MuJoCo names it after its file), an include,
// and meshdir: tvsim's compiled model is MuJoCo's own load of the same files from disk.
TEST(MjcfFiles, SameBaseNamesIncludesAndMeshdirCompileAsMuJoCoFromDisk) {
  const fs::path d = fresh_dir("same_names");
  write(d / "meshes" / "one" / "a.stl", stl_box(0.1f, 0.1f, 0.1f));
  write(d / "meshes" / "two" / "a.stl", stl_box(0.3f, 0.2f, 0.1f));
  write(d / "parts" / "assets.xml",
        "<mujoco>\n  <asset>\n    <mesh file=\"one/a.stl\"/>\n    <mesh name=\"big\" file=\"two/a.stl\"/>\n"
        "  </asset>\n</mujoco>\n");
  write(d / "robot.xml",
        "<mujoco>\n  <compiler meshdir=\"meshes\"/>\n  <include file=\"parts/assets.xml\"/>\n  <worldbody>\n"
        "    <body name=\"small_body\" pos=\"0 0 1\"><joint type=\"hinge\" axis=\"0 1 0\"/>"
        "<geom type=\"mesh\" mesh=\"a\" density=\"1000\"/>\n"
        "      <body name=\"big_body\" pos=\"0 0 -0.5\"><joint type=\"hinge\" axis=\"1 0 0\"/>"
        "<geom type=\"mesh\" mesh=\"big\" density=\"1000\"/></body>\n    </body>\n  </worldbody>\n</mujoco>\n");
  const ModelImportResult r = import_mjcf(request(d / "robot.xml", {d.string()}));
  char err[1000] = "";
  mjModel* m = mj_loadXML((d / "robot.xml").c_str(), nullptr, err, sizeof err);
  ASSERT_NE(m, nullptr) << err;
  ASSERT_EQ(r.body.links.size(), 2u);
  // MuJoCo from disk and tvsim's MuJoCo from its file system: the same numbers
  EXPECT_DOUBLE_EQ(r.body.links[0].inertial.mass, m->body_mass[1]);
  EXPECT_DOUBLE_EQ(r.body.links[1].inertial.mass, m->body_mass[2]);
  // and each the volume of its own file's box (0.008 and 0.048 m^3 at 1000 kg/m^3; STL
  // vertices are single precision)
  EXPECT_NEAR(m->body_mass[1], 8.0, 1e-5);
  EXPECT_NEAR(m->body_mass[2], 48.0, 1e-5);
  // the same principal moments (tvsim keeps the tensor in body axes: its trace is theirs)
  EXPECT_NEAR(r.body.links[1].inertial.inertia.trace(), m->body_inertia[6] + m->body_inertia[7] + m->body_inertia[8],
              1e-12 * r.body.links[1].inertial.inertia.trace());
  mj_deleteModel(m);
  // every file read is listed once, with the SHA-256 of its bytes
  ASSERT_EQ(r.record.files.size(), 4u);
  ASSERT_EQ(r.record.file_hashes.size(), 4u);
  for (size_t k = 0; k < r.record.files.size(); ++k)
    EXPECT_EQ(r.record.file_hashes[k], sha256_hex(tvsim::testing::read_file(r.record.files[k]))) << r.record.files[k];
}

// MuJoCo itself opens no file of the model: traced, the only opens of the model's
// directory are tvsim's own, one per file.
TEST(MjcfFiles, MujocoOpensNoFileItself) {
  if (sh("strace -V").rc != 0) GTEST_SKIP() << "strace is not installed";
  const fs::path d = fresh_dir("no_open");
  write(d / "meshes" / "box.stl", stl_box(0.1f, 0.1f, 0.1f));
  write(d / "part.xml", "<mujoco>\n  <asset><mesh file=\"box.stl\"/></asset>\n</mujoco>\n");
  write(d / "robot.xml", "<mujoco>\n  <compiler meshdir=\"meshes\"/>\n  <include file=\"part.xml\"/>\n  <worldbody>\n"
                         "    <body name=\"b\"><joint type=\"hinge\"/><geom type=\"mesh\" mesh=\"box\"/></body>\n"
                         "  </worldbody>\n</mujoco>\n");
  // LeakSanitizer cannot run under ptrace: a sanitizer build's leak check is off for this run.
  const Result r = sh("ASAN_OPTIONS=detect_leaks=0 strace -f -e trace=open,openat -o '" + (d / "trace.txt").string() +
                      "' " + TVSIM_BINARY + " check '" + (d / "robot.xml").string() + "'");
  ASSERT_EQ(r.rc, 0) << r.out;
  // tvsim opens model files with O_NOFOLLOW (after resolving links itself); MuJoCo's
  // fopen and tinyxml2's LoadFile would not
  const std::string trace = tvsim::testing::read_file(d / "trace.txt");
  std::istringstream lines(trace);
  std::map<std::string, int> opens;
  for (std::string l; std::getline(lines, l);) {
    for (const char* f : {"robot.xml", "part.xml", "meshes/box.stl"}) {
      if (l.find("\"" + (d / f).string() + "\"") == std::string::npos) continue;
      ++opens[f];
      EXPECT_NE(l.find("O_NOFOLLOW"), std::string::npos) << "an open that is not tvsim's:\n" << l;
    }
  }
  for (const char* f : {"robot.xml", "part.xml", "meshes/box.stl"}) EXPECT_GE(opens[f], 1) << f << "\n" << trace;
  EXPECT_EQ(trace.find("nonexistent-tvsim-vfs"), std::string::npos) << "MuJoCo looked for a file on disk";
}

// A scene that imports an MJCF file whose include lies outside the scene's roots.
TEST(MjcfFiles, SceneImportingAnMjcfWithAPartOutsideItsRootsIsRefused) {
  const fs::path d = fresh_dir("scene");
  write(d / "other" / "part.xml", std::string("<mujoco>") + kBody + "</mujoco>");
  write(d / "scene" / "robot.xml", "<mujoco>\n  <include file=\"../other/part.xml\"/>\n</mujoco>\n");
  write(d / "scene" / "scene.xml", "<tvsim>\n  <physics dt=\"0.001\" duration=\"0.01\"/>\n"
                                   "  <multibody name=\"r\" mjcf=\"robot.xml\"/>\n</tvsim>\n");
  const Result r = sh(std::string(TVSIM_BINARY) + " check '" + (d / "scene" / "scene.xml").string() + "'");
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find((d / "scene" / "robot.xml").string() + ":2: error: <include>: '../other/part.xml' resolves to '" +
                       (d / "other" / "part.xml").string() + "', outside the allowed roots"), std::string::npos)
      << r.out;
  const Result ok = sh(std::string(TVSIM_BINARY) + " check '" + (d / "scene" / "scene.xml").string() +
                       "' --allow-root '" + (d / "other").string() + "'");
  EXPECT_EQ(ok.rc, 0) << ok.out;
}

}  // namespace
}  // namespace tvsim
#endif
