// Meshes: files in each format assimp reads for tvsim, primitives, convex hulls.
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "tvsim/error.h"
#include "engine/render/mesh.h"
#include "engine/render/recorder.h"

namespace tvsim {
namespace {

std::string fixture(const std::string& name) { return std::string(TVSIM_TEST_DIR) + "/fixtures/meshes/" + name; }

void expect_box(const TriMesh& m, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, float tol = 1e-5f) {
  const auto b = m.bounds();
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(b.min()[i], lo[i], tol) << "axis " << i;
    EXPECT_NEAR(b.max()[i], hi[i], tol) << "axis " << i;
  }
}

// Volume enclosed by a closed triangle mesh (divergence theorem); positive when every
// triangle winds counter-clockwise seen from outside, so it also checks the winding.
double volume(const TriMesh& m) {
  double v = 0;
  for (std::size_t i = 0; i + 2 < m.indices.size(); i += 3) {
    const Eigen::Vector3d a = m.positions[m.indices[i]].cast<double>(), b = m.positions[m.indices[i + 1]].cast<double>(),
                          c = m.positions[m.indices[i + 2]].cast<double>();
    v += a.dot(b.cross(c)) / 6.0;
  }
  return v;
}

TEST(RenderMesh, ObjTetrahedronCountsBoundsAndMaterial) {
  const TriMesh m = load_mesh_file(fixture("tetra.obj"));
  EXPECT_EQ(m.triangle_count(), 4u);
  EXPECT_EQ(m.vertex_count(), 4u);  // corners shared by three faces each, joined
  expect_box(m, {0, 0, 0}, {1, 1, 1});
  ASSERT_EQ(m.colors.size(), m.vertex_count());
  EXPECT_NEAR(m.colors[0].x(), 0.9f, 1e-6f);  // Kd of tetra.mtl
  EXPECT_NEAR(m.colors[0].y(), 0.1f, 1e-6f);
  EXPECT_NEAR(volume(m), 1.0 / 6.0, 1e-6);    // unit tetrahedron, outward winding
  for (const auto& n : m.normals) EXPECT_NEAR(n.norm(), 1.0f, 1e-5f);  // generated normals
}

TEST(RenderMesh, StlTetrahedronKeepsFacetNormals) {
  const TriMesh m = load_mesh_file(fixture("tetra.stl"));
  EXPECT_EQ(m.triangle_count(), 4u);
  EXPECT_EQ(m.vertex_count(), 12u);  // each corner keeps its facet's normal: nothing to join
  expect_box(m, {0, 0, 0}, {2, 1, 3});
  EXPECT_NEAR(volume(m), 2.0 * 1.0 * 3.0 / 6.0, 1e-6);
}

TEST(RenderMesh, PlyPyramidTriangulatedWithVertexColours) {
  const TriMesh m = load_mesh_file(fixture("pyramid.ply"));
  EXPECT_EQ(m.triangle_count(), 6u);  // four sides and the square base as two triangles
  EXPECT_EQ(m.vertex_count(), 5u);
  expect_box(m, {-1, -1, 0}, {1, 1, 1.5f});
  EXPECT_NEAR(volume(m), 4.0 * 1.5 / 3.0, 1e-5);
  ASSERT_FALSE(m.colors.empty());
  EXPECT_NEAR(m.colors[0].y(), 200.0f / 255.0f, 1e-3f);
}

TEST(RenderMesh, GltfNodeTransformAndBaseColour) {
  const TriMesh m = load_mesh_file(fixture("tetra.gltf"));
  EXPECT_EQ(m.triangle_count(), 4u);
  EXPECT_EQ(m.vertex_count(), 4u);
  expect_box(m, {1, 0, 0}, {2, 2, 0.5f});  // the node translates the mesh by (1, 0, 0)
  ASSERT_FALSE(m.colors.empty());
  EXPECT_NEAR(m.colors[0].z(), 0.9f, 1e-6f);
}

TEST(RenderMesh, ColladaCoordinatesAsWritten) {
  const TriMesh m = load_mesh_file(fixture("tetra.dae"));
  EXPECT_EQ(m.triangle_count(), 4u);
  expect_box(m, {0, 0, 0}, {3, 1, 2});  // Z_UP file, no axis swap
  ASSERT_FALSE(m.colors.empty());
  EXPECT_NEAR(m.colors[0].x(), 0.9f, 1e-6f);
  EXPECT_NEAR(m.colors[0].y(), 0.8f, 1e-6f);
}

TEST(RenderMesh, ScaleAppliesPerAxisAndMirrorKeepsOutwardWinding) {
  const TriMesh m = load_mesh_file(fixture("tetra.obj"), {2, 3, 4});
  expect_box(m, {0, 0, 0}, {2, 3, 4});
  EXPECT_NEAR(volume(m), 24.0 / 6.0, 1e-5);
  const TriMesh mirrored = load_mesh_file(fixture("tetra.obj"), {-1, 1, 1});
  EXPECT_NEAR(volume(mirrored), 1.0 / 6.0, 1e-6);
}

TEST(RenderMesh, MissingMeshIsAnErrorAtTheVisualsLine) {
  GeometrySpec g;
  g.kind = GeometrySpec::Kind::Mesh;
  g.mesh = "/nonexistent/craft.obj";
  g.loc = {"scenes/craft.xml", 17};
  try {
    geometry_mesh(g);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("scenes/craft.xml:17:"), std::string::npos) << what;
    EXPECT_NE(what.find("/nonexistent/craft.obj"), std::string::npos) << what;
  }
  // The recorder loads meshes when it is created, not at the first frame (no camera here).
  SceneSpec spec;
  MultibodySpec b;
  b.name = "craft";
  b.base_visuals.push_back(g);
  spec.bodies.push_back(b);
  EXPECT_THROW(FrameRecorder::create(spec, ::testing::TempDir()), InputError);
}

TEST(RenderMesh, PrimitivesEncloseTheirVolumeWithOutwardNormals) {
  constexpr double pi = std::numbers::pi;
  const TriMesh box = make_box({1, 2, 3});
  expect_box(box, {-0.5f, -1, -1.5f}, {0.5f, 1, 1.5f});
  EXPECT_NEAR(volume(box), 6.0, 1e-5);
  // A 32 x 16 tessellation is inscribed in the sphere: its volume is below 4/3 pi r^3 by
  // about 1.6 % (second order in the angular step); within 3 % and never above.
  const double r = 0.5;
  const double vs = volume(make_sphere(float(r), 32));
  EXPECT_LT(vs, 4.0 / 3.0 * pi * r * r * r);
  EXPECT_GT(vs, 0.97 * 4.0 / 3.0 * pi * r * r * r);
  const double vc = volume(make_cylinder(0.2f, 1.0f, 32));  // inscribed 32-gon: area factor sin(2pi/32)*32/(2pi)
  EXPECT_NEAR(vc, 0.5 * 32 * std::sin(2 * pi / 32) * 0.04 * 1.0, 1e-5);
  const TriMesh cap = make_capsule(0.1f, 0.4f, 32);
  expect_box(cap, {-0.1f, -0.1f, -0.3f}, {0.1f, 0.1f, 0.3f});
  EXPECT_GT(volume(cap), 0.0);
  EXPECT_GT(volume(make_cone(0.1f, 0.3f)), 0.0);
}

TEST(RenderMesh, ConvexHullOfCubeWithInteriorPointsIsItsCorners) {
  std::vector<Vec3> pts;
  for (int i = 0; i < 8; ++i) pts.emplace_back(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.99, 0.99);
  for (int i = 0; i < 500; ++i) pts.emplace_back(u(rng), u(rng), u(rng));
  std::shuffle(pts.begin(), pts.end(), rng);
  const auto hull = convex_hull(pts);
  ASSERT_EQ(hull.size(), 8u);
  for (const auto& p : hull) EXPECT_NEAR(p.cwiseAbs().minCoeff(), 1.0, 1e-12);

  GeometrySpec g;
  g.kind = GeometrySpec::Kind::Mesh;
  g.mesh = fixture("pyramid.ply");
  g.scale = Vec3(2, 2, 2);
  const auto h2 = mesh_convex_hull(g);
  EXPECT_EQ(h2.size(), 5u);
  for (const auto& p : h2) EXPECT_LE(p.z(), 3.0 + 1e-9);
}

}  // namespace
}  // namespace tvsim
