#include "pipeline/avatar_step.h"

#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "anatomy/vertebral_frame.h"
#include "core/error.h"
#include "core/output_dir.h"
#include "core/units.h"
#include "core/version.h"
#include "ik/avatar_stiffness.h"
#include "ik/marker_matching.h"
#include "ik/shape_fit.h"
#include "io/avatar_file.h"
#include "io/ik_report.h"
#include "io/marker_trial_file.h"
#include "io/patient_json.h"
#include "io/tables.h"
#include "mesh/mesh_io.h"
#include "rendering/snapshots.h"

namespace spine {
namespace {

/// The scan PLY of a patient folder is in millimetres (docs/formats.md).
constexpr double kScanLengthUnit_m = 1e-3;
/// Meshes written by the avatar step are in millimetres.
constexpr double kMeshFileUnit_m = 1e-3;

}  // namespace

AvatarStepResult RunAvatarStep(const std::string& patient_dir, const AvatarStepOptions& options,
                               const std::string& out_dir, const OutputPolicy& policy) {
  namespace fs = std::filesystem;
  fs::path dir(patient_dir);
  if (fs::is_regular_file(dir)) dir = dir.parent_path();
  const std::string stiffness_path =
      options.stiffness_path.empty() ? DefaultAvatarStiffnessPath() : options.stiffness_path;
  const std::string morphometry_path = DefaultMorphometryPath();
  OutputDirectory out(out_dir, policy.WithInputs({dir.string(), stiffness_path, morphometry_path}));
  const Patient patient = ReadPatient(dir.string());
  const AvatarStiffnessTable stiffness = LoadAvatarStiffnessTable(stiffness_path);
  const std::string scan_path = (dir / "scan" / "back_surface_S.ply").string();
  const TriangleMesh skin_S = ReadMesh(scan_path, kScanLengthUnit_m);
  CheckSkinScan(skin_S, scan_path);
  const ScanMarkerSet markers = ReadScanMarkers((dir / "scan" / "markers.json").string());

  AvatarBuildOptions build_options;
  build_options.correction_ik.lambda_m2_per_J = options.lambda_m2_per_J;
  build_options.bind_corrected_skin = options.bind_corrected_skin;
  build_options.registration.inlier_threshold_m = options.inlier_threshold_m;
  AvatarStepResult step;
  step.patient_id = patient.id;
  step.build = BuildAvatar(patient, stiffness, skin_S, markers, build_options);
  const AvatarBuildResult& result = step.build;
  if (!result.ok()) return step;

  AvatarFile avatar;
  avatar.patient_id = patient.id;
  // Relative to the folder of avatar.json: an absolute path would name the
  // user's folders (often the patient) and break when the study moves.
  const fs::path avatar_folder = fs::absolute(out_dir).lexically_normal();
  avatar.patient_path =
      fs::absolute(dir).lexically_normal().lexically_relative(avatar_folder).string();
  avatar.stiffness_path =
      fs::absolute(stiffness_path).lexically_normal().lexically_relative(avatar_folder).string();
  avatar.avatar_options = build_options.avatar;
  avatar.markers = result.avatar_markers;
  avatar.ik_options = MarkerIkOptions();
  avatar.ik_options.lambda_m2_per_J = options.lambda_m2_per_J;

  out.WriteFile("avatar.json", AvatarFileToJson(avatar, Version()));
  out.WriteFile("result.json", AvatarBuildToJson(result, patient.id, Version()));
  out.WriteFile("markers.csv", AvatarMarkerErrorsToCsv(result));
  // Shape step: the template vertebrae placed and scaled onto the patient's
  // reconstruction, written in the X-ray frame G (mm).
  TemplateMeshOptions mesh_options;
  mesh_options.grid_spacing_m = options.mesh_spacing_m;
  const ShapeFitResult shapes =
      FitVertebraTemplates(patient, LoadMorphometryTable(morphometry_path), mesh_options);
  fs::create_directory(out.PathOf("meshes"));
  std::ostringstream shape_csv;
  shape_csv << "vertebra,scale,landmark_rms_mm\n";
  for (Level v = 0; v < kNumVertebrae; ++v) {
    const TriangleMesh mesh_G =
        Transformed(shapes.meshes_V[v], CalcVertebralFrame(patient.vertebrae[v]));
    WriteMesh(mesh_G, out.PathOf("meshes/" + LevelName(v) + ".stl"), MeshFileFormat::kStlBinary,
              kMeshFileUnit_m);
    shape_csv << LevelName(v) << ',' << shapes.scale[v] << ','
              << units::MToMm(shapes.landmark_rms_m[v]) << '\n';
  }
  out.WriteFile("meshes/shape_fit.csv", shape_csv.str());
  WriteMesh(result.skin_corrected_G, out.PathOf("skin_G.ply"), MeshFileFormat::kPlyAscii,
            kScanLengthUnit_m);
  if (options.snapshot) {
    for (const NamedPng& png : RenderAvatarMarkerPlot(result, patient.id))
      out.WriteFile(png.file_name, png.png);
  }
  out.Commit();
  return step;
}

IkStepResult RunIkStep(const std::string& avatar_path, const std::string& trc_path,
                       const IkStepOptions& options, const std::string& out_dir,
                       const OutputPolicy& policy) {
  const AvatarFile avatar = ReadAvatarFile(avatar_path);
  OutputDirectory out(out_dir, policy.WithInputs({avatar_path, trc_path, avatar.patient_path,
                                                  avatar.stiffness_path}));
  const AvatarModel model = MakeAvatarModel(avatar);
  const MarkerTrial trial = ReadMarkerTrial(trc_path);

  IkTrialRunOptions run_options;
  run_options.ik = avatar.ik_options;
  // Refuses an unknown --exclude name and a trial in other units than its
  // header says, before any frame is solved.
  CheckTrialMarkerScale(model, trial, MatchTrialMarkers(model, trial, options.excluded_markers),
                        trc_path);
  run_options.ik.excluded_markers.insert(run_options.ik.excluded_markers.end(),
                                         options.excluded_markers.begin(),
                                         options.excluded_markers.end());
  IkStepResult step;
  step.frame_numbers = trial.frame_numbers;
  try {
    step.run = RunIkTrial(model, trial, run_options);
  } catch (const std::invalid_argument& e) {
    throw InputError(trc_path, "markers", e.what());
  }
  out.WriteFile("poses.csv", IkPosesToCsv(model, trial, step.run));
  out.WriteFile("poses.sto", IkPosesToSto(model, trial, step.run));
  out.WriteFile("marker_errors.csv", IkMarkerErrorsToCsv(model, trial, step.run));
  out.WriteFile("result.json", IkRunToJson(model, trial, step.run, Version()));
  if (options.snapshot) {
    for (const NamedPng& png : RenderIkMarkerRmsPlot(step.run.result, trial.frame_numbers))
      out.WriteFile(png.file_name, png.png);
  }
  out.Commit();
  return step;
}

}  // namespace spine
