// MJCF worlds: the world body's geoms become static geometry (colliding or drawn), so
// MuJoCo's humanoid lands on its own floor when run bare; sizes and poses are MuJoCo's.
#ifdef TVSIM_HAVE_MUJOCO
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>

#include "engine/import/import.h"
#include "engine/render/png_io.h"
#include "tests/read_file.h"

namespace tvsim {
namespace {

namespace fs = std::filesystem;
const std::string kHumanoid = "/usr/share/mujoco/model/humanoid/humanoid.xml";

ModelImportResult import(const std::string& file, bool collisions) {
  ModelImportRequest rq;
  rq.file = file;
  rq.format = "mjcf";
  rq.name = "m";
  rq.collisions = collisions;
  return import_mjcf(rq);
}

int count(const ImportSpec& rec, const std::string& code) {
  int n = 0;
  for (const auto& w : rec.warnings) n += w.code == code;
  return n;
}

TEST(MjcfWorld, HumanoidFloorIsStaticGeometry) {
  const ModelImportResult with = import(kHumanoid, true);
  ASSERT_EQ(with.world_collisions.size(), 1u);
  EXPECT_EQ(with.world_collisions[0].kind, GeometrySpec::Kind::Plane);
  EXPECT_NEAR(with.world_collisions[0].origin.p.norm(), 0.0, 1e-15);
  EXPECT_EQ(with.world_collisions[0].loc.line, 60);  // <geom name="floor" ...>
  EXPECT_TRUE(with.world_visuals.empty());
  EXPECT_EQ(count(with.record, "world-geom"), 0);
  // collisions off: drawn only, and said so
  const ModelImportResult without = import(kHumanoid, false);
  EXPECT_TRUE(without.world_collisions.empty());
  ASSERT_EQ(without.world_visuals.size(), 1u);
  EXPECT_EQ(count(without.record, "world-geom"), 1);
}

// Every primitive kind of world geom, against MuJoCo's compiled sizes and poses.
TEST(MjcfWorld, WorldPrimitivesHaveMujocosSizesAndPoses) {
  const fs::path d = fs::path(::testing::TempDir()) / "tvsim_mjcf_world";
  fs::create_directories(d);
  const std::string file = (d / "world.xml").string();
  std::ofstream(file) << "<mujoco>\n  <worldbody>\n"
                         "    <geom type=\"plane\" size=\"5 5 0.1\" pos=\"0 0 -0.1\" euler=\"5 0 0\"/>\n"
                         "    <geom type=\"box\" size=\"0.5 0.2 0.1\" pos=\"1 0 0.1\" euler=\"0 0 30\"/>\n"
                         "    <geom type=\"sphere\" size=\"0.3\" pos=\"-1 0 0.3\"/>\n"
                         "    <geom type=\"capsule\" fromto=\"0 1 0.1 0 2 0.1\" size=\"0.1\"/>\n"
                         "    <geom type=\"cylinder\" size=\"0.2 0.4\" pos=\"0 -1 0.4\" contype=\"0\" conaffinity=\"0\""
                         " rgba=\"1 0 0 1\"/>\n"
                         "    <geom type=\"ellipsoid\" size=\"0.1 0.2 0.3\" pos=\"3 3 1\"/>\n"
                         "    <body name=\"ball\" pos=\"0 0 2\"><freejoint/><geom type=\"sphere\" size=\"0.1\"/></body>\n"
                         "  </worldbody>\n</mujoco>\n";
  const ModelImportResult r = import(file, true);
  char err[1000] = "";
  mjModel* m = mj_loadXML(file.c_str(), nullptr, err, sizeof err);
  ASSERT_NE(m, nullptr) << err;
  ASSERT_EQ(r.world_collisions.size(), 4u);  // plane, box, sphere, capsule
  ASSERT_EQ(r.world_visuals.size(), 1u);     // the cylinder, which does not collide
  auto pose_of = [&](int g, const GeometrySpec& s) {
    for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(s.origin.p[k], m->geom_pos[3 * g + k]) << "geom " << g;
    const Quat q(m->geom_quat[4 * g], m->geom_quat[4 * g + 1], m->geom_quat[4 * g + 2], m->geom_quat[4 * g + 3]);
    EXPECT_LT(s.origin.q.angularDistance(q.normalized()), 1e-15) << "geom " << g;
  };
  for (int g = 0; g < 4; ++g) pose_of(g, r.world_collisions[size_t(g)]);
  pose_of(4, r.world_visuals[0]);
  EXPECT_EQ(r.world_collisions[0].kind, GeometrySpec::Kind::Plane);
  EXPECT_EQ(r.world_collisions[1].kind, GeometrySpec::Kind::Box);
  for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(r.world_collisions[1].size[k], 2 * m->geom_size[3 + k]);
  EXPECT_DOUBLE_EQ(r.world_collisions[2].radius, m->geom_size[6]);
  EXPECT_DOUBLE_EQ(r.world_collisions[3].radius, m->geom_size[9]);
  EXPECT_DOUBLE_EQ(r.world_collisions[3].length, 2 * m->geom_size[10]);
  EXPECT_DOUBLE_EQ(r.world_visuals[0].radius, m->geom_size[12]);
  EXPECT_DOUBLE_EQ(r.world_visuals[0].length, 2 * m->geom_size[13]);
  EXPECT_EQ(r.world_visuals[0].rgba, Vec4(1, 0, 0, 1));
  EXPECT_EQ(count(r.record, "world-geom"), 1);  // the ellipsoid
  mj_deleteModel(m);
}

struct Result {
  int rc = -1;
  std::string out;
};

Result tvsim(const std::string& args) {
  Result r;
  FILE* p = popen((std::string(TVSIM_BINARY) + " " + args + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (fgets(buf, sizeof buf, p)) r.out += buf;
  const int st = pclose(p);
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

// Run bare, the humanoid falls 1.5 m onto its floor and stays on it (free fall for the
// run's 5 s would end 121 m lower), on Bullet's stepping with contact.
TEST(MjcfWorld, BareHumanoidLandsOnItsFloor) {
  const fs::path out = fs::path(::testing::TempDir()) / "tvsim_humanoid_floor";
  fs::remove_all(out);
  const Result r = tvsim("run '" + kHumanoid + "' --quiet --no-frames --no-plots --out '" + out.string() + "'");
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto manifest = nlohmann::json::parse(tvsim::testing::read_file(out / "manifest.json"));
  EXPECT_NE(std::string(manifest["stepper"]).find("bullet"), std::string::npos) << manifest["stepper"];
  std::istringstream log(tvsim::testing::read_file(out / "log.csv"));
  std::string line;
  std::getline(log, line);
  std::vector<std::string> header;
  {
    std::stringstream hs(line);
    for (std::string x; std::getline(hs, x, ',');) header.push_back(x);
  }
  size_t z = 0, com = 0;
  for (size_t k = 0; k < header.size(); ++k) {
    if (header[k] == "torso.base.z") z = k;
    if (header[k] == "torso.com.z") com = k;
  }
  ASSERT_GT(z, 0u);
  ASSERT_GT(com, 0u);
  double zmin = 1e9, zlast = 0, comlast = 0, t = 0;
  while (std::getline(log, line)) {
    std::vector<double> v;
    std::stringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) v.push_back(std::stod(x));
    t = v[0];
    zmin = std::min(zmin, v[z]);
    zlast = v[z];
    comlast = v[com];
  }
  EXPECT_NEAR(t, 5.0, 1e-9);
  std::printf("[ humanoid on its floor ] lowest torso height %.3f m, after 5 s: torso %.3f m, centre of mass %.3f m\n",
              zmin, zlast, comlast);
  EXPECT_GT(zmin, 0.0);       // never below the floor
  EXPECT_GT(comlast, 0.02);   // lying or sitting on it
  EXPECT_LT(comlast, 1.0);    // it did fall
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

// A world made of a mesh: a slab from an STL file is the floor (MuJoCo collides meshes as
// their convex hull; so does tvsim), and a ball dropped on it comes to rest on its top.
TEST(MjcfWorld, BallRestsOnAMeshFloor) {
  const fs::path d = fs::path(::testing::TempDir()) / "tvsim_mjcf_mesh_world";
  fs::remove_all(d);
  fs::create_directories(d);
  std::ofstream(d / "slab.stl", std::ios::binary) << stl_box(2.0f, 2.0f, 0.05f);
  std::ofstream(d / "drop.xml") << "<mujoco>\n  <asset><mesh file=\"slab.stl\"/></asset>\n  <worldbody>\n"
                                   "    <geom type=\"mesh\" mesh=\"slab\" pos=\"0 0 -0.05\"/>\n"
                                   "    <body name=\"ball\" pos=\"0 0 0.5\"><freejoint/><geom type=\"sphere\" size=\"0.1\"/></body>\n"
                                   "  </worldbody>\n</mujoco>\n";
  const ModelImportResult r = import((d / "drop.xml").string(), true);
  ASSERT_EQ(r.world_collisions.size(), 1u);
  ASSERT_TRUE(r.world_collisions[0].mesh_data);
  EXPECT_EQ(r.world_collisions[0].mesh_data->vertices.size(), 8u);
  EXPECT_EQ(r.world_collisions[0].mesh_data->faces.size(), 12u);
  const fs::path out = d / "run";
  const Result run = tvsim("run '" + (d / "drop.xml").string() + "' --quiet --no-frames --no-plots --out '" + out.string() + "'");
  ASSERT_EQ(run.rc, 0) << run.out;
  const std::string log = tvsim::testing::read_file(out / "log.csv");
  std::istringstream in(log);
  std::string line, last;
  std::getline(in, line);
  std::vector<std::string> header;
  {
    std::stringstream hs(line);
    for (std::string x; std::getline(hs, x, ',');) header.push_back(x);
  }
  while (std::getline(in, line)) last = line;
  std::vector<std::string> v;
  {
    std::stringstream ls(last);
    for (std::string x; std::getline(ls, x, ',');) v.push_back(x);
  }
  double z = -1;
  for (size_t k = 0; k < header.size() && k < v.size(); ++k) if (header[k] == "ball.base.z") z = std::stod(v[k]);
  std::printf("[ mesh floor ] the ball's centre rests at z = %.4f m (slab top 0, radius 0.1 m)\n", z);
  EXPECT_NEAR(z, 0.1, 0.01);
}

// The default camera of a bare model frames it: in the humanoid's frames after it has
// fallen and landed, its body (the sample's orange-brown material, rgb 0.8 0.6 0.4) covers
// a good part of the image, not a speck. (The first frame shows it before it falls.)
TEST(MjcfWorld, BareModelCameraFramesTheModel) {
  const fs::path out = fs::path(::testing::TempDir()) / "tvsim_humanoid_frames";
  fs::remove_all(out);
  const Result r = tvsim("run '" + kHumanoid + "' --quiet --no-plots --max-steps 200 --out '" + out.string() + "'");
  ASSERT_TRUE(r.rc == 0 || r.rc == 1) << r.out;  // interrupted after 200 steps (1 s)
  std::vector<fs::path> frames;
  for (const auto& e : fs::directory_iterator(out / "frames" / "view"))
    if (e.path().extension() == ".png") frames.push_back(e.path());
  ASSERT_GE(frames.size(), 10u);
  std::sort(frames.begin(), frames.end());
  std::vector<double> share;
  for (const fs::path& f : {frames.front(), frames.back()}) {
    const PngImage img = read_png(f.string());
    EXPECT_EQ(img.channels, 3);
    long body = 0;
    for (size_t p = 0; p + 2 < img.data.size(); p += 3) {
      const int R = img.data[p], G = img.data[p + 1], B = img.data[p + 2];
      body += R > G + 12 && G > B + 12 && R > 60;  // warm, lit or in shade; floor and sky are grey-blue
    }
    share.push_back(double(body) / double(img.width * img.height));
    std::printf("[ default camera ] %s: the humanoid covers %.2f %% of the image\n", f.filename().c_str(),
                100 * share.back());
  }
  // measured: 2.3 % at t = 0 and 2.7 % at 1 s (a camera that stays where the model was:
  // 3.4 % and 0.47 %, shrinking as it falls out of view)
  EXPECT_GT(share[1], 0.01);
  EXPECT_GT(share[1], 0.5 * share[0]);
}

}  // namespace
}  // namespace tvsim
#endif
