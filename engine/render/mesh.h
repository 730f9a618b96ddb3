// Triangle meshes for rendering (and, through convex_hull, for collision): loaded from
// files with assimp (OBJ, STL, PLY, glTF 2.0, COLLADA, ...) or tessellated from the scene
// format's primitives. Single precision: what the GPU takes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "engine/spec/spec.h"

namespace tvsim {

struct TriMesh {
  std::vector<Eigen::Vector3f> positions;  // [m] in the mesh frame
  std::vector<Eigen::Vector3f> normals;    // unit, one per position
  std::vector<Eigen::Vector4f> colors;     // rgba per position (material colours); may be empty
  std::vector<std::uint32_t> indices;      // three per triangle

  std::size_t vertex_count() const { return positions.size(); }
  std::size_t triangle_count() const { return indices.size() / 3; }
  Eigen::AlignedBox3f bounds() const;
  void append(const TriMesh& other);       // concatenates (colours filled with white if mixed)
  void transform(const Eigen::Affine3f& T);  // positions by T, normals by its rotation
};

// Loads every mesh of a file, node transforms applied, scaled component-wise by `scale`.
// Triangulates, joins identical vertices, generates smooth normals where the file has
// none; material diffuse (or glTF base) colours and vertex colours become `colors`.
// Coordinates are taken as written in the file (COLLADA's up_axis is not applied).
// Throws std::runtime_error with assimp's message on a missing or unreadable file. With
// roots, the file and every side file it names (buffers, materials, textures) must lie
// under one of them (engine/render/confined_io.h); else std::runtime_error names the path.
// With read_files, the real paths of the files assimp read are appended to it (the mesh
// and its side files: an OBJ's .mtl, a glTF's buffers and images), for the manifest.
TriMesh load_mesh_file(const std::string& path, const Eigen::Vector3f& scale = Eigen::Vector3f::Ones(),
                       const std::vector<std::string>& roots = {}, std::vector<std::string>* read_files = nullptr);

// Geometry of a visual in its own frame (the geometry origin pose not applied):
// primitives tessellated, meshes loaded. Errors: InputError at the geometry's line.
TriMesh geometry_mesh(const GeometrySpec& g, int segments = 32, const std::vector<std::string>& roots = {});

// Primitive tessellations (frame at the centre; cylinder and capsule along z).
TriMesh make_box(const Eigen::Vector3f& full_extents);
TriMesh make_sphere(float radius, int segments = 32);
TriMesh make_cylinder(float radius, float length, int segments = 32);
TriMesh make_capsule(float radius, float length, int segments = 32);
TriMesh make_cone(float radius, float length, int segments = 24);  // base at z = 0, apex at z = length

// Vertices of the convex hull of a point set (incremental hull, exact for points in
// general position; nearly coplanar points within 1e-9 of the extent are merged).
std::vector<Vec3> convex_hull(const std::vector<Vec3>& points);

// Convex hull of a mesh visual or collision geometry, in the geometry frame, scale applied
// (the geometry origin pose not applied). Errors: InputError at the geometry's line.
std::vector<Vec3> mesh_convex_hull(const GeometrySpec& g);

}  // namespace tvsim
