// Cameras that keep their subject: follow a body's centre of mass at a set offset, keep it
// framed at a fraction of the image, and say so (a warning and a count in the summary)
// when the subject is out of view or only a few pixels across.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "engine/scene/load.h"
#include "tests/unit/render_helpers.h"

namespace tvsim {
namespace {

using namespace render_test;

GeometrySpec sphere(double r) {
  GeometrySpec g;
  g.kind = GeometrySpec::Kind::Sphere;
  g.radius = r;
  g.rgba = Vec4(1, 1, 1, 1);
  return g;
}

SceneSpec craft_scene(const CameraSpec& cam) {
  SceneSpec s;
  MultibodySpec b;
  b.name = "craft";
  b.fixed_base = false;
  b.base_visuals.push_back(sphere(0.5));
  s.bodies.push_back(b);
  s.cameras.push_back(cam);
  return s;
}

struct Blob { double cx = 0, cy = 0; long area = 0; };
Blob blob(const PngImage& img) {
  Blob b;
  double sx = 0, sy = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const std::uint8_t* p = px(img, x, y);
      if (std::max({p[0], p[1], p[2]}) > 15) { sx += x + 0.5; sy += y + 0.5; ++b.area; }
    }
  if (b.area) { b.cx = sx / double(b.area); b.cy = sy / double(b.area); }
  return b;
}

std::vector<LinkPose> at(const Vec3& p) {
  LinkPose lp;
  lp.body = "craft";
  lp.world_T_link.p = p;
  return {lp};
}

Drawables com_at(const Vec3& c) {
  Drawables d;
  d.bodies.push_back({"craft", c});
  return d;
}

TEST(RenderCamera, FollowTracksTheCentreOfMassAtItsOffset) {
  CameraSpec cam = plain_camera(200, 150, Vec3(-6, 0, 0), Vec3::Zero());
  cam.mode = CameraSpec::Mode::Follow;
  cam.body = "craft";
  cam.track = CameraSpec::Track::Com;
  // The craft 340 m away (where the default scene's fixed eye lost it), its centre of
  // mass 0.4 m off its base origin: the camera looks at the centre of mass from the
  // offset, so the sphere (centred on the base origin) is where the pinhole puts it.
  const Vec3 base(300, -150, 60), com = base + Vec3(0, 0.4, 0);
  const Frame f = render_frame(craft_scene(cam), at(base), com_at(com), fresh_dir("follow_com"));
  const Blob b = blob(f.rgb);
  const Eigen::Vector2d expect = project(com + cam.eye, com, cam.up, cam.fovy, cam.width, cam.height, base);
  EXPECT_NEAR(b.cx, expect.x(), 1.0);
  EXPECT_NEAR(b.cy, expect.y(), 1.0);
  EXPECT_GT(std::abs(expect.x() - cam.width / 2.0), 5.0);  // the offset matters
  EXPECT_EQ(f.summary["cameras"]["cam"]["subject_out_of_view"], 0);
  EXPECT_EQ(f.summary["cameras"]["cam"]["subject_too_small"], 0);
  // Without a centre of mass from the world it tracks the base origin, and says so.
  const Frame g = render_frame(craft_scene(cam), at(base), Drawables{}, fresh_dir("follow_nocom"));
  EXPECT_NEAR(blob(g.rgb).cx, cam.width / 2.0, 1.0);
  ASSERT_FALSE(g.summary["warnings"].empty());
  EXPECT_NE(g.summary["warnings"][0].get<std::string>().find("centre of mass"), std::string::npos);
}

// fit: the subject's bounding sphere at a fraction of the image height, by distance
// (follow) or by zoom (look_at); the silhouette radius is f tan(asin(r / d)).
TEST(RenderCamera, FitKeepsTheSubjectAtItsFractionOfTheImage) {
  for (auto mode : {CameraSpec::Mode::Follow, CameraSpec::Mode::LookAt}) {
    CameraSpec cam = plain_camera(200, 200, Vec3(-40, -30, 10), Vec3::Zero());
    cam.mode = mode;
    cam.body = "craft";
    cam.fit = 0.5;
    const Vec3 base(5, 2, 1);
    const Frame f = render_frame(craft_scene(cam), at(base), com_at(base), fresh_dir("fit"));
    const Blob b = blob(f.rgb);
    EXPECT_NEAR(b.cx, 100.0, 1.0);
    EXPECT_NEAR(b.cy, 100.0, 1.0);
    // d = r / (fit tan(fovy/2)) from the subject (follow), or the zoomed field of view
    // tan(fovy'/2) = r / (fit d) (look_at): either way the disc's radius is
    // (h/2) fit / cos(asin(r/d)) ~ (h/2) fit to first order; exactly:
    double rp = 0;
    const double r = 0.5;
    if (mode == CameraSpec::Mode::Follow) {
      const double d = r / (0.5 * std::tan(cam.fovy / 2));
      rp = 100.0 / std::tan(cam.fovy / 2) * std::tan(std::asin(r / d));
    } else {
      const double d = (cam.eye - base).norm(), half = std::atan(r / (0.5 * d));
      rp = 100.0 / std::tan(half) * std::tan(std::asin(r / d));
    }
    EXPECT_NEAR(std::sqrt(double(b.area) / M_PI), rp, 1.5) << (mode == CameraSpec::Mode::Follow ? "follow" : "look_at");
  }
}

TEST(RenderCamera, SubjectOutOfViewOrTooSmallIsCountedAndWarned) {
  // A fixed eye looking at a body that drifted off: counted, with a warning naming it,
  // even though the frame shows other things (here: a static ground plate).
  CameraSpec cam = plain_camera(160, 120, Vec3(3, -3, 2), Vec3::Zero());
  SceneSpec s = craft_scene(cam);
  GeometrySpec plate;
  plate.kind = GeometrySpec::Kind::Box;
  plate.size = Vec3(2, 2, 0.05);
  s.statics.push_back(plate);
  {
    const Frame f = render_frame(s, at(Vec3(0, 30, 0)), com_at(Vec3(0, 30, 0)), fresh_dir("out_of_view"));
    EXPECT_EQ(f.summary["cameras"]["cam"]["blank_frames"], 0);
    EXPECT_EQ(f.summary["cameras"]["cam"]["empty_frames"], 0);
    EXPECT_EQ(f.summary["cameras"]["cam"]["subject_out_of_view"], 1);
    bool named = false;
    for (const auto& w : f.summary["warnings"]) named = named || w.get<std::string>().find("out of view") != std::string::npos;
    EXPECT_TRUE(named) << f.summary["warnings"].dump();
  }
  {
    // look_at from a fixed eye, the body 340 m away: a speck of about 0.5 px.
    CameraSpec look = cam;
    look.mode = CameraSpec::Mode::LookAt;
    look.body = "craft";
    SceneSpec t = s;
    t.cameras[0] = look;
    const Frame f = render_frame(t, at(Vec3(200, -250, 100)), com_at(Vec3(200, -250, 100)), fresh_dir("too_small"));
    EXPECT_EQ(f.summary["cameras"]["cam"]["subject_too_small"], 1);
    EXPECT_EQ(f.summary["cameras"]["cam"]["subject_out_of_view"], 0);
    bool named = false;
    for (const auto& w : f.summary["warnings"]) named = named || w.get<std::string>().find("px across") != std::string::npos;
    EXPECT_TRUE(named) << f.summary["warnings"].dump();
  }
}

std::string camera_scene(const std::string& camera) {
  return "<tvsim><physics dt=\"0.01\" duration=\"1\"/>\n"
         "<multibody name=\"sc\" base=\"floating\"><base><inertial mass=\"1\" diag=\"1 1 1\"/></base></multibody>\n" +
         camera + "\n</tvsim>\n";
}

TEST(RenderCamera, SceneReaderTakesTrackAndFitAndRejectsThemOnAFixedCamera) {
  const SceneSpec s = parse_scene_string(
      camera_scene("<camera name=\"c\" mode=\"follow\" body=\"sc\" track=\"com\" fit=\"0.6\"/>"), "cam.xml");
  ASSERT_EQ(s.cameras.size(), 1u);
  EXPECT_EQ(s.cameras[0].track, CameraSpec::Track::Com);
  EXPECT_DOUBLE_EQ(s.cameras[0].fit, 0.6);
  const SceneSpec d = parse_scene_string(camera_scene("<camera name=\"c\" mode=\"look_at\" body=\"sc\"/>"), "cam.xml");
  EXPECT_EQ(d.cameras[0].track, CameraSpec::Track::Origin);
  EXPECT_EQ(d.cameras[0].fit, 0.0);
  auto error = [](const std::string& cam) {
    try {
      parse_scene_string(camera_scene(cam), "cam.xml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("<camera name=\"c\" mode=\"follow\" body=\"sc\" fit=\"1.5\"/>").find("cam.xml:3: error: <camera>: attribute 'fit'"),
            std::string::npos);
  EXPECT_NE(error("<camera name=\"c\" mode=\"follow\" body=\"sc\" track=\"middle\"/>").find("attribute 'track'"),
            std::string::npos);
  EXPECT_NE(error("<camera name=\"c\" track=\"com\"/>").find("a fixed camera tracks nothing"), std::string::npos);
}

}  // namespace
}  // namespace tvsim
