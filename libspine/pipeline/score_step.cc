#include "pipeline/score_step.h"

#include <array>

#include "core/output_dir.h"
#include "core/version.h"
#include "io/tables.h"
#include "mesh/vertebra_template.h"
#include "rendering/snapshots.h"

namespace spine {

ScoreStepResult RunScoreStep(const std::string& prediction_path, const std::string& reference_path,
                             const ScoreStepOptions& options, const std::string& out_dir,
                             const OutputPolicy& policy) {
  const std::string morphometry_path =
      options.morphometry_path.empty() ? DefaultMorphometryPath() : options.morphometry_path;
  OutputDirectory out(out_dir,
                      policy.WithInputs({prediction_path, reference_path, morphometry_path}));
  ScoreStepResult step;
  step.prediction = ReadScorePoses(prediction_path, options.side);
  step.reference = ReadScorePoses(reference_path, step.prediction.side);
  const MorphometryTable morphometry = LoadMorphometryTable(morphometry_path);
  TemplateMeshOptions mesh_options;
  mesh_options.grid_spacing_m = options.mesh_spacing_m;
  std::array<TriangleMesh, kNumVertebrae> meshes_V;
  for (Level v = 0; v < kNumVertebrae; ++v) {
    meshes_V[v] = GenerateVertebraTemplate(v, morphometry[v], mesh_options);
  }
  SpineScoreOptions score_options;
  score_options.point_to_surface = options.point_to_surface;
  step.score = ScoreSpinePose(step.prediction.pose, step.reference.pose, meshes_V, score_options);
  if (step.score.status != ScoreStatus::kOk) return step;
  out.WriteFile("score.json", ScoreToJson(step.score, step.prediction, step.reference, Version()));
  out.WriteFile("vertebrae.csv", ScoreToCsv(step.score));
  out.WriteFile("table.md", ScoreToMarkdown(step.score, step.prediction, step.reference));
  if (options.snapshot) {
    for (const NamedPng& png :
         RenderPositionPlots(step.prediction.pose, step.reference.pose, "PREDICTED", "REFERENCE")) {
      out.WriteFile(png.file_name, png.png);
    }
  }
  out.Commit();
  return step;
}

}  // namespace spine
