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

}  // namespace
}  // namespace tvsim
