#include "mesh/template_comparison.h"

#include <filesystem>

#include "mesh/mesh_io.h"

namespace spine {
namespace {

// Every vertex, or a deterministic subset (every k-th) of about max_points.
Eigen::Matrix3Xd Subsample(const Eigen::Matrix3Xd& points, int max_points) {
  const Eigen::Index n = points.cols();
  if (max_points <= 0 || n <= max_points) return points;
  const Eigen::Index stride = (n + max_points - 1) / max_points;
  Eigen::Matrix3Xd out(3, (n + stride - 1) / stride);
  for (Eigen::Index i = 0, j = 0; i < n; i += stride, ++j) out.col(j) = points.col(i);
  return out;
}

}  // namespace

bool TemplateComparisonOptions::IsValid(std::string* error) const {
  if (!alignment.IsValid(error) || !template_mesh.IsValid(error)) return false;
  if (max_distance_points < 0) {
    if (error) *error = "max_distance_points must be >= 0";
    return false;
  }
  return true;
}

TemplateComparison CompareTemplateWithSurface(Level level, const VertebraDimensions& d,
                                              const TriangleMesh& target,
                                              const TemplateComparisonOptions& options) {
  TemplateComparison c;
  c.level = level;
  std::string error;
  if (!options.IsValid(&error)) {
    c.message = "invalid options: " + error;
    return c;
  }
  const TriangleMesh source = GenerateVertebraTemplate(level, d, options.template_mesh);
  const AlignmentResult fit = AlignSimilarity(source, target, options.alignment);
  c.status = fit.status;
  c.message = fit.message;
  c.template_vertices = source.NumVertices();
  c.target_vertices = target.NumVertices();
  if (!fit.IsUsable()) return c;
  c.scale = fit.T_target_source.scale;
  c.iterations = fit.iterations;
  c.alignment_rms_m = fit.rms_m;
  c.T_target_V = fit.T_target_source;
  const TriangleMesh aligned = Transformed(source, fit.T_target_source);
  c.template_to_target = CalcPointToSurfaceDistances(
                             Subsample(aligned.vertices_m, options.max_distance_points), target)
                             .stats;
  c.target_to_template = CalcPointToSurfaceDistances(
                             Subsample(target.vertices_m, options.max_distance_points), aligned)
                             .stats;
  return c;
}

std::vector<TemplateComparison> CompareTemplatesWithSurfaces(
    const MorphometryTable& morphometry, const std::vector<std::pair<Level, TriangleMesh>>& targets,
    const TemplateComparisonOptions& options) {
  std::vector<TemplateComparison> rows;
  rows.reserve(targets.size());
  for (const auto& [level, mesh] : targets) {
    rows.push_back(CompareTemplateWithSurface(level, morphometry[level], mesh, options));
  }
  return rows;
}

std::vector<std::pair<Level, TriangleMesh>> ReadLevelMeshes(const std::string& dir,
                                                            const std::string& prefix,
                                                            const std::string& suffix,
                                                            double length_unit_m) {
  std::vector<std::pair<Level, TriangleMesh>> meshes;
  for (Level level = 0; level < kNumVertebrae; ++level) {
    const std::filesystem::path path =
        std::filesystem::path(dir) / (prefix + LevelName(level) + suffix);
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) continue;
    meshes.emplace_back(level, ReadMesh(path.string(), length_unit_m));
  }
  return meshes;
}

}  // namespace spine
