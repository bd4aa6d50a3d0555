#pragma once
// Simple closed and open triangle meshes for proxies, markers and test
// scenes, m. Faces wind counterclockwise seen from outside.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "rendering/scene.h"

namespace spine {

/// A closed elliptic cylinder centred at the origin, axis Z: semi-axes
/// `semi_x_m` along X and `semi_y_m` along Y, `height_m` along Z, `segments`
/// >= 3 around. Side and caps have separate vertices (smooth side, flat caps).
SceneMesh MakeEllipticCylinder(double semi_x_m, double semi_y_m, double height_m, int segments);

/// A closed box centred at the origin with the given half extents, m.
SceneMesh MakeBox(const Eigen::Vector3d& half_extents_m);

/// A closed UV sphere: `slices` >= 3 around Z, `stacks` >= 2 pole to pole.
SceneMesh MakeSphereMesh(const Eigen::Vector3d& centre_m, double radius_m, int slices, int stacks);

/// An open section of the cylinder of radius `radius_m` about Z, between the
/// angles `angle_begin_rad` and `angle_end_rad` (from +X toward +Y) and
/// heights z_min_m..z_max_m, as n_around x n_up quads (2 triangles each);
/// normals point away from the axis.
SceneMesh MakeCylinderSection(double radius_m, double angle_begin_rad, double angle_end_rad,
                              double z_min_m, double z_max_m, int n_around, int n_up);

/// A box of square cross-section `thickness_m` from `a_m` to `b_m`.
SceneMesh MakeBeam(const Eigen::Vector3d& a_m, const Eigen::Vector3d& b_m, double thickness_m);

/// A triangular plate (prism) on the triangle p0 p1 p2, `thickness_m` thick.
SceneMesh MakeTriangularPlate(const Eigen::Vector3d& p0_m, const Eigen::Vector3d& p1_m,
                              const Eigen::Vector3d& p2_m, double thickness_m);

/// Moves every vertex: v <- X * v.
void TransformMesh(const Eigen::Isometry3d& X, SceneMesh* mesh);

/// Appends the vertices and faces of `part` to `*mesh` (keeps mesh's colour).
void AppendMesh(const SceneMesh& part, SceneMesh* mesh);

}  // namespace spine
