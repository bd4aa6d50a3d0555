// spine-avatar PATIENT_DIR --out OUT_DIR [--snapshot]
// Builds the patient's avatar (2023 multimodal paper, sections 2.2-2.3):
// RANSAC registration of the scan markers onto the X-ray markers, the scan
// skin in the X-ray frame, nearest-face marker transfer, skin rig, pose
// correction x' (equation 1) and the corrected skin bound at the reference
// pose. Writes avatar.json for spine-ik. See docs/avatar.md.
#include <CLI/CLI.hpp>

#include <iostream>

#include "core/units.h"
#include "core/version.h"
#include "pipeline/avatar_step.h"
#include "tool_common.h"

int main(int argc, char** argv) {
  namespace units = spine::units;
  CLI::App app{
      "Build a patient's avatar from the X-ray reconstruction, the back-surface scan and the "
      "radio-opaque markers (registration, skin rig, pose correction)."};
  std::string patient_dir, out_dir;
  spine::AvatarStepOptions options;
  double inlier_threshold_mm = units::MToMm(options.inlier_threshold_m);
  double mesh_spacing_mm = 3.0;
  bool no_correction = false;
  app.add_option("patient", patient_dir,
                 "Patient folder (patient.json, scan/back_surface_S.ply, scan/markers.json)")
      ->required();
  app.add_option("--out", out_dir, "Output folder (written whole or not at all)")->required();
  app.add_option("--stiffness", options.stiffness_path,
                 "Avatar joint stiffness CSV (Table 1 of the 2023 paper)");
  app.add_option("--lambda", options.lambda_m2_per_J,
                 "IK regularisation weight lambda, m^2/J (default 1e-5)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--inlier-threshold", inlier_threshold_mm,
                 "RANSAC inlier residual bound, mm (default 10)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--no-correction", no_correction,
               "Bind the rigidly registered skin, not the pose-corrected one (ablation)");
  app.add_flag("--snapshot", options.snapshot,
               "Also write marker_errors.png (per-marker error before/after correction)");
  app.add_option("--mesh-spacing", mesh_spacing_mm,
                 "Sampling step of the patient-specific vertebra meshes, mm")
      ->check(CLI::Range(0.5, 5.0));
  spine::OutputPolicy policy;
  policy.tool = "spine-avatar";
  spine::tools::AddOverwriteFlag(app, &policy.overwrite);
  if (const auto exit_code = spine::tools::ParseCommandLine(app, argc, argv)) return *exit_code;
  return spine::tools::RunTool("spine-avatar", [&]() {
    options.bind_corrected_skin = !no_correction;
    options.inlier_threshold_m = units::MmToM(inlier_threshold_mm);
    options.mesh_spacing_m = units::MmToM(mesh_spacing_mm);
    const spine::AvatarStepResult step =
        spine::RunAvatarStep(patient_dir, options, out_dir, policy);
    const spine::AvatarBuildResult& r = step.build;
    if (!r.ok()) {
      std::cerr << "spine-avatar: failed: " << spine::AvatarBuildStatusName(r.status) << ": "
                << r.message << "\n";
      return spine::tools::kExitFailure;
    }
    std::cerr << "spine-avatar: " << step.patient_id << ": registration "
              << r.registration.inlier_names.size() << " of " << r.markers.size()
              << " inliers (RMS " << units::MToMm(r.registration.inlier_rms_m)
              << " mm); marker error " << units::MToMm(r.mean_before_m) << " mm -> "
              << units::MToMm(r.mean_after_m) << " mm\n";
    return spine::tools::kExitOk;
  });
}
