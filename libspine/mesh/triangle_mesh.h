#pragma once
// A triangle surface mesh: vertices in metres, faces as vertex-index triples,
// with validation, topology checks and the integrals of the enclosed solid.

#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mesh/similarity_transform.h"

namespace spine {

/// Triangle mesh, a value type. Vertex coordinates in metres in whatever
/// frame the producer states (a template in its vertebral frame V, a CT mesh
/// in the scanner frame). Face (i, j, k) is oriented counter-clockwise seen
/// from outside: its normal (v_j - v_i) x (v_k - v_i) points out of the solid.
struct TriangleMesh {
  Eigen::Matrix3Xd vertices_m;  ///< one column per vertex, m
  Eigen::Matrix3Xi faces;       ///< one column per triangle, indices into vertices_m

  int NumVertices() const { return static_cast<int>(vertices_m.cols()); }
  int NumFaces() const { return static_cast<int>(faces.cols()); }

  /// True if every coordinate is finite, every index is in range and no face
  /// is degenerate (a repeated index, or an area below kDegenerateAreaRatio
  /// times its longest edge squared). Otherwise false, with the first
  /// problem in *error (if not null).
  bool IsValid(std::string* error) const;
};

/// A face whose area is below this fraction of its longest edge squared is
/// degenerate: an equilateral triangle has sqrt(3)/4 = 0.43, so 1e-12 only
/// catches collinear (needle or cap) faces, never a merely thin one.
inline constexpr double kDegenerateAreaRatio = 1e-12;

/// Whether the triangle (a, b, c) is degenerate by kDegenerateAreaRatio
/// (also when a coordinate is not finite).
bool IsDegenerateTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                          const Eigen::Vector3d& c);

/// Edge and vertex topology of a mesh (IsValid assumed).
struct MeshTopology {
  int num_edges = 0;              ///< distinct undirected edges
  int boundary_edges = 0;         ///< edges used by one face
  int non_manifold_edges = 0;     ///< edges used by three or more faces
  int non_manifold_vertices = 0;  ///< vertices whose faces form more than one fan
  int isolated_vertices = 0;      ///< vertices used by no face
  int misoriented_edges = 0;      ///< two-face edges traversed in the same direction
  int num_components = 0;         ///< edge-connected components of faces
  int euler_characteristic = 0;   ///< V - E + F over used vertices

  /// Every edge shared by exactly two faces.
  bool IsClosed() const { return num_edges > 0 && boundary_edges == 0 && non_manifold_edges == 0; }
  /// At most two faces per edge and one fan of faces around every vertex.
  bool IsManifold() const { return non_manifold_edges == 0 && non_manifold_vertices == 0; }
  /// Every two-face edge traversed in opposite directions by its faces.
  bool IsConsistentlyOriented() const { return misoriented_edges == 0; }
  /// Closed, manifold and consistently oriented: the boundary of a solid.
  bool IsClosedOrientedManifold() const {
    return IsClosed() && IsManifold() && IsConsistentlyOriented();
  }
  /// Genus of a closed connected orientable surface, (2 - chi) / 2.
  int Genus() const { return (2 * num_components - euler_characteristic) / 2; }
};

MeshTopology CalcMeshTopology(const TriangleMesh& mesh);

/// Volume enclosed by a closed mesh (divergence theorem), m^3: positive when
/// the faces are oriented outward, negative when they all point inward.
double CalcEnclosedVolume(const TriangleMesh& mesh);

/// Centre of mass of the enclosed solid at uniform density, m, in the mesh's
/// frame. Precondition: closed, oriented mesh with non-zero volume.
Eigen::Vector3d CalcSolidCentroid(const TriangleMesh& mesh);

/// Sum of the face areas, m^2.
double CalcSurfaceArea(const TriangleMesh& mesh);

/// Axis-aligned bounding box of the vertices, m (empty box for no vertices).
Eigen::AlignedBox3d CalcBoundingBox(const TriangleMesh& mesh);

/// Winding number of the closed surface about p (sum of the signed solid
/// angles of the faces over 4 pi): 1 inside an outward-oriented closed mesh,
/// 0 outside, undefined on the surface. Cost O(faces).
double CalcWindingNumber(const TriangleMesh& mesh, const Eigen::Vector3d& p_m);

/// The mesh with vertices mapped by X_AB (vertices given in B, returned in A).
TriangleMesh Transformed(const TriangleMesh& mesh_B, const Eigen::Isometry3d& X_AB);
/// The mesh with vertices mapped by a similarity transform (scale > 0 keeps
/// the orientation of the faces).
TriangleMesh Transformed(const TriangleMesh& mesh_B, const SimilarityTransform& T_AB);

/// Concatenation of two meshes (indices of b shifted), no welding.
TriangleMesh Concatenated(const TriangleMesh& a, const TriangleMesh& b);

}  // namespace spine
