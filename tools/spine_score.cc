// spine-score PREDICTION --reference RECONSTRUCTION --out OUT_DIR
// Accuracy of predicted vertebra poses against reference ones (Tables 2 and
// 3 of the 2023 multimodal paper): positions, orientations, shape.
#include <CLI/CLI.hpp>

#include <array>
#include <iostream>

#include "core/error.h"
#include "core/output_dir.h"
#include "core/units.h"
#include "core/version.h"
#include "io/score_report.h"
#include "io/tables.h"
#include "mesh/vertebra_template.h"
#include "metrics/vertebra_errors.h"
#include "rendering/snapshots.h"
#include "tool_common.h"

int main(int argc, char** argv) {
  CLI::App app{
      "Score predicted vertebra poses against a reference (positions, ISB orientations, "
      "point-to-surface distances), as Tables 2 and 3 of the 2023 multimodal paper."};
  app.set_version_flag("--version", spine::Version());
  std::string prediction_path, reference_path, out_dir, side;
  std::string morphometry_path = spine::DefaultMorphometryPath();
  double mesh_spacing_mm = 1.0;
  bool no_shape = false;
  app.add_option(
         "prediction", prediction_path,
         "Predicted poses: a spine-bend result folder (or its result.json), or a phantom truth")
      ->required();
  app.add_option("--reference", reference_path,
                 "Reference poses: a phantom patient folder (truth/truth.json), truth.json, or a "
                 "spine-bend result")
      ->required();
  app.add_option("--out", out_dir, "Output folder (written whole or not at all)")->required();
  app.add_option("--side", side,
                 "Bending side (default: the prediction's, for a spine-bend result)")
      ->check(CLI::IsMember({"left", "right"}));
  app.add_option("--morphometry", morphometry_path,
                 "Vertebral dimensions CSV for the template meshes");
  app.add_option("--mesh-spacing", mesh_spacing_mm, "Template mesh sampling step, mm (default 1)")
      ->check(CLI::Range(0.25, 5.0));
  app.add_flag("--no-shape", no_shape, "Skip the template meshes' point-to-surface distances");
  bool snapshot = false;
  app.add_flag("--snapshot", snapshot,
               "Also write positions.png (predicted vs reference, coronal and sagittal)");
  if (const auto exit_code = spine::tools::ParseCommandLine(app, argc, argv)) return *exit_code;
  return spine::tools::RunTool("spine-score", [&]() {
    const spine::ScorePoses prediction = spine::ReadScorePoses(prediction_path, side);
    const spine::ScorePoses reference = spine::ReadScorePoses(reference_path, prediction.side);
    const spine::MorphometryTable morphometry = spine::LoadMorphometryTable(morphometry_path);
    spine::TemplateMeshOptions mesh_options;
    mesh_options.grid_spacing_m = spine::units::MmToM(mesh_spacing_mm);
    std::array<spine::TriangleMesh, spine::kNumVertebrae> meshes_V;
    for (spine::Level v = 0; v < spine::kNumVertebrae; ++v) {
      meshes_V[v] = spine::GenerateVertebraTemplate(v, morphometry[v], mesh_options);
    }
    spine::SpineScoreOptions options;
    options.point_to_surface = !no_shape;
    const spine::SpineScore score =
        spine::ScoreSpinePose(prediction.pose, reference.pose, meshes_V, options);
    if (score.status != spine::ScoreStatus::kOk) {
      std::cerr << "spine-score: failed: " << score.message << "\n";
      return spine::tools::kExitFailure;
    }
    spine::OutputDirectory out(out_dir);
    out.WriteFile("score.json", spine::ScoreToJson(score, prediction, reference, spine::Version()));
    out.WriteFile("vertebrae.csv", spine::ScoreToCsv(score));
    out.WriteFile("table.md", spine::ScoreToMarkdown(score, prediction, reference));
    if (snapshot) {
      for (const auto& png :
           spine::RenderPositionPlots(prediction.pose, reference.pose, "PREDICTED", "REFERENCE")) {
        out.WriteFile(png.file_name, png.png);
      }
    }
    out.Commit();
    const spine::ScoreTableRow& all = score.table.back();
    std::cerr << "spine-score: " << prediction.side << ": 3D "
              << spine::units::MToMm(all.cells[0].mae) << " mm, coronal "
              << spine::units::RadToDeg(all.cells[4].mae) << " deg, sagittal "
              << spine::units::RadToDeg(all.cells[5].mae) << " deg, axial "
              << spine::units::RadToDeg(all.cells[6].mae) << " deg\n";
    return spine::tools::kExitOk;
  });
}
