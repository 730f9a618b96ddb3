#include "engine/render/volume.h"

#include <algorithm>
#include <cmath>

namespace tvsim {

namespace {
// Area of the part of a disc of radius R on the side x <= d of a line at signed distance d.
double segment_below(double R, double d) {
  if (d <= -R) return 0.0;
  if (d >= R) return M_PI * R * R;
  return R * R * std::acos(-d / R) + d * std::sqrt(R * R - d * d);
}
}  // namespace

double volume_fraction_below(const ContainerShape& c, const Eigen::Vector3d& up_in, double s) {
  const Eigen::Vector3d up = up_in.normalized();
  const double R = c.radius;
  if (!c.cylinder) {
    const double h = std::clamp(s + R, 0.0, 2.0 * R);
    return (M_PI * h * h * (3.0 * R - h) / 3.0) / (4.0 / 3.0 * M_PI * R * R * R);
  }
  const double L = c.length, a = std::hypot(up.x(), up.y()), uz = up.z();
  if (a < 1e-9) return std::clamp((s / std::abs(uz) + L / 2) / L, 0.0, 1.0);  // the surface across the axis
  // Slices along the axis: at height z the cut line sits at distance (s - uz z) / a from the axis.
  const int n = 400;
  double v = 0.0;
  for (int i = 0; i < n; ++i) {
    const double z = -L / 2 + L * (i + 0.5) / n;
    v += segment_below(R, (s - uz * z) / a);
  }
  return v / (n * M_PI * R * R);
}

double liquid_level(const ContainerShape& c, const Eigen::Vector3d& up, double fill) {
  const double ext = c.cylinder ? std::hypot(c.radius, c.length / 2) : c.radius;
  double lo = -ext, hi = ext;
  fill = std::clamp(fill, 0.0, 1.0);
  for (int i = 0; i < 60 && hi - lo > 1e-12 * ext; ++i) {
    const double mid = 0.5 * (lo + hi);
    (volume_fraction_below(c, up, mid) < fill ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TriMesh make_open_cylinder(float r, float len, int seg) {
  TriMesh m = make_cylinder(r, len, seg);
  // make_cylinder: the side, then the top disk (seg + 2 vertices), then the bottom disk.
  // Drop the top disk's triangles (they reference its vertices only).
  const std::uint32_t side_verts = std::uint32_t(2 * (seg + 1));
  const std::uint32_t top_end = side_verts + std::uint32_t(seg + 2);
  std::vector<std::uint32_t> keep;
  for (std::size_t i = 0; i + 2 < m.indices.size(); i += 3) {
    const std::uint32_t a = m.indices[i];
    if (a >= side_verts && a < top_end) continue;
    keep.insert(keep.end(), {m.indices[i], m.indices[i + 1], m.indices[i + 2]});
  }
  m.indices = keep;
  return m;
}

TriMesh make_tube(const std::vector<Eigen::Vector3f>& pts, const std::vector<float>& radii, int seg) {
  TriMesh m;
  const std::size_t n = std::min(pts.size(), radii.size());
  if (n < 2) return m;
  // A frame carried along the line (parallel transport), so the rings do not twist.
  Eigen::Vector3f t0 = (pts[1] - pts[0]).normalized();
  Eigen::Vector3f u = std::abs(t0.z()) < 0.9f ? t0.cross(Eigen::Vector3f::UnitZ()).normalized()
                                              : t0.cross(Eigen::Vector3f::UnitX()).normalized();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f t = (i + 1 < n ? pts[i + 1] - pts[i] : pts[i] - pts[i - 1]).normalized();
    u = (u - t * t.dot(u)).normalized();
    const Eigen::Vector3f v = t.cross(u);
    for (int k = 0; k <= seg; ++k) {
      const float a = 2.0f * float(M_PI) * float(k) / float(seg);
      const Eigen::Vector3f nrm = std::cos(a) * u + std::sin(a) * v;
      m.positions.push_back(pts[i] + radii[i] * nrm);
      m.normals.push_back(nrm);
    }
  }
  const std::uint32_t row = std::uint32_t(seg + 1);
  for (std::uint32_t i = 0; i + 1 < n; ++i)
    for (std::uint32_t k = 0; k < std::uint32_t(seg); ++k) {
      const std::uint32_t a = i * row + k, b = a + row;
      m.indices.insert(m.indices.end(), {a, b, a + 1, a + 1, b, b + 1});
    }
  // End caps: fans around the end points.
  for (int end = 0; end < 2; ++end) {
    const std::size_t i = end == 0 ? 0 : n - 1;
    const Eigen::Vector3f t = (end == 0 ? pts[0] - pts[1] : pts[n - 1] - pts[n - 2]).normalized();
    const auto c = std::uint32_t(m.positions.size());
    m.positions.push_back(pts[i]);
    m.normals.push_back(t);
    for (int k = 0; k <= seg; ++k) {
      m.positions.push_back(m.positions[std::size_t(i) * row + std::size_t(k)]);
      m.normals.push_back(t);
    }
    for (std::uint32_t k = 0; k < std::uint32_t(seg); ++k) m.indices.insert(m.indices.end(), {c, c + 1 + k, c + 2 + k});
  }
  return m;
}

}  // namespace tvsim
