// Geometry of what the physics holds, for drawing: the free surface of a liquid in a tank
// or cup, and meshes for open cups and liquid jets.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "engine/render/mesh.h"

namespace tvsim {

// A container in its own frame: a sphere of radius R centred at the origin, or a
// cylinder of radius R and length L along z centred at the origin.
struct ContainerShape {
  bool cylinder = false;
  double radius = 0.0, length = 0.0;
};

// Fraction of the container's volume where up . x <= s (up: unit, container frame).
// Sphere: the cap V = pi h^2 (3R - h) / 3 with h = s + R. Cylinder: the integral over
// the axis of the circular segment below the plane, A(d) = R^2 acos(-d/R) + d sqrt(R^2 - d^2)
// (d: signed distance of the cut from the axis), 400 slices (exact when up is along the
// axis: the fill is then linear in s).
double volume_fraction_below(const ContainerShape& c, const Eigen::Vector3d& up, double s);

// The level s with volume_fraction_below(c, up, s) = fill, fill in [0, 1] (bisection to
// 1e-12 of the container's size).
double liquid_level(const ContainerShape& c, const Eigen::Vector3d& up, double fill);

// A cylinder along z centred at the origin without its top disk (a cup).
TriMesh make_open_cylinder(float radius, float length, int segments = 32);

// A tube along a polyline with a radius at each point, closed at both ends.
TriMesh make_tube(const std::vector<Eigen::Vector3f>& points, const std::vector<float>& radii, int segments = 12);

}  // namespace tvsim
