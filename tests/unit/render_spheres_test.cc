// Particles are true spheres on screen (renderer.h, sphere impostors), checked against
// references independent of the renderer: the closed-form outline of a sphere under
// perspective (an ellipse off the image centre: the cone of rays from the eye that touch
// the sphere, cut by the image plane), and rays cast per pixel centre in double precision
// against the spheres and the ground (which surface each pixel sees first). The
// segmentation image is single-sampled at pixel centres, so it is compared pixel by pixel.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/render/gl_context.h"
#include "engine/render/mesh.h"
#include "engine/render/renderer.h"
#include "tests/unit/render_helpers.h"

namespace tvsim {
namespace {

using namespace render_test;

struct Ball {
  std::string name;
  Vec3 c;
  double r;
};

SceneSpec scene_of(const CameraSpec& cam, bool ground) {
  SceneSpec s;
  if (ground) {
    GeometrySpec g;
    g.kind = GeometrySpec::Kind::Plane;
    s.statics.push_back(g);
  }
  s.cameras.push_back(cam);
  return s;
}

Drawables drawables_of(const std::vector<Ball>& balls) {
  Drawables d;
  for (const auto& b : balls) {
    Drawables::Spheres sp;
    sp.name = b.name;
    sp.radius = b.r;
    sp.centers.push_back(b.c);
    d.spheres.push_back(sp);
  }
  return d;
}

// World direction of the ray through the centre of pixel (x, y) (renderer.h's pinhole).
Vec3 pixel_ray(const CameraSpec& cam, int x, int y) {
  const Eigen::Matrix3d R = look_at(cam.eye, cam.target, cam.up).block<3, 3>(0, 0).cast<double>();
  const double f = (cam.height / 2.0) / std::tan(cam.fovy / 2);
  const Vec3 d((x + 0.5 - cam.width / 2.0) / f, -(y + 0.5 - cam.height / 2.0) / f, -1.0);
  return (R.transpose() * d).normalized();
}

// Nearest hit of ray (o, d) with the sphere, or infinity.
double hit(const Vec3& o, const Vec3& d, const Ball& b) {
  const Vec3 oc = o - b.c;
  const double p = oc.dot(d), q = oc.squaredNorm() - b.r * b.r, disc = p * p - q;
  if (disc < 0) return INFINITY;
  const double t = -p - std::sqrt(disc);
  return t > 0 ? t : INFINITY;
}

// Per pixel: the index of the ball seen first, -1 for none (or the ground z = 0 first).
std::vector<int> cast(const CameraSpec& cam, const std::vector<Ball>& balls, bool ground) {
  std::vector<int> out(std::size_t(cam.width) * std::size_t(cam.height), -1);
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      const Vec3 d = pixel_ray(cam, x, y);
      double best = ground && d.z() < 0 ? -cam.eye.z() / d.z() : INFINITY;
      for (std::size_t i = 0; i < balls.size(); ++i) {
        const double t = hit(cam.eye, d, balls[i]);
        if (t < best) {
          best = t;
          out[std::size_t(y) * std::size_t(cam.width) + std::size_t(x)] = int(i);
        }
      }
    }
  return out;
}

// Per pixel of the segmentation image: the index of the ball whose colour it has, or -1.
std::vector<int> labels(const Frame& f, const std::vector<Ball>& balls) {
  std::vector<std::vector<int>> col;
  for (const auto& b : balls) col.push_back(f.summary["segmentation"][b.name].get<std::vector<int>>());
  std::vector<int> out(std::size_t(f.seg.width) * std::size_t(f.seg.height), -1);
  for (int y = 0; y < f.seg.height; ++y)
    for (int x = 0; x < f.seg.width; ++x) {
      const std::uint8_t* p = px(f.seg, x, y);
      for (std::size_t i = 0; i < col.size(); ++i)
        if (p[0] == col[i][0] && p[1] == col[i][1] && p[2] == col[i][2])
          out[std::size_t(y) * std::size_t(f.seg.width) + std::size_t(x)] = int(i);
    }
  return out;
}

CameraSpec seg_camera(int w, int h, const Vec3& eye, const Vec3& target) {
  CameraSpec c = plain_camera(w, h, eye, target);
  c.segmentation = true;
  return c;
}

// One sphere off the image centre: its outline is the ellipse of the cone of rays that
// touch it (half angle a, asin a = r / D, its axis at angle th from the optical axis) cut
// by the image plane at focal length f [px]: along the radial direction from tan(th - a)
// to tan(th + a) (times f), across it the half width f sin a / sqrt(cos^2 th - sin^2 a),
// area pi f^2 sin^2 a cos a / (cos^2 th - sin^2 a)^(3/2). The naive disc of radius
// f tan a (what a sphere at the centre would show) is 26 % smaller in area here.
TEST(RenderSpheres, OutlineIsThePerspectiveEllipseOfTheSphere) {
  const CameraSpec cam = seg_camera(480, 320, Vec3::Zero(), Vec3(1, 0, 0));
  const double th = 0.42, D = 4.0, r = 0.4;  // [rad], [m], [m]
  // To the right of the centre in the image: the camera looks along +x, its right is -y.
  const std::vector<Ball> balls{{"grain.a", D * Vec3(std::cos(th), -std::sin(th), 0.0), r}};
  const Frame f = render_frame(scene_of(cam, false), {}, drawables_of(balls), fresh_dir("sphere_outline"));
  const std::vector<int> got = labels(f, balls);
  const double fpx = (cam.height / 2.0) / std::tan(cam.fovy / 2);
  const double a = std::asin(r / D), k = std::cos(th) * std::cos(th) - std::sin(a) * std::sin(a);
  const double u0 = cam.width / 2.0 + fpx * std::tan(th - a), u1 = cam.width / 2.0 + fpx * std::tan(th + a);
  const double half_h = fpx * std::sin(a) / std::sqrt(k);
  const double area = M_PI * fpx * fpx * std::sin(a) * std::sin(a) * std::cos(a) / std::pow(k, 1.5);
  long n = 0;
  int xmin = cam.width, xmax = -1, ymin = cam.height, ymax = -1;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x)
      if (got[std::size_t(y) * std::size_t(cam.width) + std::size_t(x)] == 0) {
        ++n;
        xmin = std::min(xmin, x);
        xmax = std::max(xmax, x);
        ymin = std::min(ymin, y);
        ymax = std::max(ymax, y);
      }
  // Pixel centres inside the ellipse: the extent to within a pixel, the area to within the
  // sampling of its outline (well under 1 %; 26 % separates it from the naive disc).
  EXPECT_NEAR(xmin + 0.5, u0, 1.0);
  EXPECT_NEAR(xmax + 0.5, u1, 1.0);
  EXPECT_NEAR(ymin + 0.5, cam.height / 2.0 - half_h, 1.0);
  EXPECT_NEAR(ymax + 0.5, cam.height / 2.0 + half_h, 1.0);
  EXPECT_NEAR(double(n), area, 0.006 * area) << "naive disc " << M_PI * std::pow(fpx * std::tan(a), 2);
  // And pixel for pixel the rays cast against the sphere.
  const std::vector<int> ref = cast(cam, balls, false);
  long differ = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) differ += ref[i] != got[i];
  EXPECT_LE(differ, 4);
}

// Slosh masses (Drawables::Mass) are drawn as true spheres too: two of them, each with its
// own label, match the rays cast against the spheres pixel for pixel (a mesh of 24
// segments, 0.9 % inside the sphere between its vertices, misses a band along the outline
// of some 40 pixels each at this size).
TEST(RenderSpheres, SloshMassesAreTrueSpheres) {
  const CameraSpec cam = seg_camera(480, 320, Vec3::Zero(), Vec3(1, 0, 0));
  const std::vector<Ball> balls{{"sc.t1.p", Vec3(4.0, 1.1, 0.3), 0.45}, {"sc.t2.s", Vec3(5.0, -1.4, -0.2), 0.5}};
  Drawables d;
  for (const auto& b : balls) {
    Drawables::Mass m;
    m.name = b.name;
    m.position = b.c;
    m.anchor = b.c + Vec3(0, 0, 0.6);
    m.mass = 4.0;
    m.radius = b.r;
    d.masses.push_back(m);
  }
  const Frame f = render_frame(scene_of(cam, false), {}, d, fresh_dir("slosh_masses"));
  const std::vector<int> got = labels(f, balls), ref = cast(cam, balls, false);
  long seen[2] = {0, 0}, differ = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    if (ref[i] >= 0) ++seen[ref[i]];
    differ += ref[i] != got[i];
  }
  ASSERT_GT(seen[0], 3000);
  ASSERT_GT(seen[1], 3000);
  EXPECT_LE(differ, 8) << seen[0] << " and " << seen[1] << " pixels show the masses";
}

// A particle half sunk into the ground is cut where the ground is: the pixels that show
// it are those whose ray meets the sphere before the plane z = 0.
TEST(RenderSpheres, ParticleInTheGroundIsCutByIt) {
  const CameraSpec cam = seg_camera(400, 300, Vec3(-2.2, -1.1, 0.9), Vec3(0, 0, 0.05));
  const std::vector<Ball> balls{{"grain.a", Vec3(0.0, 0.0, 0.05), 0.35}};
  const Frame f = render_frame(scene_of(cam, true), {}, drawables_of(balls), fresh_dir("sphere_ground"));
  const std::vector<int> got = labels(f, balls), ref = cast(cam, balls, true), whole = cast(cam, balls, false);
  long shown = 0, full = 0, differ = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    shown += ref[i] == 0;
    full += whole[i] == 0;
    differ += ref[i] != got[i];
  }
  ASSERT_LT(shown, full * 8 / 10);  // the ground hides a good part of the outline
  EXPECT_GT(shown, full / 3);
  EXPECT_LE(differ, 6) << shown << " pixels show the particle";
}

// Two overlapping particles cut each other along their circle of intersection: each pixel
// shows the one its ray meets first, seen from the side and from an oblique view.
TEST(RenderSpheres, OverlappingParticlesMeetInTheirIntersection) {
  const std::vector<Ball> balls{{"grain.a", Vec3(0.0, -0.15, 0.0), 0.3}, {"grain.b", Vec3(0.05, 0.2, 0.05), 0.25}};
  for (const Vec3& eye : {Vec3(-2.0, 0.0, 0.0), Vec3(-1.6, -0.9, 0.8), Vec3(-1.2, 1.3, -0.5)}) {
    const CameraSpec cam = seg_camera(400, 300, eye, Vec3(0, 0.02, 0));
    const Frame f = render_frame(scene_of(cam, false), {}, drawables_of(balls), fresh_dir("sphere_pair"));
    const std::vector<int> got = labels(f, balls), ref = cast(cam, balls, false);
    long seen[2] = {0, 0}, differ = 0;
    for (std::size_t i = 0; i < ref.size(); ++i) {
      if (ref[i] >= 0) ++seen[ref[i]];
      differ += ref[i] != got[i];
    }
    ASSERT_GT(seen[0], 1000) << eye.transpose();
    ASSERT_GT(seen[1], 1000) << eye.transpose();
    EXPECT_LE(differ, 6) << eye.transpose();
  }
}

// A heap of particles (a lattice of 512 touching spheres, a few pixels across, most of
// them hidden behind others: the renderer leaves out those it finds hidden) shows, pixel
// for pixel, the depth of the sphere each pixel's ray meets first.
TEST(RenderSpheres, HeapShowsTheNearestSurfaceAtEveryPixel) {
  CameraSpec cam = seg_camera(320, 240, Vec3(-1.9, -1.3, 1.1), Vec3(0.36, 0.36, 0.2));
  cam.depth = true;
  std::vector<Ball> balls;
  Drawables d;
  Drawables::Spheres heap;
  heap.name = "heap.grains";
  heap.radius = 0.05;
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j)
      for (int k = 0; k < 8; ++k) {
        const Vec3 c(0.102 * i, 0.102 * j + 0.01 * k, 0.05 + 0.102 * k);
        heap.centers.push_back(c);
        balls.push_back({heap.name, c, heap.radius});
      }
  d.spheres.push_back(heap);
  const std::string dir = fresh_dir("sphere_heap");
  render_frame(scene_of(cam, false), {}, d, dir);
  const PngImage depth = read_png(dir + "/frames/cam/depth_000000.png");
  ASSERT_EQ(depth.bit_depth, 16);
  const Eigen::Vector3d axis = (cam.target - cam.eye).normalized();
  long hits = 0, differ = 0;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      const Vec3 ray = pixel_ray(cam, x, y);
      double best = INFINITY;
      for (const auto& b : balls) best = std::min(best, hit(cam.eye, ray, b));
      std::uint16_t mm = 0;
      std::memcpy(&mm, depth.data.data() + 2 * (std::size_t(y) * std::size_t(cam.width) + std::size_t(x)), 2);
      const double want = std::isfinite(best) ? 1000.0 * best * ray.dot(axis) : 0.0;  // along the view axis [mm]
      hits += want > 0;
      differ += std::abs(double(mm) - want) > 2.0;
    }
  ASSERT_GT(hits, 5000);
  EXPECT_LE(differ, hits / 500) << hits << " pixels show a particle";
}

// The check of the two shadow tests below: the shadow on the ground of one ball seen from
// straight above by `cam` (shadows on) is the ellipse of semi-axes r and r / l_z within 6 %
// of its area, and is dark at its centre.
void expect_round_shadow(const CameraSpec& cam, const Ball& ball, const std::string& name) {
  const std::vector<Ball> balls{ball};
  const Frame with = render_frame(scene_of(cam, true), {}, drawables_of(balls), fresh_dir(name));
  const Frame without = render_frame(scene_of(cam, true), {}, Drawables{}, fresh_dir(name + "_none"));
  const Vec3 l = Vec3(0.35, 0.25, 1.0).normalized();
  const Vec3 foot = balls[0].c - l * (balls[0].c.z() / l.z());  // the shadow's centre
  const double fpx = (cam.height / 2.0) / std::tan(cam.fovy / 2), scale = fpx / cam.eye.z();
  const double r = balls[0].r;
  long dark = 0;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      // Ground point of this pixel; skip what the particle itself covers (seen from height
      // H, a sphere at height z looks like a disc H / (H - z) times larger, as far from
      // the eye's foot).
      const Eigen::Vector2d g(cam.eye.x() + (x + 0.5 - cam.width / 2.0) / scale, cam.eye.y() - (y + 0.5 - cam.height / 2.0) / scale);
      const double zoom = cam.eye.z() / (cam.eye.z() - balls[0].c.z());
      const Eigen::Vector2d image = cam.eye.head<2>() + zoom * (balls[0].c.head<2>() - cam.eye.head<2>());
      if ((g - image).norm() < 1.2 * r * zoom) continue;
      const double a = px(with.rgb, x, y)[0], b = px(without.rgb, x, y)[0];
      // Ground: shaded 0.32 + 0.2 (ambient, fill) plus 0.78 l_z in the light.
      const double shade_ratio = 0.52 / (0.52 + 0.78 * l.z());
      if (a < b * (1.0 + shade_ratio) / 2.0) ++dark;
    }
  const double area = M_PI * r * (r / l.z()) * scale * scale;
  EXPECT_NEAR(double(dark), area, 0.06 * area);
  // Where it is: the shadow's centre pixel is dark.
  const double u = cam.width / 2.0 + (foot.x() - cam.eye.x()) * scale, v = cam.height / 2.0 - (foot.y() - cam.eye.y()) * scale;
  EXPECT_LT(px(with.rgb, int(u), int(v))[0], 0.75 * px(without.rgb, int(u), int(v))[0]);
}

// A particle's shadow on the ground is the sphere's outline along the light, an ellipse of
// semi-axes r and r / l_z (l the direction towards the light, renderer.cc), centred where
// the light's ray through the centre meets the ground. Seen from straight above, the
// ground's pixel scale is f / H; shadowed pixels are those darker than halfway between
// the lit and the shadowed brightness of the same pixel without the particle.
TEST(RenderSpheres, ParticleCastsItsRoundShadow) {
  CameraSpec cam = plain_camera(400, 400, Vec3(-0.5, -0.35, 4.0), Vec3(-0.5, -0.35, 0.0));
  cam.up = Vec3(0, 1, 0);
  cam.overlays.set("shadows", {"true", {}});
  expect_round_shadow(cam, {"grain.a", Vec3(0.0, 0.0, 1.5), 0.2}, "sphere_shadow");
}

// The same for a small particle high above the ground, a point sprite in the shadow map
// (the sphere above is too many texels across for a point and is drawn as a quad there).
TEST(RenderSpheres, SmallParticleCastsItsRoundShadow) {
  CameraSpec cam = plain_camera(800, 800, Vec3(-0.2, -0.15, 1.6), Vec3(-0.2, -0.15, 0.0));
  cam.up = Vec3(0, 1, 0);
  cam.overlays.set("shadows", {"true", {}});
  expect_round_shadow(cam, {"grain.a", Vec3(0.0, 0.0, 1.0), 0.02}, "small_sphere_shadow");
}

// A block of 125 particles above the ground (the renderer leaves out of the shadow map
// those hidden from the light by others) throws the shadow of all of them: a ground point
// is in it when its ray towards the light meets a sphere. Away from the shadow's edge
// (pixels whose neighbours agree), every pixel agrees with the rays.
TEST(RenderSpheres, BlockOfParticlesCastsTheShadowOfAllOfThem) {
  CameraSpec cam = plain_camera(320, 320, Vec3(-0.3, -0.2, 4.0), Vec3(-0.3, -0.2, 0.0));
  cam.up = Vec3(0, 1, 0);
  cam.segmentation = true;
  cam.overlays.set("shadows", {"true", {}});
  std::vector<Ball> balls;
  Drawables d;
  Drawables::Spheres block;
  block.name = "block.grains";
  block.radius = 0.05;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j)
      for (int k = 0; k < 5; ++k) {
        const Vec3 c(0.102 * i, 0.102 * j, 0.9 + 0.102 * k);
        block.centers.push_back(c);
        balls.push_back({block.name, c, block.radius});
      }
  d.spheres.push_back(block);
  const Frame with = render_frame(scene_of(cam, true), {}, d, fresh_dir("sphere_block"));
  const Frame without = render_frame(scene_of(cam, true), {}, Drawables{}, fresh_dir("sphere_block_none"));
  const std::vector<int> seen = labels(with, {balls[0]});
  const Vec3 l = Vec3(0.35, 0.25, 1.0).normalized();
  const double fpx = (cam.height / 2.0) / std::tan(cam.fovy / 2), scale = fpx / cam.eye.z();
  const double shade_ratio = 0.52 / (0.52 + 0.78 * l.z());
  std::vector<int> ref(std::size_t(cam.width) * std::size_t(cam.height)), got(ref.size());
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      const Vec3 g(cam.eye.x() + (x + 0.5 - cam.width / 2.0) / scale, cam.eye.y() - (y + 0.5 - cam.height / 2.0) / scale, 0.0);
      bool lit = true;
      for (std::size_t b = 0; b < balls.size() && lit; ++b) lit = !std::isfinite(hit(g, l, balls[b]));
      const std::size_t i = std::size_t(y) * std::size_t(cam.width) + std::size_t(x);
      ref[i] = lit ? 0 : 1;
      got[i] = px(with.rgb, x, y)[0] < px(without.rgb, x, y)[0] * (1.0 + shade_ratio) / 2.0 ? 1 : 0;
    }
  long shadowed = 0, interior = 0, differ = 0;
  for (int y = 1; y + 1 < cam.height; ++y)
    for (int x = 1; x + 1 < cam.width; ++x) {
      const std::size_t i = std::size_t(y) * std::size_t(cam.width) + std::size_t(x);
      shadowed += ref[i];
      bool uniform = true;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const std::size_t j = std::size_t(y + dy) * std::size_t(cam.width) + std::size_t(x + dx);
          uniform = uniform && ref[j] == ref[i] && seen[j] < 0;  // the block itself hides the ground
        }
      if (!uniform) continue;
      ++interior;
      differ += got[i] != ref[i];
    }
  ASSERT_GT(shadowed, 2000);
  ASSERT_GT(interior, 50000);
  EXPECT_LE(differ, 2) << shadowed << " pixels in the shadow";
}

// Particles a few pixels across (under 3 px in radius: renderer.cc draws them from the
// point sprite's coordinates, each at one depth, that of its nearest point along the view
// axis) show, at every pixel centre, the surface the ray meets first: 600 spheres of two
// sizes and colours, overlapping each other, many sunk into the ground, against rays cast
// in double precision (one sample a pixel, at its centre). A sprite's depth is off from
// the surface's by up to the radius, so where spheres meet each other or the ground the
// parting line moves by up to a pixel: 3.0 % of the pixels that show a sphere differ here
// (0.8 % with the ray-cast impostors for all), 5.5 % with the sprites at their centres'
// depth and 12 % at their far side.
// Renders spheres of two colours (balls: set 0 red, set 1 green) over the ground z = 0
// from `eye`, one sample a pixel, and compares each pixel centre with the rays: returns
// the pixels whose colour is not that of what the ray meets first, `shown` those whose
// ray meets a sphere first. Every sphere must be under 2.9 px in radius.
long small_spheres_differ(const std::vector<std::pair<int, Ball>>& balls, const Vec3& eye, long& shown) {
  const int w = 320, h = 240;
  ViewSpec view;
  view.width = w;
  view.height = h;
  view.eye = eye;
  view.target = Eigen::Vector3d(0.0, 0.0, 0.02);
  view.samples = 1;
  view.shadows = false;
  view.background = Eigen::Vector4f(0, 0, 0, 1);
  const CameraSpec cam = plain_camera(w, h, view.eye, view.target);  // for pixel_ray
  view.fovy = cam.fovy;
  auto gl = GlContext::create();
  Renderer renderer;
  std::vector<DrawItem> items(1);
  items[0].mesh = renderer.upload(make_box(Eigen::Vector3f(6.0f, 6.0f, 0.02f)));
  items[0].model(2, 3) = -0.01f;  // its top face is the plane z = 0
  items[0].color = Eigen::Vector4f(0.5f, 0.5f, 0.5f, 1.0f);
  std::vector<DrawSpheres> sets(2);
  sets[0].color = Eigen::Vector4f(1.0f, 0.1f, 0.1f, 1.0f);
  sets[1].color = Eigen::Vector4f(0.1f, 1.0f, 0.1f, 1.0f);
  const double fpx = (h / 2.0) / std::tan(view.fovy / 2);
  for (const auto& [k, b] : balls) {
    EXPECT_LT(fpx * b.r / (b.c - view.eye).norm(), 2.9);  // all of them small
    sets[std::size_t(k)].at.emplace_back(float(b.c.x()), float(b.c.y()), float(b.c.z()), float(b.r));
  }
  FrameImages out;
  renderer.render(view, items, sets, {}, false, false, out);
  long differ = 0;
  shown = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const Vec3 d = pixel_ray(cam, x, y);
      double best = d.z() < 0 ? -view.eye.z() / d.z() : INFINITY;
      int want = -1;
      for (const auto& [k, b] : balls) {
        const double t = hit(view.eye, d, b);
        if (t < best) {
          best = t;
          want = k;
        }
      }
      // Red, green, or neither (the grey ground, the black background).
      const std::uint8_t* p = out.rgb.data() + 3 * (std::size_t(y) * std::size_t(w) + std::size_t(x));
      const int got = p[0] > p[1] + 40 && p[0] > p[2] + 40 ? 0 : p[1] > p[0] + 40 && p[1] > p[2] + 40 ? 1 : -1;
      shown += want >= 0;
      differ += got != want;
    }
  return differ;
}

TEST(RenderSpheres, SmallParticlesShowTheNearestSurfaceAtEveryPixel) {
  const double radius[2] = {0.025, 0.018};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> xy(-0.45, 0.45), up(-0.6, 4.0);
  std::vector<std::pair<int, Ball>> balls;
  for (int i = 0; i < 600; ++i) {
    const int k = i % 2;
    balls.push_back({k, {"", Vec3(xy(rng), xy(rng), up(rng) * radius[k]), radius[k]}});
  }
  long shown = 0;
  const long differ = small_spheres_differ(balls, Vec3(-2.4, -1.5, 1.3), shown);
  ASSERT_GT(shown, 2000);
  EXPECT_LE(differ, shown * 4 / 100) << shown << " pixels show a particle";
}

// A heap of small particles (a lattice of 1,000 spheres 2.3 px in radius, layers of
// alternating colour; the renderer leaves out those it finds hidden, for these at the
// level of the target's samples) shows the nearest surface at every pixel centre as well.
TEST(RenderSpheres, HeapOfSmallParticlesShowsTheNearestSurfaceAtEveryPixel) {
  const double r = 0.018, a = 2.05 * r;
  std::vector<std::pair<int, Ball>> balls;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j)
      for (int k = 0; k < 10; ++k)
        balls.push_back({(i + j + k) % 2, {"", Vec3(a * (i - 4.5), a * (j - 4.5), r + a * k), r}});
  long shown = 0;
  const long differ = small_spheres_differ(balls, Vec3(-1.9, -1.3, 1.1), shown);
  ASSERT_GT(shown, 2000);
  EXPECT_LE(differ, shown * 2 / 100) << shown << " pixels show a particle";
}

}  // namespace
}  // namespace tvsim
