// spine-avatar PATIENT_DIR --out OUT_DIR [--snapshot]
// Builds the patient's avatar (2023 multimodal paper, sections 2.2-2.3):
// RANSAC registration of the scan markers onto the X-ray markers, the scan
// skin in the X-ray frame, nearest-face marker transfer, skin rig, pose
// correction x' (equation 1) and the corrected skin bound at the reference
// pose. Writes avatar.json for spine-ik. See docs/avatar.md.
#include <CLI/CLI.hpp>

#include <sstream>

#include <filesystem>
#include <iostream>

#include "anatomy/vertebral_frame.h"
#include "core/error.h"
#include "core/output_dir.h"
#include "core/units.h"
#include "core/version.h"
#include "ik/avatar_builder.h"
#include "ik/shape_fit.h"
#include "io/avatar_file.h"
#include "io/ik_report.h"
#include "io/patient_json.h"
#include "io/tables.h"
#include "mesh/mesh_io.h"
#include "rendering/plot.h"
#include "rendering/png_writer.h"
#include "tool_common.h"

namespace {

/// The scan PLY of a patient folder is in millimetres (docs/formats.md).
constexpr double kScanLengthUnit_m = 1e-3;

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Build a patient's avatar from the X-ray reconstruction, the back-surface scan and the "
      "radio-opaque markers (registration, skin rig, pose correction)."};
  app.set_version_flag("--version", spine::Version());
  std::string patient_dir, out_dir;
  std::string stiffness_path = spine::DefaultAvatarStiffnessPath();
  double lambda = spine::MarkerIkOptions().lambda_m2_per_J;
  double inlier_threshold_mm =
      spine::units::MToMm(spine::MarkerRegistrationOptions().inlier_threshold_m);
  bool snapshot = false;
  bool no_correction = false;
  app.add_option("patient", patient_dir,
                 "Patient folder (patient.json, scan/back_surface_S.ply, scan/markers.json)")
      ->required();
  app.add_option("--out", out_dir, "Output folder (written whole or not at all)")->required();
  app.add_option("--stiffness", stiffness_path,
                 "Avatar joint stiffness CSV (Table 1 of the 2023 paper)");
  app.add_option("--lambda", lambda, "IK regularisation weight lambda, m^2/J (default 1e-5)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--inlier-threshold", inlier_threshold_mm,
                 "RANSAC inlier residual bound, mm (default 10)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--no-correction", no_correction,
               "Bind the rigidly registered skin, not the pose-corrected one (ablation)");
  app.add_flag("--snapshot", snapshot,
               "Also write marker_errors.png (per-marker error before/after correction)");
  double mesh_spacing_mm = 3.0;
  app.add_option("--mesh-spacing", mesh_spacing_mm,
                 "Sampling step of the patient-specific vertebra meshes, mm")
      ->check(CLI::Range(0.5, 5.0));
  if (const auto exit_code = spine::tools::ParseCommandLine(app, argc, argv)) return *exit_code;
  return spine::tools::RunTool("spine-avatar", [&]() {
    namespace fs = std::filesystem;
    fs::path dir(patient_dir);
    if (fs::is_regular_file(dir)) dir = dir.parent_path();
    const spine::Patient patient = spine::ReadPatient(dir.string());
    const spine::AvatarStiffnessTable stiffness = spine::LoadAvatarStiffnessTable(stiffness_path);
    const std::string scan_path = (dir / "scan" / "back_surface_S.ply").string();
    const spine::TriangleMesh skin_S = spine::ReadMesh(scan_path, kScanLengthUnit_m);
    spine::CheckSkinScan(skin_S, scan_path);
    const spine::ScanMarkerSet markers =
        spine::ReadScanMarkers((dir / "scan" / "markers.json").string());

    spine::AvatarBuildOptions options;
    options.correction_ik.lambda_m2_per_J = lambda;
    options.bind_corrected_skin = !no_correction;
    options.registration.inlier_threshold_m = spine::units::MmToM(inlier_threshold_mm);
    const spine::AvatarBuildResult result =
        spine::BuildAvatar(patient, stiffness, skin_S, markers, options);
    if (!result.ok()) {
      std::cerr << "spine-avatar: failed: " << spine::AvatarBuildStatusName(result.status) << ": "
                << result.message << "\n";
      return spine::tools::kExitFailure;
    }

    spine::AvatarFile avatar;
    avatar.patient_id = patient.id;
    avatar.patient_path = fs::absolute(dir).lexically_normal().string();
    avatar.stiffness_path = fs::absolute(stiffness_path).lexically_normal().string();
    avatar.avatar_options = options.avatar;
    avatar.markers = result.avatar_markers;
    avatar.ik_options = spine::MarkerIkOptions();
    avatar.ik_options.lambda_m2_per_J = lambda;

    spine::OutputDirectory out(out_dir);
    out.WriteFile("avatar.json", spine::AvatarFileToJson(avatar, spine::Version()));
    out.WriteFile("result.json", spine::AvatarBuildToJson(result, patient.id, spine::Version()));
    out.WriteFile("markers.csv", spine::AvatarMarkerErrorsToCsv(result));
    // Shape step: the template vertebrae placed and scaled onto the
    // patient's reconstruction, written in the X-ray frame G (mm).
    spine::TemplateMeshOptions mesh_options;
    mesh_options.grid_spacing_m = spine::units::MmToM(mesh_spacing_mm);
    const spine::ShapeFitResult shapes = spine::FitVertebraTemplates(
        patient, spine::LoadMorphometryTable(spine::DefaultMorphometryPath()), mesh_options);
    std::filesystem::create_directory(out.PathOf("meshes"));
    std::ostringstream shape_csv;
    shape_csv << "vertebra,scale,landmark_rms_mm\n";
    for (spine::Level v = 0; v < spine::kNumVertebrae; ++v) {
      const spine::TriangleMesh mesh_G =
          spine::Transformed(shapes.meshes_V[v], spine::CalcVertebralFrame(patient.vertebrae[v]));
      spine::WriteMesh(mesh_G, out.PathOf("meshes/" + spine::LevelName(v) + ".stl"),
                       spine::MeshFileFormat::kStlBinary, 1e-3);
      shape_csv << spine::LevelName(v) << ',' << shapes.scale[v] << ','
                << spine::units::MToMm(shapes.landmark_rms_m[v]) << '\n';
    }
    out.WriteFile("meshes/shape_fit.csv", shape_csv.str());
    spine::WriteMesh(result.skin_corrected_G, out.PathOf("skin_G.ply"),
                     spine::MeshFileFormat::kPlyAscii, kScanLengthUnit_m);
    if (snapshot) {
      spine::GroupedBarChart chart;
      chart.title = "MARKER DISTANCE ERROR, " + patient.id;
      chart.y_label = "mm";
      spine::BarSeries before{"RIGID (RANSAC)", {}, spine::colours::kSeries[0]};
      spine::BarSeries after{"POSE CORRECTED", {}, spine::colours::kSeries[1]};
      for (const spine::AvatarMarkerError& e : result.markers) {
        chart.categories.push_back(e.name);
        before.values.push_back(spine::units::MToMm(e.before_m));
        after.values.push_back(spine::units::MToMm(e.after_m));
      }
      chart.series = {before, after};
      spine::PlotOptions plot;
      plot.width_px = 1400;
      const spine::PlotResult png = spine::PlotGroupedBars(chart, plot);
      if (!png.ok()) throw std::runtime_error("marker error plot: " + png.message);
      out.WriteFile("marker_errors.png", spine::EncodePng(png.image));
    }
    out.Commit();
    std::cerr << "spine-avatar: " << patient.id << ": registration "
              << result.registration.inlier_names.size() << " of " << result.markers.size()
              << " inliers (RMS " << spine::units::MToMm(result.registration.inlier_rms_m)
              << " mm); marker error " << spine::units::MToMm(result.mean_before_m) << " mm -> "
              << spine::units::MToMm(result.mean_after_m) << " mm\n";
    return spine::tools::kExitOk;
  });
}
