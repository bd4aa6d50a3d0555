// spine-score PREDICTION --reference RECONSTRUCTION --out OUT_DIR
// Accuracy of predicted vertebra poses against reference ones (Tables 2 and
// 3 of the 2023 multimodal paper): positions, orientations, shape.
#include <CLI/CLI.hpp>

#include <iostream>

#include "core/units.h"
#include "core/version.h"
#include "pipeline/score_step.h"
#include "tool_common.h"

int main(int argc, char** argv) {
  namespace units = spine::units;
  CLI::App app{
      "Score predicted vertebra poses against a reference (positions, ISB orientations, "
      "point-to-surface distances), as Tables 2 and 3 of the 2023 multimodal paper."};
  std::string prediction_path, reference_path, out_dir;
  spine::ScoreStepOptions options;
  double mesh_spacing_mm = 1.0;
  bool no_shape = false;
  app.add_option(
         "prediction", prediction_path,
         "Predicted poses: a spine-bend result folder (or its result.json), a spine-ik output "
         "(one frame of it), or a phantom truth")
      ->required();
  app.add_option("--reference", reference_path,
                 "Reference poses: a patient's bending/<side>_reconstruction.csv, a phantom "
                 "patient folder (truth/truth.json), truth.json, or a spine-bend result")
      ->required();
  app.add_option("--out", out_dir, "Output folder (written whole or not at all)")->required();
  app.add_option("--side", options.side,
                 "Bending side (default: the prediction's, for a spine-bend result)")
      ->check(CLI::IsMember({"left", "right"}));
  app.add_option("--frame", options.ik_frame,
                 "For a spine-ik prediction: the trial frame number to score (default: the solved "
                 "frame whose amplitude is closest to the film's)");
  app.add_option("--morphometry", options.morphometry_path,
                 "Vertebral dimensions CSV for the template meshes");
  app.add_option("--mesh-spacing", mesh_spacing_mm, "Template mesh sampling step, mm (default 1)")
      ->check(CLI::Range(0.25, 5.0));
  app.add_flag("--no-shape", no_shape, "Skip the template meshes' point-to-surface distances");
  app.add_flag("--snapshot", options.snapshot,
               "Also write positions.png (predicted vs reference, coronal and sagittal)");
  spine::OutputPolicy policy;
  policy.tool = "spine-score";
  spine::tools::AddOverwriteFlag(app, &policy.overwrite);
  if (const auto exit_code = spine::tools::ParseCommandLine(app, argc, argv)) return *exit_code;
  return spine::tools::RunTool("spine-score", [&]() {
    options.mesh_spacing_m = units::MmToM(mesh_spacing_mm);
    options.point_to_surface = !no_shape;
    const spine::ScoreStepResult step =
        spine::RunScoreStep(prediction_path, reference_path, options, out_dir, policy);
    if (step.score.status != spine::ScoreStatus::kOk) {
      std::cerr << "spine-score: failed: " << step.score.message << "\n";
      return spine::tools::kExitFailure;
    }
    const spine::ScoreTableRow& all = step.score.table.back();
    std::cerr << "spine-score: " << step.prediction.side << ": 3D "
              << units::MToMm(all.cells[0].mae) << " mm, coronal "
              << units::RadToDeg(all.cells[4].mae) << " deg, sagittal "
              << units::RadToDeg(all.cells[5].mae) << " deg, axial "
              << units::RadToDeg(all.cells[6].mae) << " deg\n";
    return spine::tools::kExitOk;
  });
}
