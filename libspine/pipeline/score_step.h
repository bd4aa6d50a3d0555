#pragma once
// The scoring pipeline step: accuracy of predicted vertebra poses against a
// reference, in the layout of Tables 2 and 3 of the 2023 multimodal paper
// (positions, ISB orientations, point-to-surface distances of template
// meshes). spine-score and spine-batch call it.

#include <array>
#include <optional>
#include <string>

#include "anatomy/level.h"
#include "core/output_policy.h"
#include "io/score_report.h"
#include "mesh/triangle_mesh.h"
#include "metrics/vertebra_errors.h"

namespace spine {

struct ScoreStepOptions {
  /// "left" or "right"; empty: the prediction's side (a spine-bend result).
  std::string side;
  /// Vertebral dimensions CSV for the template meshes; empty: share/anatomy.
  std::string morphometry_path;
  double mesh_spacing_m = 1e-3;  ///< template mesh sampling step
  bool point_to_surface = true;  ///< off skips the meshes' distances
  bool snapshot = false;         ///< also write positions.png
  /// For an IK prediction: the trial frame number to score; none: the
  /// solved frame whose bending amplitude is closest to the film's.
  std::optional<int> ik_frame;
};

struct ScoreStepResult {
  ScorePoses prediction;
  ScorePoses reference;
  SpineScore score;  ///< nothing is written unless score.status is kOk
};

/// The template vertebra meshes a score places by both poses (in each
/// vertebra's frame V, m), made once for several scores of one patient.
struct ScoreTemplates {
  std::string morphometry_path;  ///< the dimensions they were made from
  std::array<TriangleMesh, kNumVertebrae> meshes_V;
  std::array<Eigen::Vector3d, kNumVertebrae> com_V;  ///< their centres of mass, V, m
};

/// Generates the templates from options.morphometry_path (empty: the
/// default table) at options.mesh_spacing_m.
/// @throws InputError for a bad morphometry table; std::invalid_argument
/// if a template is not a closed solid.
ScoreTemplates MakeScoreTemplates(const ScoreStepOptions& options);

/// Reads both poses (see ReadScorePoses), scores them and writes
/// OUT/score.json, vertebrae.csv, table.md (and positions.png with
/// `snapshot`). @throws InputError naming the file, field and value, or
/// why `out_dir` may not be written under `policy`.
ScoreStepResult RunScoreStep(const std::string& prediction_path, const std::string& reference_path,
                             const ScoreStepOptions& options, const std::string& out_dir,
                             const OutputPolicy& policy);

/// The same with templates made beforehand by MakeScoreTemplates(options)
/// (options.morphometry_path and mesh_spacing_m are not read again).
ScoreStepResult RunScoreStep(const std::string& prediction_path, const std::string& reference_path,
                             const ScoreStepOptions& options, const ScoreTemplates& templates,
                             const std::string& out_dir, const OutputPolicy& policy);

}  // namespace spine
