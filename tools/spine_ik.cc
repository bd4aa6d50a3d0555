// spine-ik AVATAR.json --markers TRIAL.trc --out OUT_DIR [--exclude NAME ...] [--snapshot]
// Drives the avatar written by spine-avatar with a marker trial: the
// regularised marker IK (equation 1 of the 2023 multimodal paper) frame by
// frame with warm start; per-frame status, the trial goes on past failures.
// See docs/avatar.md.
#include <CLI/CLI.hpp>

#include <cmath>
#include <iostream>
#include <stdexcept>

#include "core/error.h"
#include "core/output_dir.h"
#include "core/units.h"
#include "core/version.h"
#include "ik/ik_trial.h"
#include "ik/marker_matching.h"
#include "io/avatar_file.h"
#include "io/ik_report.h"
#include "io/trc.h"
#include "rendering/plot.h"
#include "rendering/png_writer.h"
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
      "Solve the avatar's marker inverse kinematics (equation 1) for every frame of a TRC trial."};
  app.set_version_flag("--version", spine::Version());
  std::string avatar_path, trc_path, out_dir;
  std::vector<std::string> excluded;
  bool snapshot = false;
  app.add_option("avatar", avatar_path, "avatar.json written by spine-avatar")->required();
  app.add_option("--markers", trc_path, "Marker trial (TRC, frame G)")->required();
  app.add_option("--out", out_dir, "Output folder (written whole or not at all)")->required();
  app.add_option("--exclude", excluded, "Avatar marker never used (repeatable), e.g. T4_LL T4_RR");
  app.add_flag("--snapshot", snapshot, "Also write marker_rms.png (marker RMS per frame)");
  if (const auto exit_code = spine::tools::ParseCommandLine(app, argc, argv)) return *exit_code;
  return spine::tools::RunTool("spine-ik", [&]() {
    const spine::AvatarFile avatar = spine::ReadAvatarFile(avatar_path);
    const spine::AvatarModel model = spine::MakeAvatarModel(avatar);
    const spine::MarkerTrial trial = spine::ReadTrc(trc_path);

    spine::IkTrialRunOptions options;
    options.ik = avatar.ik_options;
    spine::MatchTrialMarkers(model, trial, excluded);  // refuses an unknown --exclude name
    options.ik.excluded_markers.insert(options.ik.excluded_markers.end(), excluded.begin(),
                                       excluded.end());
    spine::IkTrialRun run;
    try {
      run = spine::RunIkTrial(model, trial, options);
    } catch (const std::invalid_argument& e) {
      throw spine::InputError(trc_path, "markers", e.what());
    }
    const spine::IkTrialResult& r = run.result;
    if (!r.trial_markers_unused.empty()) {
      std::cerr << "spine-ik: warning: trial markers not on the avatar, ignored: "
                << JoinNames(r.trial_markers_unused) << "\n";
    }
    if (!r.model_markers_absent.empty()) {
      std::cerr
          << "spine-ik: warning: avatar markers absent from the trial (missing in every frame): "
          << JoinNames(r.model_markers_absent) << "\n";
    }
    for (std::size_t f = 0; f < r.frames.size(); ++f) {
      if (r.frames[f].IsSolutionUsable()) continue;
      std::cerr << "spine-ik: frame " << trial.frame_numbers[f] << ": "
                << spine::IkFrameStatusName(r.frames[f].status) << ": " << r.frames[f].message
                << "\n";
    }

    spine::OutputDirectory out(out_dir);
    out.WriteFile("poses.csv", spine::IkPosesToCsv(model, trial, run));
    out.WriteFile("poses.sto", spine::IkPosesToSto(model, trial, run));
    out.WriteFile("marker_errors.csv", spine::IkMarkerErrorsToCsv(model, trial, run));
    out.WriteFile("result.json", spine::IkRunToJson(model, trial, run, spine::Version()));
    if (snapshot) {
      spine::ItemBarChart chart;
      chart.title = "MARKER RMS PER FRAME";
      chart.y_label = "mm";
      for (std::size_t f = 0; f < r.frames.size(); ++f) {
        chart.items.push_back(std::to_string(trial.frame_numbers[f]));
        chart.values.push_back(r.frames[f].IsSolutionUsable()
                                   ? spine::units::MToMm(r.frames[f].marker_rms_m)
                                   : std::nan(""));
      }
      const spine::PlotResult png = spine::PlotItemBars(chart);
      if (!png.ok()) throw std::runtime_error("marker RMS plot: " + png.message);
      out.WriteFile("marker_rms.png", spine::EncodePng(png.image));
    }
    out.Commit();
    std::cerr << "spine-ik: " << r.message << "; mean marker RMS "
              << spine::units::MToMm(run.mean_rms_m) << " mm; " << run.frames_per_second
              << " frames/s\n";
    return r.num_converged > 0 ? spine::tools::kExitOk : spine::tools::kExitFailure;
  });
}
