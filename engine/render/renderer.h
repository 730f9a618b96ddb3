// A shaded OpenGL renderer for an OSMesa context: Blinn-Phong with one directional light
// plus hemispheric ambient and a weak fill light from the eye, shadow map with 4-tap
// bilinear PCF fitted to what the camera sees, multisample anti-aliasing, a checker
// pattern on ground planes, unlit lines for trails and arrows; optional depth and
// segmentation passes. Meshes are uploaded once (or replaced, for shapes that change:
// streams); a frame is a list of (mesh, pose, colour), sets of spheres (particles), and
// lines.
//
// Spheres are impostors: each is one quad, facing the eye (the light, in the shadow
// pass), on which the fragment shader intersects each pixel's ray with the true sphere.
// The quad lies in the sphere's front tangent plane, perpendicular to the line from the
// eye to the centre, and is the square around the cone of rays that touch the sphere (so
// it holds the exact perspective silhouette, an ellipse off the image centre, plus a
// tenth of a pixel for round-off: every sample the outline covers lies inside the
// square, and the edge's anti-aliasing is the sample mask); a ray that hits gives the true
// normal and depth (spheres cut each other and other geometry where the surfaces meet),
// and the edge's coverage of the pixel goes to the multisample mask. Spheres are lit as
// meshes are, except that where the shadow map's texels are at most half a pixel wide at
// every sphere of a set, one bilinear tap (2x2 texels) replaces the four (3x3): the
// four-tap filter smooths texel steps, and steps under half a pixel do not show.
// Spheres under 3 px across their outline's semi-major axis (particles seen from afar)
// are point sprites shaded from the sprite's coordinates: the outline's ellipse gives the
// sample mask, the normal is the orthographic view's, and the sprite carries the depth of
// the sphere's nearest point along the view axis (off by at most the radius, so where such
// a sphere meets another surface the parting line may move by up to a pixel). The depth
// and segmentation images draw every sphere ray-cast.
//
// Shadows: the light's orthographic box covers what the camera sees of the scene (its
// view frustum, out to the farthest object in view, cut to the scene's bounds: the
// receivers in view) and, along the light, every caster that can throw a shadow into
// it; its size is rounded to steps of 2^(1/4) and its origin snapped to whole texels, so
// shadows do not crawl as the camera moves.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "engine/render/mesh.h"

namespace tvsim {

struct DrawItem {
  int mesh = -1;                                      // id from Renderer::upload
  Eigen::Matrix4f model = Eigen::Matrix4f::Identity();  // world_T_mesh
  Eigen::Vector4f color{0.7f, 0.7f, 0.7f, 1.0f};
  bool vertex_colors = false;                         // use the mesh's own colours
  bool checker = false;                               // ground plane pattern
  bool casts_shadow = true;
  bool lit = true;                                    // false: flat colour (overlay arrows)
  Eigen::Vector3f seg_color = Eigen::Vector3f::Zero();  // segmentation colour [0, 1]
  // Cut by a world plane: only points with clip.xyz . p + clip.w >= 0 are drawn. With
  // `cap`, the inside of the closed surface seen through the cut is shaded as the flat
  // cut face (normal -clip.xyz): a liquid's free surface.
  bool clipped = false, cap = false;
  Eigen::Vector4f clip = Eigen::Vector4f::Zero();
  bool wire = false;                                  // edges only (collision shapes)
  bool labelled = true;                               // drawn in the depth and segmentation images
  float glow = 0.0f;                                  // share of the colour added unlit (liquids)
};

// Spheres of one colour (particles), drawn as impostors (see above).
struct DrawSpheres {
  std::vector<Eigen::Vector4f> at;                    // world centre x, y, z and radius [m]
  Eigen::Vector4f color{0.7f, 0.7f, 0.7f, 1.0f};
  bool casts_shadow = true;
  Eigen::Vector3f seg_color = Eigen::Vector3f::Zero();
};

struct DrawLine {
  std::vector<Eigen::Vector3f> points;  // world, drawn as a strip
  Eigen::Vector4f color{1, 1, 0, 1};
  float width = 2.0f;                   // [px]
};

struct ViewSpec {
  Eigen::Vector3d eye{3, -3, 2}, target{0, 0, 0}, up{0, 0, 1};
  double fovy = 0.785398163397448;  // [rad] vertical
  int width = 640, height = 480;
  Eigen::Vector4f background{0.12f, 0.13f, 0.16f, 1.0f};
  int samples = 4;                  // MSAA samples (1 = off)
  bool shadows = true;
};

struct FrameImages {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;        // top row first, 3 bytes a pixel
  std::vector<std::uint16_t> depth_mm;  // distance along the view axis [mm], 0 = nothing; empty unless asked
  std::vector<std::uint8_t> seg_rgb;    // segmentation colours, black = nothing; empty unless asked
  bool all_background = false;          // every pixel has the background colour
};

// Pinhole camera matrices (OpenGL conventions): view = camera_T_world, proj with the
// vertical field of view; pixel (u, v) from the top-left is u = w/2 + f x/(-z),
// v = h/2 - f y/(-z) with f = (h/2)/tan(fovy/2).
Eigen::Matrix4f look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up);
Eigen::Matrix4f perspective(double fovy, double aspect, double near, double far);

class Renderer {
 public:
  Renderer();  // needs a current GL context
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  int upload(const TriMesh& mesh);  // returns the mesh id
  void replace(int id, const TriMesh& mesh);  // new geometry for an uploaded mesh
  Eigen::AlignedBox3f mesh_bounds(int id) const;

  void render(const ViewSpec& view, const std::vector<DrawItem>& items, const std::vector<DrawLine>& lines,
              bool want_depth, bool want_segmentation, FrameImages& out) {
    render(view, items, {}, lines, want_depth, want_segmentation, out);
  }
  void render(const ViewSpec& view, const std::vector<DrawItem>& items, const std::vector<DrawSpheres>& spheres,
              const std::vector<DrawLine>& lines, bool want_depth, bool want_segmentation, FrameImages& out);

  // The light's box of the last frame with shadows: world_T_light (light looking along
  // -z) and the box's half extents and depth range [m], about the frame's drawing origin
  // (the view's target rounded to 16 m: the world's origin for a view within 8 m of it;
  // renderer.cc). For tests.
  struct ShadowBox { Eigen::Matrix4f view = Eigen::Matrix4f::Identity(); float l = 0, r = 0, b = 0, t = 0, n = 0, f = 0; };
  const ShadowBox& last_shadow_box() const;

 struct Impl;

 private:
  // render() with everything already about an origin near the view.
  void render_about_origin(const ViewSpec& view, const std::vector<DrawItem>& items,
                           const std::vector<DrawSpheres>& spheres, const std::vector<DrawLine>& lines,
                           bool want_depth, bool want_segmentation, FrameImages& out);
  Impl* impl_;
};

}  // namespace tvsim
