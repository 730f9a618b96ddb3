// Frames show what the physics holds (engine/core/world.h, Drawables): particles, the
// liquid in tanks and cups at the level their fill gives, slosh masses, streams, plumes;
// collision shapes that no visual covers; cut-away views; readout overlays.
#include <algorithm>
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "engine/render/volume.h"
#include "tests/unit/render_helpers.h"

namespace tvsim {
namespace {

using namespace render_test;

SceneSpec empty_scene(const CameraSpec& cam) {
  SceneSpec s;
  s.cameras.push_back(cam);
  return s;
}

TEST(RenderPhysics, ParticlesAreDrawnWhereThePhysicsPutsThem) {
  // One sample a pixel, at its centre, so that counting drawn pixels measures the area
  // (with 4x MSAA a pixel any sample of which a disc of 3 px covers is drawn, some 20 %
  // more than the disc).
  CameraSpec cam = plain_camera(320, 240, Vec3(-5, 0, 0), Vec3::Zero());
  cam.overlays.set("msaa", {"1", {}});
  Drawables d;
  Drawables::Spheres sp;
  sp.name = "arm.water";
  sp.radius = 0.05;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) sp.centers.emplace_back(0.0, -0.8 + 0.4 * i, -0.8 + 0.4 * j);
  d.spheres.push_back(sp);
  const Frame f = render_frame(empty_scene(cam), {}, d, fresh_dir("particles"));
  // Each sphere's centre pixel is drawn, and the area is 25 discs of the pinhole radius
  // f tan(asin(r / D)) (D from the eye).
  const double fpx = (cam.height / 2.0) / std::tan(cam.fovy / 2);
  double expected = 0;
  for (const auto& c : sp.centers) {
    const Eigen::Vector2d uv = project(cam, c);
    const std::uint8_t* p = px(f.rgb, int(uv.x()), int(uv.y()));
    EXPECT_TRUE(bluish(p[0], p[1], p[2])) << c.transpose();
    const double rp = fpx * std::tan(std::asin(sp.radius / (c - cam.eye).norm()));
    expected += M_PI * rp * rp;
  }
  const long area = count_if(f.rgb, [](int r, int g, int b) { return std::max({r, g, b}) > 15; });
  EXPECT_NEAR(double(area), expected, 0.15 * expected);
  // Nothing held, nothing drawn: the frame is empty.
  const Frame none = render_frame(empty_scene(cam), {}, Drawables{}, fresh_dir("particles_none"));
  EXPECT_EQ(count_if(none.rgb, [](int r, int g, int b) { return std::max({r, g, b}) > 15; }), 0);
  EXPECT_EQ(none.summary["cameras"]["cam"]["empty_frames"], 1);
}

TEST(RenderPhysics, LiquidLevelMatchesClosedForms) {
  const ContainerShape sphere{false, 0.5, 0.0};
  // Spherical cap V = pi h^2 (3R - h) / 3: a cap of height R/2 holds 5/32 of the sphere.
  EXPECT_NEAR(volume_fraction_below(sphere, Vec3(0.3, -0.2, 0.9), -0.25), 5.0 / 32.0, 1e-12);
  EXPECT_NEAR(liquid_level(sphere, Vec3::UnitZ(), 5.0 / 32.0), -0.25, 1e-9);
  EXPECT_NEAR(liquid_level(sphere, Vec3::UnitZ(), 0.5), 0.0, 1e-9);
  // Cylinder with a surface across its axis: the fill is linear in the level.
  const ContainerShape cup{true, 0.2, 1.0};
  EXPECT_NEAR(liquid_level(cup, Vec3::UnitZ(), 0.7), 0.2, 1e-9);
  EXPECT_NEAR(liquid_level(cup, -Vec3::UnitZ(), 0.7), 0.2, 1e-9);  // liquid towards +z: up . x <= s
  // Tilted by 0.3 rad with the surface clear of both ends: the volume below an oblique
  // plane is pi R^2 times the plane's height on the axis (Cavalieri), z0 = s / cos(tilt).
  const double tilt = 0.3, s = 0.1;
  const Vec3 up(std::sin(tilt), 0.0, std::cos(tilt));
  ASSERT_LT(s / std::cos(tilt) + cup.radius * std::tan(tilt), 0.5);  // clear of the top
  EXPECT_NEAR(volume_fraction_below(cup, up, s), (s / std::cos(tilt) + 0.5) / 1.0, 1e-4);
  // Lying on its side, half full: the surface through the axis; a quarter full: the
  // circular segment R^2 acos(d / R) - d sqrt(R^2 - d^2) below a cut at d under the axis.
  const Vec3 side = Vec3::UnitX();
  EXPECT_NEAR(liquid_level(cup, side, 0.5), 0.0, 1e-6);
  const double d = 0.1, R = 0.2;
  const double seg = (R * R * std::acos(d / R) - d * std::sqrt(R * R - d * d)) / (M_PI * R * R);
  EXPECT_NEAR(volume_fraction_below(cup, side, -d), seg, 1e-9);
  // Round trip at arbitrary directions.
  for (const Vec3& u : {Vec3(1, 2, 3), Vec3(-0.2, 0.1, -1), Vec3(0.7, -0.7, 0.1)})
    for (double fill : {0.05, 0.3, 0.62, 0.97})
      EXPECT_NEAR(volume_fraction_below(cup, u.normalized(), liquid_level(cup, u.normalized(), fill)), fill, 1e-6);
}

// A tank seen edge-on at the height its fill gives: liquid below the image's middle row,
// none above. A test of the frames (not the level function): the eye is put at the closed
// form's level, so a wrong level or no liquid fails.
TEST(RenderPhysics, TankLiquidIsDrawnAndItsLevelFollowsTheFill) {
  struct Case { Drawables::Container::Shape shape; double radius, length, fill, level; };
  const Case cases[] = {
      {Drawables::Container::Shape::Sphere, 0.5, 0.0, 5.0 / 32.0, -0.25 * 0.985},  // cap of R/2 (liquid at 0.985 R)
      {Drawables::Container::Shape::Sphere, 0.5, 0.0, 0.5, 0.0},
      {Drawables::Container::Shape::Cylinder, 0.3, 1.0, 0.7, 0.2 * 0.985},        // -L/2 + 0.7 L
  };
  int k = 0;
  for (const Case& c : cases) {
    CameraSpec cam = plain_camera(200, 200, Vec3(-4, 0, c.level), Vec3(0, 0, c.level));
    cam.segmentation = true;  // the liquid's own label: exact pixels, whatever the shading
    Drawables d;
    Drawables::Container t;
    t.name = "sc.t1";
    t.shape = c.shape;
    t.radius = c.radius;
    t.length = c.length;
    t.fill = c.fill;
    t.up = Vec3::UnitZ();
    d.containers.push_back(t);
    const Frame f = render_frame(empty_scene(cam), {}, d, fresh_dir("tank" + std::to_string(k++)));
    const auto liquid = f.summary["segmentation"]["sc.t1.liquid"].get<std::vector<int>>();
    const int x = cam.width / 2;
    long below = 0, above = 0;
    for (int y = 0; y < cam.height; ++y) {
      const std::uint8_t* p = px(f.seg, x, y);
      if (p[0] != liquid[0] || p[1] != liquid[1] || p[2] != liquid[2]) continue;
      if (y >= cam.height / 2 + 2) ++below;
      if (y <= cam.height / 2 - 3) ++above;
    }
    // The liquid reaches from the level down to its lowest point seen: for the sphere the
    // silhouette's tangent ray, for the cylinder the front rim of the bottom.
    const double fpx = (cam.height / 2.0) / std::tan(cam.fovy / 2);
    double bottom_px = 0;
    if (c.shape == Drawables::Container::Shape::Sphere) {
      const double r = 0.985 * c.radius, dist = cam.eye.norm(), below_axis = std::atan2(c.level, 4.0);
      bottom_px = fpx * std::tan(below_axis + std::asin(r / dist));
    } else {
      bottom_px = project(cam, Vec3(-0.985 * c.radius, 0, -0.985 * c.length / 2)).y() - cam.height / 2.0;
    }
    EXPECT_NEAR(double(below), bottom_px - 2.0, 3.0) << "fill " << c.fill;
    EXPECT_EQ(above, 0) << "fill " << c.fill;
  }
  // From above, half full: the free surface is what the eye meets (liquid-coloured).
  CameraSpec top = plain_camera(120, 120, Vec3(-1.5, 0.3, 2.5), Vec3::Zero());
  Drawables d;
  Drawables::Container t;
  t.name = "sc.t1";
  t.radius = 0.5;
  t.fill = 0.5;
  d.containers.push_back(t);
  const Frame f = render_frame(empty_scene(top), {}, d, fresh_dir("tank_top"));
  const std::uint8_t* p = px(f.rgb, 60, 60);
  EXPECT_TRUE(bluish(p[0], p[1], p[2])) << int(p[0]) << " " << int(p[1]) << " " << int(p[2]);
  // Empty: only the translucent shell, no liquid.
  d.containers[0].fill = 0.0;
  const Frame e = render_frame(empty_scene(top), {}, d, fresh_dir("tank_empty"));
  EXPECT_EQ(count_if(e.rgb, bluish), 0);
  EXPECT_GT(count_if(e.rgb, [](int r, int g, int b) { return std::max({r, g, b}) > 15; }), 500);
}

TEST(RenderPhysics, SloshMassIsDrawnAtItsPositionAndPlumesScaleWithThrottle) {
  const CameraSpec cam = plain_camera(240, 180, Vec3(-5, 0, 0), Vec3::Zero());
  {
    Drawables d;
    Drawables::Mass m;
    m.name = "sc.t1.p";
    m.position = Vec3(0, 0.6, 0.3);
    m.anchor = Vec3(0, 0.6, 0.5);
    m.mass = 4.0;
    m.radius = 0.1;
    d.masses.push_back(m);
    const Frame f = render_frame(empty_scene(cam), {}, d, fresh_dir("bob"));
    const Eigen::Vector2d uv = project(cam, m.position);
    const std::uint8_t* p = px(f.rgb, int(uv.x()), int(uv.y()));
    EXPECT_TRUE(orange(p[0], p[1], p[2])) << int(p[0]) << " " << int(p[1]) << " " << int(p[2]);
    const double fpx = (cam.height / 2.0) / std::tan(cam.fovy / 2), rp = fpx * 0.1 / 5.0;
    EXPECT_NEAR(double(count_if(f.rgb, orange)), M_PI * rp * rp, 0.25 * M_PI * rp * rp);
  }
  // A plume along +y from the origin: its length is plume_scale sqrt(F) u (0.15 m/sqrt(N)
  // by default): the farthest plume pixel is the projection of that point.
  auto plume_reach = [&](double throttle, const std::string& name) {
    Drawables d;
    d.plumes.push_back({"sc.main", Vec3::Zero(), Vec3::UnitY(), throttle, 16.0});
    const Frame f = render_frame(empty_scene(cam), {}, d, fresh_dir(name));
    double reach = 0;  // screen distance from the nozzle's pixel
    const Eigen::Vector2d o = project(cam, Vec3::Zero());
    for (int y = 0; y < f.rgb.height; ++y)
      for (int x = 0; x < f.rgb.width; ++x) {
        const std::uint8_t* p = px(f.rgb, x, y);
        if (p[0] > 60) reach = std::max(reach, (Eigen::Vector2d(x + 0.5, y + 0.5) - o).norm());
      }
    return reach;
  };
  const double full = plume_reach(1.0, "plume_full"), half = plume_reach(0.5, "plume_half");
  // The far end is a disc of a quarter of the length in radius, seen edge-on.
  const Eigen::Vector2d o = project(cam, Vec3::Zero());
  EXPECT_NEAR(full, (project(cam, Vec3(0, 0.6, 0.15)) - o).norm(), 3.0);
  EXPECT_NEAR(half, (project(cam, Vec3(0, 0.3, 0.075)) - o).norm(), 3.0);
  EXPECT_EQ(plume_reach(0.0, "plume_off"), 0.0);
}

TEST(RenderPhysics, StreamWidthFollowsItsRadius) {
  const CameraSpec cam = plain_camera(200, 200, Vec3(-3, 0, 0), Vec3::Zero());
  auto width = [&](double r, const std::string& name) {
    Drawables d;
    Drawables::Stream s;
    s.name = "arm.pour";
    for (int i = 0; i <= 10; ++i) {
      s.points.emplace_back(0, 0, 0.5 - 0.1 * i);
      s.radii.push_back(r);
    }
    d.streams.push_back(s);
    const Frame f = render_frame(empty_scene(cam), {}, d, fresh_dir(name));
    int n = 0;
    for (int x = 0; x < f.rgb.width; ++x) {
      const std::uint8_t* p = px(f.rgb, x, 100);
      if (bluish(p[0], p[1], p[2])) ++n;
    }
    return n;
  };
  const double fpx = 100.0 / std::tan(0.4);
  EXPECT_NEAR(width(0.05, "stream5"), 2 * fpx * 0.05 / 3.0, 2.0);
  EXPECT_NEAR(width(0.1, "stream10"), 2 * fpx * 0.1 / 3.0, 2.0);
}

SceneSpec box_body_scene(const CameraSpec& cam, bool visual) {
  SceneSpec s;
  MultibodySpec b;
  b.name = "cup";
  GeometrySpec g;
  g.kind = GeometrySpec::Kind::Box;
  g.size = Vec3(0.6, 0.6, 0.6);
  b.base_collisions.push_back(g);
  if (visual) {
    g.rgba = Vec4(0.9, 0.2, 0.2, 1);
    g.rgba_set = true;
    b.base_visuals.push_back(g);
  }
  s.bodies.push_back(b);
  s.cameras.push_back(cam);
  return s;
}

std::vector<LinkPose> origin_pose(const std::string& body) {
  LinkPose p;
  p.body = body;
  return {p};
}

TEST(RenderPhysics, CollisionShapesWithoutAVisualAreDrawn) {
  CameraSpec cam = plain_camera(160, 120, Vec3(-3, -1, 1), Vec3::Zero());
  auto lit = [](const Frame& f) { return count_if(f.rgb, [](int r, int g, int b) { return std::max({r, g, b}) > 15; }); };
  // Edges: unlit light lines (0.75 0.8 0.9); a muted shape is a dim translucent grey.
  auto edges = [](const Frame& f) { return count_if(f.rgb, [](int r, int, int b) { return b > 180 && b > r; }); };
  const Frame muted = render_frame(box_body_scene(cam, false), origin_pose("cup"), {}, fresh_dir("col_muted"));
  // The box's silhouette: 0.6 m at ~3.3 m, about 26 x 26 px.
  EXPECT_GT(lit(muted), 400);
  EXPECT_EQ(edges(muted), 0);
  cam.overlays.set("collisions", {"wire", {}});
  const Frame wire = render_frame(box_body_scene(cam, false), origin_pose("cup"), {}, fresh_dir("col_wire"));
  EXPECT_GT(edges(wire), 50);
  cam.overlays.set("collisions", {"hidden", {}});
  EXPECT_EQ(lit(render_frame(box_body_scene(cam, false), origin_pose("cup"), {}, fresh_dir("col_hidden"))), 0);
  // A collision shape that a visual covers is drawn once, in the visual's colour.
  cam.overlays.set("collisions", {"muted", {}});
  const Frame f = render_frame(box_body_scene(cam, true), origin_pose("cup"), {}, fresh_dir("col_covered"));
  const std::uint8_t* p = px(f.rgb, 80, 60);
  EXPECT_GT(int(p[0]), 2 * int(p[1]));
  // A typo in the style is an error.
  cam.overlays.set("collisions", {"ghost", {"s.xml", 3}});
  EXPECT_THROW(FrameRecorder::create(box_body_scene(cam, false), fresh_dir("col_bad")), InputError);
}

// A cut-away view: the body's visuals hidden, what the physics holds inside stays.
TEST(RenderPhysics, HiddenBodyShowsTheTankInside) {
  CameraSpec cam = plain_camera(160, 120, Vec3(-3, -1, 1), Vec3::Zero());
  Drawables d;
  Drawables::Container t;
  t.name = "cup.t";
  t.radius = 0.25;
  t.fill = 0.6;
  d.containers.push_back(t);
  cam.segmentation = true;
  auto liquid = [](const Frame& f) {
    return count_colour(f.seg, f.summary["segmentation"]["cup.t.liquid"].get<std::vector<int>>());
  };
  const Frame closed = render_frame(box_body_scene(cam, true), origin_pose("cup"), d, fresh_dir("hide_off"));
  EXPECT_EQ(liquid(closed), 0);  // the opaque box hides the tank
  cam.overlays.set("hide", {"cup", {}});
  const Frame open = render_frame(box_body_scene(cam, true), origin_pose("cup"), d, fresh_dir("hide_on"));
  EXPECT_GT(liquid(open), 150);
  cam.overlays.set("hide", {"nobody", {"s.xml", 7}});
  EXPECT_THROW(FrameRecorder::create(box_body_scene(cam, true), fresh_dir("hide_bad")), InputError);
}

TEST(RenderPhysics, ReadoutOverlaysShowParticlesPayloadAndFuel) {
  CameraSpec cam = plain_camera(320, 240, Vec3(-3, -1, 1), Vec3::Zero());
  SceneSpec s = box_body_scene(cam, true);
  ElementSpec tank;
  tank.kind = "tank";
  tank.name = "t1";
  tank.body = "cup";
  ElementSpec parts;
  parts.kind = "particles";
  parts.name = "water";
  parts.body = "cup";
  s.elements = {tank, parts};
  std::vector<std::string> asked;
  const ChannelLookup lookup = [&](const std::string& n, double& v) {
    asked.push_back(n);
    v = 12.5;
    return n == "cup.t1.mass" || n == "cup.water.inside" || n == "cup.water.mass";
  };
  auto white_top_left = [](const Frame& f) {
    long n = 0;
    for (int y = 0; y < 90; ++y)
      for (int x = 0; x < 200; ++x) {
        const std::uint8_t* p = px(f.rgb, x, y);
        if (p[0] > 200 && p[1] > 200 && p[2] > 200) ++n;
      }
    return n;
  };
  const long plain = white_top_left(render_frame(s, origin_pose("cup"), {}, fresh_dir("readout_off"), lookup));
  for (const char* k : {"particles", "payload", "fuel"}) s.cameras[0].overlays.set(k, {"true", {}});
  const long shown = white_top_left(render_frame(s, origin_pose("cup"), {}, fresh_dir("readout_on"), lookup));
  EXPECT_GT(shown, plain + 200);
  for (const char* c : {"cup.t1.mass", "cup.water.inside", "cup.water.mass"})
    EXPECT_NE(std::find(asked.begin(), asked.end(), c), asked.end()) << c;
  // A scene without tanks has no fuel to show: an error at the overlay's line.
  SceneSpec bare = box_body_scene(cam, true);
  bare.cameras[0].overlays.set("fuel", {"true", {"s.xml", 12}});
  try {
    FrameRecorder::create(bare, fresh_dir("readout_bad"));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("s.xml:12:"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tvsim
