// Shadows fitted to what the camera sees. The scene of the regression: an arm on a
// mount 1 m above the ground; while the arm rises, the ground (the receiver) used to fall
// beyond the light's box, which was fitted to the casters only, and every shadow (the
// static mount's included) vanished.
//
// The light comes from (0.35, 0.25, 1) (renderer.cc): a point at height z throws its
// shadow on the ground at (x - 0.35 z, y - 0.25 z, 0). Each ground point is compared
// with the same pixel rendered without shadows: in a shadow it is darker by the direct
// light's share (0.78 n.l of the shading), elsewhere it keeps its brightness.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "tests/unit/render_helpers.h"

namespace tvsim {
namespace {

using namespace render_test;

SceneSpec arm_scene(bool raised, bool shadows) {
  SceneSpec s;
  GeometrySpec ground;
  ground.kind = GeometrySpec::Kind::Plane;
  s.statics.push_back(ground);
  GeometrySpec mount;  // the static base: a plate under the arm's first joint
  mount.kind = GeometrySpec::Kind::Box;
  mount.size = Vec3(0.2, 0.2, 0.1);
  mount.origin.p = Vec3(0, 0, 0.95);
  s.statics.push_back(mount);
  MultibodySpec arm;
  arm.name = "arm";
  GeometrySpec link;
  link.kind = GeometrySpec::Kind::Box;
  if (raised) {  // both links straight up, 1.1 m
    link.size = Vec3(0.05, 0.05, 1.1);
    link.origin.p = Vec3(0, 0, 1.55);
  } else {       // along +x
    link.size = Vec3(1.1, 0.05, 0.05);
    link.origin.p = Vec3(0.55, 0, 1.0);
  }
  arm.base_visuals.push_back(link);
  s.bodies.push_back(arm);
  CameraSpec cam = plain_camera(320, 240, Vec3(1.2, -2.6, 1.4), Vec3(-0.3, -0.2, 0.4));
  cam.overlays.set("shadows", {shadows ? "true" : "false", {}});
  s.cameras.push_back(cam);
  return s;
}

// Brightness at the pixels of ground points, shadows on over shadows off.
std::vector<double> ratios(bool raised, const std::vector<Vec3>& points, const std::string& name) {
  LinkPose p;
  p.body = "arm";
  const Frame on = render_frame(arm_scene(raised, true), {p}, {}, fresh_dir(name + "_on"));
  const Frame off = render_frame(arm_scene(raised, false), {p}, {}, fresh_dir(name + "_off"));
  const CameraSpec cam = arm_scene(raised, true).cameras[0];  // a copy: the scene is a temporary
  std::vector<double> out;
  for (const Vec3& q : points) {
    const Eigen::Vector2d uv = project(cam, q);
    EXPECT_TRUE(uv.x() > 2 && uv.y() > 2 && uv.x() < cam.width - 3 && uv.y() < cam.height - 3) << q.transpose();
    // Mean over 3x3 pixels (the checker's edges are away from these points).
    double a = 0, b = 0;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; dx++) {
        a += px(on.rgb, int(uv.x()) + dx, int(uv.y()) + dy)[0];
        b += px(off.rgb, int(uv.x()) + dx, int(uv.y()) + dy)[0];
      }
    out.push_back(a / std::max(b, 1.0));
  }
  return out;
}

Vec3 shadow_of(const Vec3& p) { return Vec3(p.x() - 0.35 * p.z(), p.y() - 0.25 * p.z(), 0.0); }

TEST(RenderShadow, ShadowsOfTheMountAndTheArmStayWhileTheArmRises) {
  for (bool raised : {false, true}) {
    const Vec3 mount = shadow_of(Vec3(0, 0, 0.95));
    const Vec3 arm = raised ? shadow_of(Vec3(0, 0, 1.6)) : shadow_of(Vec3(0.6, 0, 1.0));
    const Vec3 lit(0.45, -0.65, 0.0);  // clear of every shadow
    const auto r = ratios(raised, {mount, arm, lit}, raised ? "raised" : "level");
    const char* what = raised ? "arm raised" : "arm level";
    EXPECT_LT(r[0], 0.7) << what << ": the mount's shadow";
    EXPECT_LT(r[1], 0.7) << what << ": the arm's shadow";
    EXPECT_GT(r[2], 0.95) << what << ": lit ground";
  }
}

// The sloshing craft's inside view (scenes/spacecraft_slosh.xml) 110 m from the origin,
// where its burn takes it: two tanks with their liquid cut by the free surface, slosh
// masses inside, lit with shadows. Rendering is invariant under translation: the frame
// of the same view moved by 110 m must be the frame at the origin (it showed blotchy acne
// on the liquid surfaces and the masses: the shaders' world coordinates lost the
// millimetres the shadow test and the cut test need).
SceneSpec tanks_scene(const Vec3& at) {
  SceneSpec s;
  MultibodySpec craft;
  craft.name = "sc";
  s.bodies.push_back(craft);
  CameraSpec cam = plain_camera(320, 240, at + Vec3(1.3, -1.5, 0.9), at);
  cam.overlays.set("shadows", {"true", {}});
  s.cameras.push_back(cam);
  return s;
}

Drawables tanks(const Vec3& at) {
  Drawables d;
  Drawables::Container sphere;
  sphere.name = "sc.t1";
  sphere.pose.p = at + Vec3(0, 0.45, 0);
  sphere.radius = 0.2;
  sphere.fill = 0.5;
  sphere.up = Vec3(-1, 0.2, 0.1).normalized();
  d.containers.push_back(sphere);
  Drawables::Container cyl;
  cyl.name = "sc.t2";
  cyl.shape = Drawables::Container::Shape::Cylinder;
  cyl.pose.p = at + Vec3(0, -0.45, 0);
  cyl.pose.q = Quat(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY()));
  cyl.radius = 0.15;
  cyl.length = 0.45;
  cyl.fill = 0.4;
  cyl.up = Vec3(-1, 0, 0.05).normalized();
  d.containers.push_back(cyl);
  Drawables::Container c;
  c.name = "sc.c";
  c.pose.p = at;
  c.radius = 0.12;
  c.fill = 0.55;
  c.up = Vec3(-0.9, 0.3, 0.2).normalized();
  d.containers.push_back(c);
  for (const Vec3& m : {Vec3(-0.05, 0.45, 0), Vec3(0.02, -0.45, 0.0)}) {
    Drawables::Mass bob;
    bob.name = "sc.bob";
    bob.position = at + m;
    bob.anchor = at + m;
    bob.mass = 3;
    bob.radius = 0.09;
    d.masses.push_back(bob);
  }
  Drawables::Body b;
  b.name = "sc";
  b.com = at;
  d.bodies.push_back(b);
  return d;
}

TEST(RenderShadow, TheSloshingTanksLookTheSame110MetresFromTheOrigin) {
  const Vec3 far(110.33123417186245, 28.426705782388964, 28.469011432443864);
  LinkPose home, moved;
  home.body = moved.body = "sc";
  moved.world_T_link.p = far;
  const Frame a = render_frame(tanks_scene(Vec3::Zero()), {home}, tanks(Vec3::Zero()), fresh_dir("tanks_home"));
  const Frame b = render_frame(tanks_scene(far), {moved}, tanks(far), fresh_dir("tanks_far"));
  ASSERT_EQ(a.rgb.data.size(), b.rgb.data.size());
  long lit = 0, differ = 0;
  for (int y = 0; y < a.rgb.height; ++y)
    for (int x = 0; x < a.rgb.width; ++x) {
      const auto *p = px(a.rgb, x, y), *q = px(b.rgb, x, y);
      lit += p[0] + p[1] + p[2] > 30;
      int worst = 0;
      for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(int(p[k]) - int(q[k])));
      differ += worst > 24;
    }
  EXPECT_GT(lit, 4000) << "the tanks are in view";
  // Edges may move by a sample where a position rounds differently: a few pixels at most.
  EXPECT_LT(differ, 40) << differ << " pixels differ by more than 24 levels (of " << lit << " lit)";
}

// Side views were dark: the sun comes from above, so a face turned to a camera level with
// it got only the ambient and the eye's fill (42 % of its colour, the pouring arm's blue
// link nearly black). The side light lights it: the face a level camera sees straight on
// shows at least half its colour, from each of four sides; the top face stays the brightest.
TEST(RenderLight, AFaceTurnedToALevelCameraIsLit) {
  for (const Vec3& dir : {Vec3(0, -1, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(-1, 0, 0)}) {
    SceneSpec s;
    GeometrySpec box;
    box.kind = GeometrySpec::Kind::Box;
    box.size = Vec3(0.4, 0.4, 0.4);
    box.origin.p = Vec3(0, 0, 1);
    box.rgba = Vec4(0.3, 0.5, 0.9, 1);
    box.rgba_set = true;
    s.statics.push_back(box);
    s.cameras.push_back(plain_camera(160, 120, Vec3(0, 0, 1) + 2.0 * dir, Vec3(0, 0, 1)));
    const Frame f = render_frame(s, {}, {}, fresh_dir("side_light"));
    // The face's middle: the image centre (the camera looks at the box's centre, level).
    double blue = 0;
    for (int dy = -3; dy <= 3; ++dy)
      for (int dx = -3; dx <= 3; ++dx) blue += px(f.rgb, 80 + dx, 60 + dy)[2];
    blue /= 49.0;
    EXPECT_GT(blue / (0.9 * 255), 0.52) << "face towards " << dir.transpose() << ": " << blue;
    EXPECT_LT(blue / (0.9 * 255), 1.0) << "face towards " << dir.transpose();
  }
}

}  // namespace
}  // namespace tvsim
