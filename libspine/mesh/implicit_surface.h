#pragma once
// Closed triangle meshes from implicit functions: the zero level set of a
// scalar field sampled on a regular grid, extracted by marching tetrahedra.

#include <functional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mesh/triangle_mesh.h"

namespace spine {

/// A scalar field of a point (m), negative inside the solid, positive
/// outside, roughly a signed distance (m) near the surface.
using ImplicitField = std::function<double(const Eigen::Vector3d& p_m)>;

/// The surface {field = 0} inside `box_m`, sampled every `spacing_m`.
///
/// Each grid cube is split into six tetrahedra along its main diagonal
/// (Freudenthal-Kuhn), which triangulates space consistently; the field is
/// interpolated linearly on each tetrahedron. Samples with field >= 0 count
/// as outside, and the grid (centred on the box) is padded by at least one
/// cell whose samples are forced outside. The result is therefore always closed, manifold and
/// outward oriented (normals toward increasing field), possibly with several components, and has no
/// degenerate face: vertices on a grid edge are kept at least kIsoVertexMargin of the edge from its
/// ends (moving them by at most that fraction of a cell). Deterministic.
/// @throws std::invalid_argument for a non-positive spacing, an empty box or
/// a grid beyond 2^28 samples.
TriangleMesh ExtractIsoSurface(const ImplicitField& field, const Eigen::AlignedBox3d& box_m,
                               double spacing_m);

/// Fraction of a grid edge kept between an iso-vertex and the edge's ends.
inline constexpr double kIsoVertexMargin = 1e-3;

}  // namespace spine
