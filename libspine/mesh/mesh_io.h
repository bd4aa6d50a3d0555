#pragma once
// Mesh files: PLY, OBJ and STL (binary and ASCII) read through assimp;
// binary STL, ASCII PLY and OBJ written by libspine (deterministic bytes).
//
// None of these formats carries a length unit. The caller states it:
// `length_unit_m` is the length of one file unit in metres (1e-3 for files in
// millimetres, the usual unit of CT and CAD meshes; 1 for metres). The
// returned mesh is always in metres.

#include <string>

#include "mesh/triangle_mesh.h"

namespace spine {

/// Reads a triangle mesh from a PLY, OBJ or STL file (format from the file's
/// contents and extension, as assimp detects it). Polygons are triangulated,
/// every mesh of the file is merged, vertices at identical positions are
/// joined (so an STL's facet soup becomes an indexed mesh), and faces that
/// collapse to a repeated index or to zero area (IsDegenerateTriangle) are
/// dropped: the mesh returned passes TriangleMesh::IsValid. Coordinates are
/// read in single precision (assimp's float build): about 1e-7 relative.
/// @throws InputError naming the file if it cannot be read, holds no faces,
/// a face index beyond its vertices, a coordinate beyond single precision, a
/// PLY header without end_header, a non-triangular face after triangulation
/// (points, lines), or length_unit_m is not a positive finite number.
TriangleMesh ReadMesh(const std::string& path, double length_unit_m);

enum class MeshFileFormat { kStlBinary, kPlyAscii, kObj };

/// Writes `mesh` in `format`, coordinates divided by length_unit_m (file
/// units), with a header or comment line naming that unit. Same mesh, same
/// bytes. STL stores single-precision floats; PLY and OBJ the shortest
/// decimal that reads back to the same double.
/// @throws std::invalid_argument for an invalid mesh or unit,
/// std::runtime_error if the file cannot be written.
void WriteMesh(const TriangleMesh& mesh, const std::string& path, MeshFileFormat format,
               double length_unit_m);

/// The format of a file name ending in .stl, .ply or .obj (any case).
/// @throws std::invalid_argument for another extension.
MeshFileFormat MeshFileFormatFromPath(const std::string& path);

/// Whether a mesh's size is plausible for what it should represent.
enum class MeshSizeVerdict {
  kPlausible,          ///< bounding-box diagonal within the expected range
  kLikelyMillimetres,  ///< about 1000 times too large: a file in mm read as metres
  kLikelyMetres,       ///< about 1000 times too small: a file in metres read as mm
  kImplausible,        ///< outside the range, and not by a factor of about 1000
};

struct MeshSizeCheck {
  MeshSizeVerdict verdict = MeshSizeVerdict::kImplausible;
  double diagonal_m = 0.0;  ///< bounding-box diagonal of the mesh as read
  /// Factor that brings the mesh into the range (1e-3, 1e3, or 1 if plausible
  /// or no factor of 1000 fits).
  double suggested_factor = 1.0;
  std::string message;
};

/// Compares the bounding-box diagonal of `mesh` with [min_diagonal_m,
/// max_diagonal_m] (e.g. 0.03..0.2 m for a vertebra) and flags a mesh whose
/// diagonal is off by a factor of about 1000 (the range times 1000 or divided
/// by 1000), the usual symptom of a wrong length_unit_m.
/// @throws std::invalid_argument unless 0 < min_diagonal_m <= max_diagonal_m.
MeshSizeCheck CheckMeshSize(const TriangleMesh& mesh, double min_diagonal_m, double max_diagonal_m);

}  // namespace spine
