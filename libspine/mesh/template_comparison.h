#pragma once
// Shape error of the template vertebrae against real vertebra surfaces (e.g.
// segmented CT): similarity-align each template onto the surface, then
// measure the point-to-surface distances both ways.

#include <string>
#include <utility>
#include <vector>

#include "anatomy/level.h"
#include "anatomy/morphometry.h"
#include "mesh/point_to_surface.h"
#include "mesh/similarity_alignment.h"
#include "mesh/triangle_mesh.h"
#include "mesh/vertebra_template.h"

namespace spine {

inline TemplateMeshOptions CoarseTemplateMesh() {
  TemplateMeshOptions options;
  options.grid_spacing_m = 1.5e-3;
  return options;
}

struct TemplateComparisonOptions {
  /// Registration of the template (source) onto the surface (target);
  /// scale allowed by default: the template has mean adult dimensions.
  AlignmentOptions alignment;
  /// The template's sampling: 1.5 mm by default, coarser than the
  /// generator's 1 mm (the faces' sag on the thinnest processes stays below
  /// 0.35 mm, a tenth of the measured errors) for 2.3 times fewer faces.
  TemplateMeshOptions template_mesh = CoarseTemplateMesh();
  /// Vertices used per direction for the reported distances (seeded random
  /// subset, 0 = every vertex).
  int max_distance_points = 0;

  bool IsValid(std::string* error) const;
};

/// One level's result. Distances in the target's frame and units (m).
struct TemplateComparison {
  Level level = 0;
  AlignmentStatus status = AlignmentStatus::kInvalidInput;
  std::string message;
  double scale = 0.0;  ///< fitted template scale (target size / template size)
  int iterations = 0;
  double alignment_rms_m = 0.0;      ///< ICP's RMS correspondence distance
  DistanceStats template_to_target;  ///< aligned template vertices -> target surface
  DistanceStats target_to_template;  ///< target vertices -> aligned template surface
  int template_vertices = 0;
  int target_vertices = 0;
  SimilarityTransform T_target_V;  ///< maps the template's frame V onto the target
};

/// Aligns the template of `level` (dimensions `d`, DefaultVertebraShape)
/// onto `target` and measures both distance directions.
TemplateComparison CompareTemplateWithSurface(Level level, const VertebraDimensions& d,
                                              const TriangleMesh& target,
                                              const TemplateComparisonOptions& options);

/// The same for every (level, surface) pair, in the given order.
std::vector<TemplateComparison> CompareTemplatesWithSurfaces(
    const MorphometryTable& morphometry, const std::vector<std::pair<Level, TriangleMesh>>& targets,
    const TemplateComparisonOptions& options);

/// Reads DIR/PREFIX<level name>SUFFIX (e.g. "verse004_" + "L1" + ".stl") for
/// every level whose file exists, in level order T1..L5, with length_unit_m
/// as in ReadMesh. @throws InputError from ReadMesh.
std::vector<std::pair<Level, TriangleMesh>> ReadLevelMeshes(const std::string& dir,
                                                            const std::string& prefix,
                                                            const std::string& suffix,
                                                            double length_unit_m);

}  // namespace spine
