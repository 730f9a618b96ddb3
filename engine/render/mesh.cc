#include "engine/render/mesh.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <unordered_map>

#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "tvsim/error.h"
#include "engine/render/confined_io.h"

namespace tvsim {

Eigen::AlignedBox3f TriMesh::bounds() const {
  Eigen::AlignedBox3f b;
  for (const auto& p : positions) b.extend(p);
  return b;
}

void TriMesh::append(const TriMesh& o) {
  const auto base = static_cast<std::uint32_t>(positions.size());
  const bool want_colors = !colors.empty() || !o.colors.empty();
  if (want_colors && colors.empty()) colors.assign(positions.size(), Eigen::Vector4f::Ones());
  positions.insert(positions.end(), o.positions.begin(), o.positions.end());
  normals.insert(normals.end(), o.normals.begin(), o.normals.end());
  if (want_colors) {
    if (o.colors.empty()) colors.resize(positions.size(), Eigen::Vector4f::Ones());
    else colors.insert(colors.end(), o.colors.begin(), o.colors.end());
  }
  for (auto i : o.indices) indices.push_back(base + i);
}

void TriMesh::transform(const Eigen::Affine3f& T) {
  const Eigen::Matrix3f N = T.linear().inverse().transpose();
  for (auto& p : positions) p = T * p;
  for (auto& n : normals) n = (N * n).normalized();
}

// ---------------------------------------------------------------- files (assimp)
namespace {

Eigen::Vector4f material_color(const aiMaterial* m) {
  aiColor4D c(0.7f, 0.7f, 0.7f, 1.0f);
  if (m) {
    if (m->Get(AI_MATKEY_BASE_COLOR, c) != AI_SUCCESS) m->Get(AI_MATKEY_COLOR_DIFFUSE, c);
    float opacity = 1.0f;
    if (m->Get(AI_MATKEY_OPACITY, opacity) == AI_SUCCESS && opacity < c.a) c.a = opacity;
  }
  return {c.r, c.g, c.b, c.a};
}

}  // namespace

TriMesh load_mesh_file(const std::string& path, const Eigen::Vector3f& scale, const std::vector<std::string>& roots,
                       std::vector<std::string>* read_files) {
  Assimp::Importer importer;
  auto* io = new ConfinedIoSystem(roots);  // the importer owns it
  importer.SetIOHandler(io);
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const unsigned flags = aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                         aiProcess_GenSmoothNormals | aiProcess_PreTransformVertices |
                         aiProcess_SortByPType | aiProcess_FindDegenerates;
  const aiScene* sc = importer.ReadFile(path, flags);
  if (read_files)
    for (const auto& f : io->opened()) read_files->push_back(f);
  if (!io->refused().empty()) {
    std::string roots_text;
    for (const auto& r : roots) roots_text += (roots_text.empty() ? "" : ", ") + r;
    throw std::runtime_error("cannot load mesh '" + path + "': it names '" + io->refused().front() +
                             "', outside the allowed roots (" + roots_text + "); pass --allow-root to allow it");
  }
  if (!sc || (sc->mFlags & AI_SCENE_FLAGS_INCOMPLETE) || sc->mNumMeshes == 0) {
    const std::string why = sc && sc->mNumMeshes == 0 ? "the file holds no triangles" : importer.GetErrorString();
    throw std::runtime_error("cannot load mesh '" + path + "': " + why);
  }
  TriMesh out;
  bool any_color = false;
  for (unsigned mi = 0; mi < sc->mNumMeshes; ++mi) {
    const aiMesh* m = sc->mMeshes[mi];
    if (!(m->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    TriMesh part;
    const Eigen::Vector4f mat = material_color(m->mMaterialIndex < sc->mNumMaterials ? sc->mMaterials[m->mMaterialIndex] : nullptr);
    const bool has_mat = sc->mNumMaterials > 0 && m->mMaterialIndex < sc->mNumMaterials;
    any_color = any_color || has_mat || m->HasVertexColors(0);
    for (unsigned v = 0; v < m->mNumVertices; ++v) {
      const aiVector3D& p = m->mVertices[v];
      part.positions.emplace_back(p.x * scale.x(), p.y * scale.y(), p.z * scale.z());
      Eigen::Vector3f n(0, 0, 1);
      if (m->HasNormals()) {
        const aiVector3D& q = m->mNormals[v];
        // A non-uniform scale maps normals by its inverse.
        n = Eigen::Vector3f(q.x / scale.x(), q.y / scale.y(), q.z / scale.z());
        if (n.squaredNorm() > 0) n.normalize(); else n = {0, 0, 1};
      }
      part.normals.push_back(n);
      if (m->HasVertexColors(0)) {
        const aiColor4D& c = m->mColors[0][v];
        part.colors.emplace_back(c.r, c.g, c.b, c.a);
      } else {
        part.colors.push_back(mat);
      }
    }
    for (unsigned f = 0; f < m->mNumFaces; ++f) {
      const aiFace& face = m->mFaces[f];
      if (face.mNumIndices != 3) continue;
      for (int k = 0; k < 3; ++k) part.indices.push_back(face.mIndices[k]);
    }
    // A mirroring scale flips the winding.
    if (scale.x() * scale.y() * scale.z() < 0)
      for (std::size_t i = 0; i + 2 < part.indices.size(); i += 3) std::swap(part.indices[i + 1], part.indices[i + 2]);
    out.append(part);
  }
  if (out.indices.empty()) throw std::runtime_error("cannot load mesh '" + path + "': the file holds no triangles");
  if (!any_color) out.colors.clear();
  return out;
}

// ---------------------------------------------------------------- primitives
namespace {
constexpr float kPi = std::numbers::pi_v<float>;

void quad(TriMesh& m, const Eigen::Vector3f& c, const Eigen::Vector3f& u, const Eigen::Vector3f& v) {
  const auto b = static_cast<std::uint32_t>(m.positions.size());
  const Eigen::Vector3f n = u.cross(v).normalized();
  const Eigen::Vector3f corners[4] = {c - u - v, c + u - v, c + u + v, c - u + v};
  for (const auto& p : corners) {
    m.positions.push_back(p);
    m.normals.push_back(n);
  }
  for (std::uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) m.indices.push_back(b + i);
}

// A surface of revolution about z from a profile (r(t), z(t)) with normals (nr, nz).
struct ProfilePoint { float r, z, nr, nz; };
void revolve(TriMesh& m, const std::vector<ProfilePoint>& prof, int seg) {
  const auto b = static_cast<std::uint32_t>(m.positions.size());
  for (const auto& pp : prof) {
    for (int i = 0; i <= seg; ++i) {
      const float a = 2 * kPi * float(i) / float(seg);
      const float ca = std::cos(a), sa = std::sin(a);
      m.positions.emplace_back(pp.r * ca, pp.r * sa, pp.z);
      m.normals.push_back(Eigen::Vector3f(pp.nr * ca, pp.nr * sa, pp.nz).normalized());
    }
  }
  const std::uint32_t row = std::uint32_t(seg + 1);
  for (std::uint32_t j = 0; j + 1 < prof.size(); ++j) {
    for (std::uint32_t i = 0; i < std::uint32_t(seg); ++i) {
      const std::uint32_t a = b + j * row + i, c = a + row;
      // Skip the degenerate triangles at a pole (r = 0).
      if (prof[j].r > 0) { m.indices.insert(m.indices.end(), {a, a + 1, c + 1}); }
      if (prof[j + 1].r > 0) { m.indices.insert(m.indices.end(), {a, c + 1, c}); }
    }
  }
}

void disk(TriMesh& m, float r, float z, float nz, int seg) {
  const auto b = static_cast<std::uint32_t>(m.positions.size());
  m.positions.emplace_back(0, 0, z);
  m.normals.emplace_back(0, 0, nz);
  for (int i = 0; i <= seg; ++i) {
    const float a = 2 * kPi * float(i) / float(seg);
    m.positions.emplace_back(r * std::cos(a), r * std::sin(a), z);
    m.normals.emplace_back(0, 0, nz);
  }
  for (std::uint32_t i = 0; i < std::uint32_t(seg); ++i) {
    if (nz > 0) m.indices.insert(m.indices.end(), {b, b + 1 + i, b + 2 + i});
    else m.indices.insert(m.indices.end(), {b, b + 2 + i, b + 1 + i});
  }
}
}  // namespace

TriMesh make_box(const Eigen::Vector3f& e) {
  TriMesh m;
  const Eigen::Vector3f h = e / 2;
  const Eigen::Vector3f X(h.x(), 0, 0), Y(0, h.y(), 0), Z(0, 0, h.z());
  quad(m, X, Y, Z); quad(m, -X, Z, Y);
  quad(m, Y, Z, X); quad(m, -Y, X, Z);
  quad(m, Z, X, Y); quad(m, -Z, Y, X);
  return m;
}

TriMesh make_sphere(float r, int seg) {
  TriMesh m;
  std::vector<ProfilePoint> prof;
  const int rings = std::max(4, seg / 2);
  for (int j = 0; j <= rings; ++j) {
    const float th = kPi * float(j) / float(rings);  // from the south pole up
    const float s = std::sin(th), c = -std::cos(th);
    prof.push_back({r * s, r * c, s, c});
  }
  prof.front().r = 0; prof.back().r = 0;
  revolve(m, prof, seg);
  return m;
}

TriMesh make_cylinder(float r, float len, int seg) {
  TriMesh m;
  revolve(m, {{r, -len / 2, 1, 0}, {r, len / 2, 1, 0}}, seg);
  disk(m, r, len / 2, 1, seg);
  disk(m, r, -len / 2, -1, seg);
  return m;
}

TriMesh make_capsule(float r, float len, int seg) {
  TriMesh m;
  std::vector<ProfilePoint> prof;
  const int q = std::max(2, seg / 4);
  for (int j = 0; j <= q; ++j) {  // lower hemisphere
    const float th = 0.5f * kPi * float(j) / float(q);
    prof.push_back({r * std::sin(th), -len / 2 - r * std::cos(th), std::sin(th), -std::cos(th)});
  }
  for (int j = 0; j <= q; ++j) {  // upper hemisphere
    const float th = 0.5f * kPi * float(j) / float(q);
    prof.push_back({r * std::cos(th), len / 2 + r * std::sin(th), std::cos(th), std::sin(th)});
  }
  prof.front().r = 0; prof.back().r = 0;
  revolve(m, prof, seg);
  return m;
}

TriMesh make_cone(float r, float len, int seg) {
  TriMesh m;
  const float s = std::hypot(r, len);
  revolve(m, {{r, 0, len / s, r / s}, {0, len, len / s, r / s}}, seg);
  disk(m, r, 0, -1, seg);
  return m;
}

TriMesh geometry_mesh(const GeometrySpec& g, int seg, const std::vector<std::string>& roots) {
  switch (g.kind) {
    case GeometrySpec::Kind::Box: return make_box(g.size.cast<float>());
    case GeometrySpec::Kind::Sphere: return make_sphere(float(g.radius), seg);
    case GeometrySpec::Kind::Cylinder: return make_cylinder(float(g.radius), float(g.length), seg);
    case GeometrySpec::Kind::Capsule: return make_capsule(float(g.radius), float(g.length), seg);
    case GeometrySpec::Kind::Plane: {
      // A large finite square; the renderer draws the plane with a checker pattern.
      TriMesh m = make_box(Eigen::Vector3f(200.0f, 200.0f, 0.0f));
      TriMesh top;
      top.positions.assign(m.positions.begin() + 16, m.positions.begin() + 20);
      top.normals.assign(m.normals.begin() + 16, m.normals.begin() + 20);
      top.indices = {0, 1, 2, 0, 2, 3};
      return top;
    }
    case GeometrySpec::Kind::Mesh:
      if (g.mesh_data) {
        // Triangles given inline (an MJCF model's compiled mesh): flat-shaded, each face
        // with its own three vertices and normal.
        TriMesh m;
        const auto& V = g.mesh_data->vertices;
        for (const auto& f : g.mesh_data->faces) {
          const Eigen::Vector3f a = V[size_t(f[0])].cast<float>(), b = V[size_t(f[1])].cast<float>(),
                                c = V[size_t(f[2])].cast<float>();
          Eigen::Vector3f n = (b - a).cross(c - a);
          n = n.norm() > 0 ? Eigen::Vector3f(n.normalized()) : Eigen::Vector3f(0, 0, 1);
          for (const auto& p : {a, b, c}) {
            m.indices.push_back(std::uint32_t(m.positions.size()));
            m.positions.push_back(p.cwiseProduct(g.scale.cast<float>()));
            m.normals.push_back(n);
          }
        }
        return m;
      }
      try {
        return load_mesh_file(g.mesh, g.scale.cast<float>(), roots);
      } catch (const std::runtime_error& e) {
        throw InputError(g.loc, "mesh", e.what());
      }
  }
  throw InputError(g.loc, "geometry", "unknown geometry kind");
}

// ---------------------------------------------------------------- convex hull
std::vector<Vec3> convex_hull(const std::vector<Vec3>& pts) {
  const std::size_t n = pts.size();
  if (n < 4) return pts;
  Eigen::AlignedBox3d box;
  for (const auto& p : pts) box.extend(p);
  const double eps = 1e-9 * std::max(1.0, box.diagonal().norm());
  // Initial tetrahedron from extreme points.
  std::size_t i0 = 0, i1 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (pts[i].x() < pts[i0].x()) i0 = i;
    if (pts[i].x() > pts[i1].x()) i1 = i;
  }
  if ((pts[i1] - pts[i0]).norm() <= eps) return {pts[i0]};
  std::size_t i2 = i0; double best = -1;
  const Vec3 d01 = (pts[i1] - pts[i0]).normalized();
  for (std::size_t i = 0; i < n; ++i) {
    const double dd = (pts[i] - pts[i0]).cross(d01).norm();
    if (dd > best) { best = dd; i2 = i; }
  }
  if (best <= eps) return {pts[i0], pts[i1]};
  const Vec3 nrm = (pts[i1] - pts[i0]).cross(pts[i2] - pts[i0]).normalized();
  std::size_t i3 = i0; best = -1;
  for (std::size_t i = 0; i < n; ++i) {
    const double dd = std::abs((pts[i] - pts[i0]).dot(nrm));
    if (dd > best) { best = dd; i3 = i; }
  }
  if (best <= eps) {  // planar set: the 2D hull vertices would do; return the input's extremes
    return pts;
  }
  struct Face { std::size_t a, b, c; Vec3 n; double d; bool alive; };
  std::vector<Face> faces;
  std::unordered_map<std::uint64_t, std::size_t> edge_face;  // directed edge -> face
  auto key = [](std::size_t a, std::size_t b) { return (std::uint64_t(a) << 32) | std::uint64_t(b); };
  auto add_face = [&](std::size_t a, std::size_t b, std::size_t c) {
    Vec3 fn = (pts[b] - pts[a]).cross(pts[c] - pts[a]);
    const double len = fn.norm();
    fn = len > 0 ? Vec3(fn / len) : Vec3::Zero();
    faces.push_back({a, b, c, fn, fn.dot(pts[a]), true});
    const std::size_t id = faces.size() - 1;
    edge_face[key(a, b)] = id; edge_face[key(b, c)] = id; edge_face[key(c, a)] = id;
  };
  const Vec3 centre = (pts[i0] + pts[i1] + pts[i2] + pts[i3]) / 4;
  auto oriented = [&](std::size_t a, std::size_t b, std::size_t c) {
    const Vec3 fn = (pts[b] - pts[a]).cross(pts[c] - pts[a]);
    if (fn.dot(pts[a] - centre) < 0) add_face(a, c, b); else add_face(a, b, c);
  };
  oriented(i0, i1, i2); oriented(i0, i1, i3); oriented(i0, i2, i3); oriented(i1, i2, i3);
  std::vector<std::size_t> visible;
  std::vector<std::pair<std::size_t, std::size_t>> horizon;
  for (std::size_t p = 0; p < n; ++p) {
    if (p == i0 || p == i1 || p == i2 || p == i3) continue;
    visible.clear();
    for (std::size_t f = 0; f < faces.size(); ++f)
      if (faces[f].alive && faces[f].n.dot(pts[p]) - faces[f].d > eps) visible.push_back(f);
    if (visible.empty()) continue;
    for (auto f : visible) faces[f].alive = false;
    horizon.clear();
    for (auto f : visible) {
      const std::size_t v[3] = {faces[f].a, faces[f].b, faces[f].c};
      for (int k = 0; k < 3; ++k) {
        const std::size_t a = v[k], b = v[(k + 1) % 3];
        auto it = edge_face.find(key(b, a));
        if (it != edge_face.end() && faces[it->second].alive) horizon.emplace_back(a, b);
      }
    }
    for (auto f : visible) {
      edge_face.erase(key(faces[f].a, faces[f].b));
      edge_face.erase(key(faces[f].b, faces[f].c));
      edge_face.erase(key(faces[f].c, faces[f].a));
    }
    for (const auto& [a, b] : horizon) add_face(a, b, p);
  }
  std::vector<char> used(n, 0);
  for (const auto& f : faces)
    if (f.alive) used[f.a] = used[f.b] = used[f.c] = 1;
  std::vector<Vec3> out;
  for (std::size_t i = 0; i < n; ++i)
    if (used[i]) out.push_back(pts[i]);
  return out;
}

std::vector<Vec3> mesh_convex_hull(const GeometrySpec& g) {
  const TriMesh m = geometry_mesh(g);
  std::vector<Vec3> pts;
  pts.reserve(m.positions.size());
  for (const auto& p : m.positions) pts.push_back(p.cast<double>());
  return convex_hull(pts);
}

}  // namespace tvsim
