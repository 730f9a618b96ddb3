// Offscreen frames: the camera model, lighting, background, blank-frame detection,
// depth and segmentation images, frame files written whole.
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "engine/render/png_io.h"
#include "engine/render/recorder.h"
#include "engine/render/renderer.h"

namespace tvsim {
namespace {

namespace fs = std::filesystem;

std::string fresh_dir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("tvsim_render_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

// A scene with one free body "ball" made of the given visual, one fixed camera.
SceneSpec one_body_scene(const GeometrySpec& g, const CameraSpec& cam) {
  SceneSpec s;
  MultibodySpec b;
  b.name = "ball";
  b.fixed_base = false;
  b.base_visuals.push_back(g);
  s.bodies.push_back(b);
  s.cameras.push_back(cam);
  return s;
}

CameraSpec plain_camera(int w, int h) {
  CameraSpec c;
  c.name = "cam";
  c.width = w;
  c.height = h;
  c.fovy = 0.8;
  c.eye = Vec3(-5, 0, 0);
  c.target = Vec3(0, 0, 0);
  c.background = Vec4(0, 0, 0, 1);
  c.overlays.set("time", {"false", {}});    // no text on the pixels measured
  c.overlays.set("shadows", {"false", {}});
  return c;
}

std::vector<LinkPose> pose_at(const Vec3& p) {
  LinkPose lp;
  lp.body = "ball";
  lp.link = -1;
  lp.world_T_link.p = p;
  return {lp};
}

PngImage render_one(const SceneSpec& s, const std::vector<LinkPose>& poses, const std::string& dir, nlohmann::json* summary = nullptr) {
  auto rec = FrameRecorder::create(s, dir);
  EXPECT_TRUE(rec->active());
  rec->capture(0.0, poses, {});
  const nlohmann::json j = rec->finish();
  if (summary) *summary = j;
  return read_png(dir + "/frames/" + s.cameras[0].name + "/000000.png");
}

struct Blob { double cx = 0, cy = 0; long area = 0; };

// Pixels brighter than `threshold` in any channel; centroid at pixel centres (i + 0.5).
Blob blob(const PngImage& img, int threshold = 15) {
  Blob b;
  double sx = 0, sy = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const std::uint8_t* p = img.data.data() + (std::size_t(y) * std::size_t(img.width) + std::size_t(x)) * 3;
      if (std::max({p[0], p[1], p[2]}) > threshold) { sx += x + 0.5; sy += y + 0.5; ++b.area; }
    }
  if (b.area) { b.cx = sx / double(b.area); b.cy = sy / double(b.area); }
  return b;
}

GeometrySpec white_sphere(double r) {
  GeometrySpec g;
  g.kind = GeometrySpec::Kind::Sphere;
  g.radius = r;
  g.rgba = Vec4(1, 1, 1, 1);
  return g;
}

TEST(RenderFrame, SphereSilhouetteCentroidAndRadiusMatchThePinholeModel) {
  const int w = 320, h = 240;
  const CameraSpec cam = plain_camera(w, h);
  const double f = (h / 2.0) / std::tan(cam.fovy / 2);  // [px] focal length
  {
    // On the optical axis: the silhouette is a circle of radius f tan(asin(r / D)).
    const double r = 0.5, D = 5.0;
    const PngImage img = render_one(one_body_scene(white_sphere(r), cam), pose_at(Vec3::Zero()), fresh_dir("axis"));
    ASSERT_EQ(img.width, w);
    ASSERT_EQ(img.height, h);
    const Blob b = blob(img);
    EXPECT_NEAR(b.cx, w / 2.0, 1.0);
    EXPECT_NEAR(b.cy, h / 2.0, 1.0);
    // Radius from the area; the 32-segment tessellation shrinks it by at most 0.5 %.
    const double expected = f * std::tan(std::asin(r / D));
    EXPECT_NEAR(std::sqrt(double(b.area) / M_PI), expected, 1.0);
  }
  {
    // Off axis: the silhouette is an ellipse whose centre lies on the radial line, at the
    // mean of f tan(theta - alpha) and f tan(theta + alpha) (theta: angle of the sphere's
    // centre from the axis, alpha = asin(r / distance)).
    const double r = 0.3;
    const Vec3 p(0, -0.6, 0.4);  // camera right is world -y, camera up is world z
    const Vec3 rel = p - cam.eye;
    const double xc = -rel.y(), yc = rel.z(), zc = rel.x();
    const double theta = std::atan2(std::hypot(xc, yc), zc), alpha = std::asin(r / rel.norm());
    const double rc = f * (std::tan(theta + alpha) + std::tan(theta - alpha)) / 2;
    const double u = w / 2.0 + rc * xc / std::hypot(xc, yc), v = h / 2.0 - rc * yc / std::hypot(xc, yc);
    const PngImage img = render_one(one_body_scene(white_sphere(r), cam), pose_at(p), fresh_dir("offaxis"));
    const Blob b = blob(img);
    EXPECT_NEAR(b.cx, u, 1.0);
    EXPECT_NEAR(b.cy, v, 1.0);
    EXPECT_GT(std::abs(u - w / 2.0), 30.0);  // far enough off axis to matter
  }
}

const std::uint8_t* pixel(const PngImage& img, double u, double v) {
  const int x = int(u), y = int(v);
  return img.data.data() + (std::size_t(y) * std::size_t(img.width) + std::size_t(x)) * 3;
}

// Pixel of a world point for the camera (the pinhole model of renderer.h).
Eigen::Vector2d project(const CameraSpec& c, const Vec3& p) {
  const Eigen::Matrix4f V = look_at(c.eye, c.target, c.up);
  const Eigen::Vector4f q = V * p.cast<float>().homogeneous();
  const double f = (c.height / 2.0) / std::tan(c.fovy / 2);
  return {c.width / 2.0 + f * q.x() / -q.z(), c.height / 2.0 - f * q.y() / -q.z()};
}

TEST(RenderFrame, LitFaceIsBrighterThanFaceTurnedAwayAndBackgroundKeepsItsColour) {
  CameraSpec cam = plain_camera(320, 240);
  cam.eye = Vec3(-3, -1, 2.5);  // sees the top (+z, towards the light) and the -x face (away)
  cam.background = Vec4(0.2, 0.4, 0.6, 1);
  GeometrySpec g;
  g.kind = GeometrySpec::Kind::Box;
  g.size = Vec3(1, 1, 1);
  g.rgba = Vec4(0.8, 0.8, 0.8, 1);
  const PngImage img = render_one(one_body_scene(g, cam), pose_at(Vec3::Zero()), fresh_dir("light"));
  const auto top = project(cam, Vec3(0, 0, 0.5)), side = project(cam, Vec3(-0.5, 0, 0));
  const std::uint8_t* a = pixel(img, top.x(), top.y());
  const std::uint8_t* b = pixel(img, side.x(), side.y());
  // The light comes from (0.35, 0.25, 1): the top face gets n.l = 0.91 (saturates at the
  // colour, 204), the -x face n.l < 0: ambient 0.22 plus the eye fill 0.2 n.v = 0.15 of
  // the colour (75); the shading model says 2.7x, asked here: 2x.
  EXPECT_GT(int(a[0]), 2 * int(b[0])) << "top " << int(a[0]) << " side " << int(b[0]);
  EXPECT_GT(int(b[0]), 0);
  const std::uint8_t* corner = pixel(img, 1, 1);
  EXPECT_NEAR(corner[0], 0.2 * 255, 1.0);
  EXPECT_NEAR(corner[1], 0.4 * 255, 1.0);
  EXPECT_NEAR(corner[2], 0.6 * 255, 1.0);
}

TEST(RenderFrame, FrameWithObjectInViewIsNeverAllOneColourAndBlankFramesAreReported) {
  CameraSpec cam = plain_camera(160, 120);
  nlohmann::json j;
  const PngImage img = render_one(one_body_scene(white_sphere(0.5), cam), pose_at(Vec3::Zero()), fresh_dir("notblank"), &j);
  EXPECT_GT(blob(img).area, 100);
  EXPECT_EQ(j["cameras"]["cam"]["blank_frames"], 0);
  EXPECT_EQ(j["cameras"]["cam"]["empty_frames"], 0);
  EXPECT_TRUE(j["warnings"].empty());
  // The camera looking away from the object: the frame is all background, and it says so.
  cam.target = Vec3(-10, 0, 0);
  render_one(one_body_scene(white_sphere(0.5), cam), pose_at(Vec3::Zero()), fresh_dir("away"), &j);
  EXPECT_EQ(j["cameras"]["cam"]["empty_frames"], 1);
  ASSERT_FALSE(j["warnings"].empty());
  EXPECT_NE(j["warnings"][0].get<std::string>().find("shows nothing"), std::string::npos);
}

TEST(RenderFrame, DepthImageGivesDistanceAndSegmentationGivesTheBodysColour) {
  CameraSpec cam = plain_camera(160, 120);
  cam.depth = true;
  cam.segmentation = true;
  const std::string dir = fresh_dir("depth");
  render_one(one_body_scene(white_sphere(0.5), cam), pose_at(Vec3::Zero()), dir);
  const PngImage d = read_png(dir + "/frames/cam/depth_000000.png");
  ASSERT_EQ(d.bit_depth, 16);
  ASSERT_EQ(d.channels, 1);
  const auto at = [&](int x, int y) {
    std::uint16_t v;
    std::memcpy(&v, d.data.data() + (std::size_t(y) * std::size_t(d.width) + std::size_t(x)) * 2, 2);
    return v;
  };
  // The sphere's front point is 4.5 m from the eye along the axis; the flat facets of the
  // tessellation sit up to r (1 - cos(pi/32)) = 2.4 mm behind it; 1 mm quantisation.
  EXPECT_NEAR(at(80, 60), 4500, 5);
  EXPECT_EQ(at(0, 0), 0);  // nothing there
  const PngImage s = read_png(dir + "/frames/cam/seg_000000.png");
  unsigned char c[3];
  segmentation_color(0, c);
  const std::uint8_t* p = s.data.data() + (60 * std::size_t(s.width) + 80) * 3;
  EXPECT_EQ(p[0], c[0]);
  EXPECT_EQ(p[1], c[1]);
  EXPECT_EQ(p[2], c[2]);
  EXPECT_EQ(s.data[0] + s.data[1] + s.data[2], 0);
}

TEST(RenderFrame, FramesAtThePeriodWrittenWholeWithOverlays) {
  CameraSpec cam = plain_camera(160, 120);
  cam.period = 0.1;
  cam.overlays.set("time", {"true", {}});
  cam.overlays.set("trail.p.link", {"ball", {}});
  cam.overlays.set("arrow.v.channels", {"v.x v.y v.z", {}});
  cam.overlays.set("arrow.v.at", {"ball", {}});
  cam.overlays.set("axes", {"ball", {}});
  const std::string dir = fresh_dir("period");
  auto rec = FrameRecorder::create(one_body_scene(white_sphere(0.3), cam), dir);
  const ChannelLookup lookup = [](const std::string& n, double& v) {
    if (n == "v.x" || n == "v.y" || n == "v.z") { v = n == "v.z" ? 1.0 : 0.0; return true; }
    return false;
  };
  int frames = 0;
  for (int i = 0; i <= 50; ++i) {  // 0.5 s in steps of 0.01 s: frames at 0, 0.1, ..., 0.5
    const double t = 0.01 * i;
    if (std::lround(t / 1e-3) < rec->next_frame_step()) continue;  // the scene's dt: 1 ms
    rec->capture(t, pose_at(Vec3(0, 0.2 * t, 0)), lookup);
    ++frames;
  }
  const nlohmann::json j = rec->finish();
  EXPECT_EQ(frames, 6);
  EXPECT_EQ(j["cameras"]["cam"]["frames"], 6);
  for (const auto& e : fs::directory_iterator(dir + "/frames/cam")) {
    EXPECT_EQ(e.path().extension(), ".png") << e.path();  // no temporary file left
    const PngImage img = read_png(e.path().string());    // every file decodes whole
    EXPECT_EQ(img.width, 160);
  }
  EXPECT_TRUE(fs::exists(dir + "/frames/cam/000005.png"));
  // A channel that is not logged is an error naming it.
  CameraSpec bad = cam;
  bad.overlays.set("arrow.v.channels", {"nope.x v.y v.z", {"s.xml", 9}});
  auto rec2 = FrameRecorder::create(one_body_scene(white_sphere(0.3), bad), fresh_dir("badchan"));
  try {
    rec2->capture(0.0, pose_at(Vec3::Zero()), lookup);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nope.x"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("s.xml:9:"), std::string::npos) << e.what();
  }
}

TEST(RenderFrame, UnknownOverlayKeyIsAnErrorAtItsLine) {
  CameraSpec cam = plain_camera(160, 120);
  cam.overlays.set("shaddows", {"true", {"s.xml", 4}});
  try {
    FrameRecorder::create(one_body_scene(white_sphere(0.3), cam), fresh_dir("typo"));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("shaddows"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tvsim

namespace tvsim {
namespace {

// A red sphere inside a green box: with an opaque box the centre pixel is the box's green;
// with a translucent box (alpha 0.4) the sphere behind it shows, so the centre pixel
// carries red, and it is no longer the opaque box's colour.
TEST(RenderFrame, TranslucentShellShowsWhatIsInside) {
  auto frame = [](double box_alpha, const std::string& dir) {
    GeometrySpec box;
    box.kind = GeometrySpec::Kind::Box;
    box.size = Vec3(1.2, 1.2, 1.2);
    box.rgba = Vec4(0.1, 0.8, 0.1, box_alpha);
    box.rgba_set = true;
    GeometrySpec ball;
    ball.kind = GeometrySpec::Kind::Sphere;
    ball.radius = 0.4;
    ball.rgba = Vec4(0.9, 0.05, 0.05, 1.0);
    ball.rgba_set = true;
    SceneSpec s = one_body_scene(box, plain_camera(96, 72));
    s.bodies[0].base_visuals.push_back(ball);
    return render_one(s, pose_at(Vec3::Zero()), dir);
  };
  const PngImage opaque = frame(1.0, fresh_dir("shell_opaque"));
  const PngImage clear = frame(0.4, fresh_dir("shell_clear"));
  auto centre = [](const PngImage& img) {
    return img.data.data() + (std::size_t(img.height / 2) * std::size_t(img.width) + std::size_t(img.width / 2)) * 3;
  };
  const std::uint8_t* o = centre(opaque);
  const std::uint8_t* c = centre(clear);
  EXPECT_GT(int(o[1]), 3 * int(o[0])) << "opaque box: green dominates";
  EXPECT_GT(int(c[0]), int(o[0]) + 40) << "translucent box: the red sphere shows through";
}

}  // namespace
}  // namespace tvsim
