#pragma once
// The marker chain's pipeline steps: building a patient's avatar from the
// X-ray reconstruction, the back-surface scan and its radio-opaque markers,
// and driving it with a marker trial (regularised marker IK). Each reads its
// inputs, checks its output folder against the policy (its inputs' paths
// added), runs one capability and writes the folder whole or not at all;
// spine-avatar, spine-ik and spine-batch call these.

#include <functional>
#include <string>
#include <vector>

#include "core/output_policy.h"
#include "ik/avatar_builder.h"
#include "ik/ik_trial.h"
#include "ik/marker_ik.h"
#include "pipeline/trial_frame.h"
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
  /// Frame by frame (the default) or the window smoother, with its windows.
  IkSmoother smoother = IkSmoother::kNone;
  IkWindowOptions window;
  /// The trial's frame (registered, given or checked to be G) and labels.
  TrialFrameOptions frame;
  bool snapshot = false;  ///< also write marker_rms.png and .svg
  /// Receives the progress lines of a long trial (IkTrialProgress; no
  /// newline); empty: none.
  std::function<void(const std::string& line)> progress;
  /// Seconds between progress lines, and of solving before the first, s.
  double progress_interval_s = 5.0;
  /// Monotonic clock of the progress lines, s; empty: std::chrono::steady_clock.
  std::function<double()> clock_s;
  /// IkStepResult lists at most this many failed frames (result.json too);
  /// marker_errors.csv has every frame's status.
  int max_listed_failures = IkTrialRunOptions().max_listed_failures;
};

/// Fraction of a trial's frames that must be solved for spine-ik to succeed
/// (exit 0): occlusion loses a few frames; more than one in ten lost means
/// the trial or the avatar is wrong, and the motion cannot be read from it.
constexpr double kMinSolvedFrameFraction = 0.9;

/// Most points of marker_rms.png: in a longer trial each point averages the
/// usable frames of 2, 4, 8, ... consecutive frames (at least half this many
/// points, their range shaded), so the plot's data stay bounded.
constexpr int kMaxMarkerRmsPoints = 800;

struct IkStepResult {
  /// Counters, frames/s, mean marker RMS and the first failures (their trial
  /// frame numbers and messages); no per-frame poses (they are in the files).
  IkTrialSummary summary;
  /// How the trial's frame was found (X_GL, registration, check).
  TrialFrameResolution frame;
  /// The trial's labels as renamed by the marker map.
  MarkerMapApplication labels;

  /// At least kMinSolvedFrameFraction of the frames converged. The outputs
  /// are written either way, the failed frames marked in them.
  bool Succeeded() const {
    const int n = summary.num_frames;
    return n > 0 && summary.num_converged >= kMinSolvedFrameFraction * static_cast<double>(n);
  }
};

/// Reads AVATAR.json (spine-avatar) and a marker trial (OpenMarkerTrialStream:
/// TRC streamed, C3D read whole), renames its labels and maps it to the X-ray
/// frame G as options.frame says (PrepareTrialFrame; without a transform the
/// trial must already be in G, CheckPreparedTrialInXrayFrame), solves every
/// frame and writes OUT/poses.csv, poses.sto, marker_errors.csv, result.json,
/// lab_to_xray.txt (X_GL used, the identity for a trial in G) and
/// marker_rms.png with `snapshot`. Frames are read, solved and written one
/// at a time: memory does not grow with the trial's length. Before any
/// frame is solved, the trial's marker spacing is checked against the
/// avatar's on its first frames (ReadAheadToFirstCompleteFrame).
/// @throws InputError for a bad avatar or trial file (a bad frame is found
/// when it is reached; nothing is written then either), an excluded name
/// that is not an avatar marker, too few matching markers, a trial whose
/// markers are spaced unlike the avatar's (wrong units), a trial that is
/// not in G and not registered, a registration refused (mislabelled
/// markers, not a standing frame), a bad marker map, or an `out_dir`
/// that may not be written under `policy` (the avatar's patient folder and
/// stiffness table are inputs too); std::runtime_error if an output cannot
/// be written.
IkStepResult RunIkStep(const std::string& avatar_path, const std::string& trc_path,
                       const IkStepOptions& options, const std::string& out_dir,
                       const OutputPolicy& policy);

}  // namespace spine
