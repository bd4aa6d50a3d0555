// spine-ik AVATAR.json --markers TRIAL.{trc,c3d} --out OUT_DIR [--exclude NAME ...] [--snapshot]
//          [--marker-map CSV] [--reference-frame N | --static TRIAL | --lab-to-xray M]
//          [--quiet] [--progress-interval S]
// Drives the avatar written by spine-avatar with a marker trial: the
// regularised marker IK (equation 1 of the 2023 multimodal paper) frame by
// frame with warm start; per-frame status, the trial goes on past failures.
// Frames are streamed from the trial to the outputs; a long trial prints
// its progress on stderr. A trial in a lab frame is registered onto the
// avatar (on a standing frame or a static trial) or mapped by a given
// transform; a trial said to be in G is checked to be. See docs/ik.md.
#include <CLI/CLI.hpp>

#include <iostream>

#include "core/units.h"
#include "core/version.h"
#include "pipeline/avatar_step.h"
#include "tool_common.h"

namespace {

std::string JoinNames(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Solve the avatar's marker inverse kinematics (equation 1) for every frame of a TRC or C3D "
      "trial."};
  std::string avatar_path, trc_path, out_dir;
  spine::IkStepOptions options;
  app.add_option("avatar", avatar_path, "avatar.json written by spine-avatar")->required();
  app.add_option("--markers", trc_path,
                 "Marker trial (.trc or .c3d): in the X-ray frame G, or in a lab frame with "
                 "--reference-frame, --static or --lab-to-xray")
      ->required();
  app.add_option("--out", out_dir, "Output folder (written whole or not at all)")->required();
  app.add_option("--exclude", options.excluded_markers,
                 "Avatar marker never used (repeatable), e.g. T4_LL T4_RR");
  app.add_option("--marker-map", options.frame.marker_map_path,
                 "CSV of lab_label,avatar_marker renaming the trial's labels (and the static "
                 "trial's)");
  int reference_frame = 0;
  CLI::Option* reference_option =
      app.add_option("--reference-frame", reference_frame,
                     "Register the lab frame on this frame of the trial (its frame number; a "
                     "standing frame)");
  CLI::Option* static_option =
      app.add_option("--static", options.frame.static_trial_path,
                     "Register the lab frame on this static standing trial (.trc or .c3d)");
  CLI::Option* given_option =
      app.add_option("--lab-to-xray", options.frame.lab_to_xray,
                     "Lab-to-X-ray transform X_GL: 16 numbers (row-major 4x4, translation mm) or "
                     "a file of them, e.g. another run's lab_to_xray.txt");
  reference_option->excludes(static_option)->excludes(given_option);
  static_option->excludes(given_option);
  std::string smoother = "none";
  app.add_option("--smoother", smoother,
                 "none: frame by frame, the temporal prior toward the past (real time); window: "
                 "overlapping windows of frames, each one Ipopt problem (past and future)")
      ->check(CLI::IsMember({"none", "window"}))
      ->capture_default_str();
  app.add_option("--window-frames", options.window.window_frames,
                 "Frames per window of --smoother window")
      ->check(CLI::Range(2, 100000))
      ->capture_default_str();
  app.add_option("--window-overlap", options.window.overlap_frames,
                 "Frames shared by consecutive windows (0 .. window frames - 2)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_flag("--snapshot", options.snapshot, "Also write marker_rms.png (marker RMS per frame)");
  bool quiet = false;
  app.add_flag("--quiet", quiet, "No progress lines");
  app.add_option("--progress-interval", options.progress_interval_s,
                 "Seconds between progress lines, and of solving before the first (0: a line "
                 "after every frame)")
      ->check(CLI::NonNegativeNumber);
  spine::OutputPolicy policy;
  policy.tool = "spine-ik";
  spine::tools::AddOverwriteFlag(app, &policy.overwrite);
  if (const auto exit_code = spine::tools::ParseCommandLine(app, argc, argv)) return *exit_code;
  if (reference_option->count() > 0) options.frame.reference_frame = reference_frame;
  options.smoother = smoother == "window" ? spine::IkSmoother::kWindow : spine::IkSmoother::kNone;
  if (!quiet) {
    options.progress = [](const std::string& line) { std::cerr << "spine-ik: " << line << "\n"; };
  }
  return spine::tools::RunTool("spine-ik", [&]() {
    const spine::IkStepResult step =
        spine::RunIkStep(avatar_path, trc_path, options, out_dir, policy);
    const spine::IkTrialSummary& r = step.summary;
    std::cerr << "spine-ik: trial frame: " << step.frame.how << "\n";
    if (!step.labels.map_labels_absent_from_trial.empty()) {
      std::cerr << "spine-ik: warning: marker-map labels absent from the trial: "
                << JoinNames(step.labels.map_labels_absent_from_trial) << "\n";
    }
    if (!r.trial_markers_unused.empty()) {
      std::cerr << "spine-ik: warning: trial markers not on the avatar, ignored: "
                << JoinNames(r.trial_markers_unused) << "\n";
    }
    if (!r.model_markers_absent.empty()) {
      std::cerr
          << "spine-ik: warning: avatar markers absent from the trial (missing in every frame): "
          << JoinNames(r.model_markers_absent) << "\n";
    }
    for (const spine::IkFrameFailure& f : r.failures) {
      std::cerr << "spine-ik: frame " << f.frame_number << ": "
                << spine::IkFrameStatusName(f.status) << ": " << f.message << "\n";
    }
    if (r.num_unlisted_failures() > 0) {
      std::cerr << "spine-ik: and " << r.num_unlisted_failures()
                << " more frames not converged (marker_errors.csv gives every frame's status)\n";
    }
    std::cerr << "spine-ik: " << r.message << "; mean marker RMS "
              << spine::units::MToMm(r.mean_rms_m) << " mm; " << r.frames_per_second
              << " frames/s\n";
    if (!step.Succeeded()) {
      std::cerr << "spine-ik: failed: " << r.num_not_converged() << " of " << r.num_frames
                << " frames not solved (at most " << 100.0 * (1.0 - spine::kMinSolvedFrameFraction)
                << "% may fail)\n";
      return spine::tools::kExitFailure;
    }
    return spine::tools::kExitOk;
  });
}
