#pragma once
// The marker chain's pipeline steps: building a patient's avatar from the
// X-ray reconstruction, the back-surface scan and its radio-opaque markers,
// and driving it with a marker trial (regularised marker IK). Each reads its
// inputs, checks its output folder against the policy (its inputs' paths
// added), runs one capability and writes the folder whole or not at all;
// spine-avatar, spine-ik and spine-batch call these.

#include <string>
#include <vector>

#include "core/output_policy.h"
#include "ik/avatar_builder.h"
#include "ik/ik_trial.h"
#include "ik/marker_ik.h"
#include "registration/marker_registration.h"

namespace spine {

struct AvatarStepOptions {
  /// Avatar joint stiffness CSV (Table 1 of the 2023 paper); empty: the
  /// table in share/avatar.
  std::string stiffness_path;
  double lambda_m2_per_J = MarkerIkOptions().lambda_m2_per_J;  ///< IK regularisation
  double inlier_threshold_m = MarkerRegistrationOptions().inlier_threshold_m;  ///< RANSAC
  /// Bind the pose-corrected skin (true) or the rigidly registered one.
  bool bind_corrected_skin = true;
  /// Sampling step of the patient-specific vertebra meshes, m.
  double mesh_spacing_m = 3e-3;
  bool snapshot = false;  ///< also write marker_errors.png
};

struct AvatarStepResult {
  std::string patient_id;
  AvatarBuildResult build;  ///< nothing is written unless build.ok()
};

/// Reads PATIENT_DIR (patient.json, scan/back_surface_S.ply in mm,
/// scan/markers.json), builds the avatar and, if the build succeeded, writes
/// OUT/avatar.json, result.json, markers.csv, skin_G.ply, meshes/ (T1..L5
/// in G, mm, and shape_fit.csv), and marker_errors.png with `snapshot`.
/// @throws InputError naming the file, field and value of bad input, or
/// why `out_dir` may not be written under `policy`.
AvatarStepResult RunAvatarStep(const std::string& patient_dir, const AvatarStepOptions& options,
                               const std::string& out_dir, const OutputPolicy& policy);

struct IkStepOptions {
  std::vector<std::string> excluded_markers;  ///< avatar markers never used
  bool snapshot = false;                      ///< also write marker_rms.png
};

/// Fraction of a trial's frames that must be solved for spine-ik to succeed
/// (exit 0): occlusion loses a few frames; more than one in ten lost means
/// the trial or the avatar is wrong, and the motion cannot be read from it.
constexpr double kMinSolvedFrameFraction = 0.9;

struct IkStepResult {
  IkTrialRun run;
  std::vector<int> frame_numbers;  ///< the trial's frame number of each result frame

  /// At least kMinSolvedFrameFraction of the frames converged. The outputs
  /// are written either way, the failed frames marked in them.
  bool Succeeded() const {
    const auto n = run.result.frames.size();
    return n > 0 && run.result.num_converged >= kMinSolvedFrameFraction * static_cast<double>(n);
  }
};

/// Reads AVATAR.json (spine-avatar) and a TRC or C3D trial in the X-ray frame G,
/// solves every frame and writes OUT/poses.csv, poses.sto,
/// marker_errors.csv, result.json (and marker_rms.png with `snapshot`).
/// @throws InputError for a bad avatar or trial file, an excluded name that
/// is not an avatar marker, too few matching markers, a trial whose markers
/// are spaced unlike the avatar's (CheckTrialMarkerScale: wrong units), or an `out_dir` that
/// may not be written under `policy` (the avatar's patient folder and
/// stiffness table are inputs too).
IkStepResult RunIkStep(const std::string& avatar_path, const std::string& trc_path,
                       const IkStepOptions& options, const std::string& out_dir,
                       const OutputPolicy& policy);

}  // namespace spine
