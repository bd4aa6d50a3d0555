#pragma once
// The scoring pipeline step: accuracy of predicted vertebra poses against a
// reference, in the layout of Tables 2 and 3 of the 2023 multimodal paper
// (positions, ISB orientations, point-to-surface distances of template
// meshes). spine-score and spine-batch call it.

#include <optional>
#include <string>

#include "core/output_policy.h"
#include "io/score_report.h"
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

/// Reads both poses (see ReadScorePoses), scores them and writes
/// OUT/score.json, vertebrae.csv, table.md (and positions.png with
/// `snapshot`). @throws InputError naming the file, field and value, or
/// why `out_dir` may not be written under `policy`.
ScoreStepResult RunScoreStep(const std::string& prediction_path, const std::string& reference_path,
                             const ScoreStepOptions& options, const std::string& out_dir,
                             const OutputPolicy& policy);

}  // namespace spine
