#include "pipeline/patient_chain.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <set>
#include <stdexcept>

#include "anatomy/curve_segment.h"
#include "anatomy/level.h"
#include "core/error.h"
#include "core/units.h"
#include "core/version.h"
#include "io/marker_trial_file.h"
#include "personalisation/flexibility.h"
#include "pipeline/avatar_step.h"
#include "pipeline/score_step.h"
#include "pipeline/steps.h"
#include "rendering/patient_summary.h"
#include "rendering/png_reader.h"

namespace spine {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// Template mesh sampling step of the chain's scores: the paper's 1 mm (the
/// centres of mass it places depend on it at the 0.01 mm level).
constexpr double kChainMeshSpacing_m = 1e-3;

std::string ToLower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// A folder-name-safe form of a trial's file stem ([A-Za-z0-9_.-]).
std::string SafeStem(const std::string& path) {
  std::string stem = fs::path(path).stem().string();
  for (char& c : stem) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-' && c != '.') c = '_';
  }
  if (stem.empty() || stem[0] == '.') stem = "trial" + stem;
  return stem;
}

// A score row's cells as chain numbers named <prefix>_<metric>.
void AddScoreRow(const ScoreTableRow& row, const std::string& prefix,
                 std::map<std::string, double>* numbers) {
  const std::vector<std::string> metrics = ChainScoreMetrics();
  for (int c = 0; c < static_cast<int>(metrics.size()); ++c) {
    const double si = row.cells[c].mae;
    (*numbers)[prefix + "_" + metrics[c]] =
        IsAngleColumn(static_cast<ScoreColumn>(c)) ? units::RadToDeg(si) : units::MToMm(si);
  }
}

// Runs one step, timing it and recording it done or skipped.
class StepClock {
 public:
  StepClock(PatientChainResult* result, std::string* current, const std::string& step)
      : result_(result), t0_(Clock::now()) {
    *current = step;
    record_.step = step;
  }
  void Skip(const std::string& reason) {
    record_.skipped = true;
    record_.reason = reason;
  }
  ~StepClock() {
    record_.seconds = std::chrono::duration<double>(Clock::now() - t0_).count();
    result_->steps.push_back(record_);
  }

 private:
  PatientChainResult* result_;
  Clock::time_point t0_;
  ChainStepRecord record_;
};

}  // namespace

std::vector<std::string> PatientChainSteps() {
  return {"bend", "personalize", "avatar", "ik", "score", "discover", "render"};
}

std::vector<std::string> FindPatientTrials(const std::string& patient_dir,
                                           const std::vector<std::string>& listed) {
  if (!listed.empty()) return listed;
  std::vector<std::string> trials;
  std::error_code ec;
  const fs::path dir = fs::path(patient_dir) / "trials";
  if (!fs::is_directory(dir, ec)) return trials;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const bool is_static = ToLower(e.path().stem().string()) == "static";
    if (FindMarkerTrialFormat(e.path().string()) && !is_static && e.is_regular_file(ec)) {
      trials.push_back(e.path().string());
    }
  }
  std::sort(trials.begin(), trials.end());
  return trials;
}

std::vector<std::string> PatientTrialFrameFiles(const std::string& patient_dir) {
  // The names in any case, as FindPatientTrials leaves static.* out.
  std::vector<std::string> files;
  std::error_code ec;
  const fs::path dir = fs::path(patient_dir) / "trials";
  if (!fs::is_directory(dir, ec)) return files;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = ToLower(e.path().filename().string());
    if ((name == "marker_map.csv" || name == "lab_to_xray.txt" || name == "static.trc" ||
         name == "static.c3d") &&
        e.is_regular_file(ec))
      files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

TrialFrameOptions FindPatientTrialFrame(const std::string& patient_dir) {
  TrialFrameOptions o;
  const fs::path dir = fs::path(patient_dir) / "trials";
  std::vector<std::string> statics;
  for (const std::string& f : PatientTrialFrameFiles(patient_dir)) {
    const std::string name = ToLower(fs::path(f).filename().string());
    if (name == "marker_map.csv")
      o.marker_map_path = f;
    else if (name == "lab_to_xray.txt")
      o.lab_to_xray = f;
    else
      statics.push_back(f);
  }
  if (statics.size() > 1)
    throw InputError(dir.string(), "static trial",
                     "two static trials (static.trc, static.c3d): give one");
  if (!statics.empty()) o.static_trial_path = statics.front();
  if (!o.static_trial_path.empty() && !o.lab_to_xray.empty()) {
    throw InputError(dir.string(), "lab frame",
                     "a static trial and lab_to_xray.txt: the lab frame is found one way, keep "
                     "one");
  }
  return o;
}

std::vector<std::string> ChainScoreTargets() { return {"ik", "bend", "bend_personalised"}; }

std::vector<std::string> ChainScoreMetrics() {
  return {"3d_mm", "ap_mm", "ml_mm", "is_mm", "coronal_deg", "sagittal_deg", "axial_deg"};
}

std::vector<std::string> PatientChainSummaryColumns() {
  std::vector<std::string> c;
  for (int k = 0; k < kNumSegmentKinds; ++k) {
    const std::string seg = SegmentAbbreviation(static_cast<SegmentKind>(k));
    for (const char* field : {"", "_sd", "_class", "_well_determined"})
      c.push_back("alpha_" + seg + field);
  }
  for (const char* name :
       {"ferguson_cost_before_deg2", "ferguson_cost_after_deg2", "avatar_marker_before_mm",
        "avatar_marker_after_mm", "ik_frames_converged", "ik_frames_failed", "ik_frames_per_s",
        "ik_marker_rms_mm"}) {
    c.push_back(name);
  }
  for (const std::string& target : ChainScoreTargets()) {
    for (const char* side : {"left", "right"}) {
      for (const std::string& metric : ChainScoreMetrics())
        c.push_back(target + "_" + side + "_" + metric);
    }
  }
  for (const char* name : {"discover_effects", "discover_chi2_before", "discover_chi2_after"})
    c.push_back(name);
  return c;
}

bool IsChainLabel(const std::string& column) {
  return column == "discover_effects" || (column.rfind("alpha_", 0) == 0 && column.size() > 6 &&
                                          column.compare(column.size() - 6, 6, "_class") == 0);
}

PatientChainResult RunPatientChain(const std::string& patient_dir, const PatientChainOptions& o,
                                   const OutputDirectory& out, const OutputPolicy& step_policy,
                                   std::ostream& log, std::string* current_step) {
  PatientChainResult result;
  *current_step = "read";
  const StepInputs inputs = LoadStepInputs(patient_dir, o.stiffness_path, o.morphometry_path);
  const fs::path patient(patient_dir);
  // Step outputs by kind and side, as they are written (for the score).
  std::map<std::string, std::string> bend_dirs;  // "bend_left", "bend_personalised_right"
  std::string avatar_json;
  std::vector<std::pair<std::string, std::string>> ik_dirs;  // (trial stem, folder)
  std::string why_no_avatar = "the avatar step was not run";
  std::string why_no_ik = "the ik step was not run";
  std::string why_no_personalised = "the personalize step was not run";
  // The one-page summary, filled as the steps run (drawn by "render").
  PatientSummary summary;
  summary.patient_id = inputs.patient.id;
  summary.software = "libspine " + Version();

  auto bend = [&](const StepInputs& in, const std::string& kind) {
    for (Side side : {Side::kLeft, Side::kRight}) {
      if (!in.patient.bending(side)) continue;
      const std::string name = kind + "-" + SideName(side);
      const BendingReport r =
          RunBendStep(in, side, std::nullopt, out.PathOf(name), step_policy, o.snapshot);
      log << name << ": " << r.summary.message << "\n";
      if (!r.summary.IsSolutionUsable())
        throw std::runtime_error(name + " did not converge: " + r.summary.message);
      bend_dirs[kind == "bend" ? "bend_" + SideName(side) : "bend_personalised_" + SideName(side)] =
          out.PathOf(name);
      if (o.snapshot) {
        const int k = side == Side::kLeft ? 0 : 1;
        summary.bend_coronal[k] = ReadPng((fs::path(out.PathOf(name)) / "coronal.png").string());
        summary.bend_caption[k] = SideName(side) + " bend, " +
                                  (kind == "bend" ? "initial" : "personalised") +
                                  " model (bone), standing (blue), PA view";
      }
    }
  };
  const bool any_film = inputs.patient.bending(Side::kLeft) || inputs.patient.bending(Side::kRight);

  for (const std::string& s : o.steps) {
    StepClock clock(&result, current_step, s);
    if (s == "bend") {
      if (!any_film) {
        clock.Skip("patient.json has no bending film");
        continue;
      }
      bend(inputs, "bend");
    } else if (s == "personalize") {
      if (!any_film) {
        clock.Skip("patient.json has no bending film");
        why_no_personalised = "no bending film";
        continue;
      }
      PersonalisationOptions personalisation;
      personalisation.protocol = kDefaultStepProtocol;
      const PersonalisationResult r = RunPersonalizeStep(
          inputs, personalisation, 0, 0, out.PathOf("personalize"), step_policy, o.snapshot);
      log << "personalize: " << r.message << "\n";
      if (r.status == PersonalisationStatus::kNoData) throw std::runtime_error(r.message);
      for (const SegmentFit& f : r.segments) {
        if (!f.fitted) continue;
        const std::string seg = "alpha_" + SegmentAbbreviation(f.kind);
        result.numbers[seg] = f.alpha;
        // No SD when the data do not constrain the factor (infinite).
        if (std::isfinite(f.alpha_sd)) result.numbers[seg + "_sd"] = f.alpha_sd;
        result.numbers[seg + "_well_determined"] = f.well_determined ? 1.0 : 0.0;
        result.labels[seg + "_class"] = FlexibilityName(f.flexibility);
      }
      result.numbers["ferguson_cost_before_deg2"] = units::Rad2ToDeg2(r.total_cost_before_rad2);
      result.numbers["ferguson_cost_after_deg2"] = units::Rad2ToDeg2(r.total_cost_after_rad2);
      summary.personalisation = r;
      // The personalised model, bent to each film.
      StepInputs personalised = inputs;
      AddPersonalisedModel(out.PathOf("personalize"), &personalised);
      bend(personalised, "bend-personalised");
    } else if (s == "avatar") {
      std::string absent;
      for (const char* file : {"back_surface_S.ply", "markers.json"}) {
        if (!fs::is_regular_file(patient / "scan" / file)) absent = std::string("scan/") + file;
      }
      if (!absent.empty()) {
        clock.Skip("no back-surface scan (" + absent + " is absent)");
        why_no_avatar = "no back-surface scan";
        continue;
      }
      AvatarStepOptions options;
      options.snapshot = o.snapshot;
      const AvatarStepResult r =
          RunAvatarStep(patient_dir, options, out.PathOf("avatar"), step_policy);
      log << "avatar: " << r.build.message << "\n";
      if (!r.build.ok()) throw std::runtime_error("the avatar was not built: " + r.build.message);
      result.numbers["avatar_marker_before_mm"] = units::MToMm(r.build.mean_before_m);
      result.numbers["avatar_marker_after_mm"] = units::MToMm(r.build.mean_after_m);
      summary.avatar_marker_before_m = r.build.mean_before_m;
      summary.avatar_marker_after_m = r.build.mean_after_m;
      avatar_json = (fs::path(out.PathOf("avatar")) / "avatar.json").string();
    } else if (s == "ik") {
      if (avatar_json.empty()) {
        clock.Skip("no avatar (" + why_no_avatar + ")");
        why_no_ik = "no avatar";
        continue;
      }
      if (o.trials.empty()) {
        clock.Skip("no trial (the manifest lists none and PATIENT/trials has no .trc or .c3d)");
        why_no_ik = "no trial";
        continue;
      }
      std::set<std::string> used;
      int converged = 0, failed = 0;
      double seconds = 0.0, rms_sum_m = 0.0;
      for (const std::string& trial : o.trials) {
        std::string stem = SafeStem(trial);
        for (int k = 2; !used.insert(stem).second; ++k)
          stem = SafeStem(trial) + "-" + std::to_string(k);
        const std::string name = "ik-" + stem;
        IkStepOptions options;
        options.snapshot = o.snapshot;
        options.frame = o.trial_frame;
        const IkStepResult r =
            RunIkStep(avatar_json, trial, options, out.PathOf(name), step_policy);
        const IkTrialSummary& t = r.summary;
        // (frames/s are in the step's result.json: the log is the same for
        // the same inputs)
        log << name << ": " << t.message;
        if (t.num_converged > 0) log << "; mean marker RMS " << units::MToMm(t.mean_rms_m) << " mm";
        log << "\n";
        if (!r.Succeeded()) {
          throw std::runtime_error(name + ": " + std::to_string(t.num_not_converged()) + " of " +
                                   std::to_string(t.num_frames) + " frames not solved");
        }
        converged += t.num_converged;
        failed += t.num_not_converged();
        seconds += t.wall_time_s;
        if (t.num_converged > 0) rms_sum_m += t.mean_rms_m * t.num_converged;
        ik_dirs.emplace_back(stem, out.PathOf(name));
        if (summary.ik_trial.empty()) summary.ik_trial = fs::path(trial).filename().string();
        summary.ik_frames += t.num_frames;
        summary.ik_frames_solved += t.num_converged;
      }
      result.numbers["ik_frames_converged"] = converged;
      result.numbers["ik_frames_failed"] = failed;
      if (seconds > 0.0) result.numbers["ik_frames_per_s"] = (converged + failed) / seconds;
      if (converged > 0) result.numbers["ik_marker_rms_mm"] = units::MToMm(rms_sum_m / converged);
    } else if (s == "score") {
      ScoreStepOptions options;
      options.morphometry_path = o.morphometry_path;
      options.mesh_spacing_m = kChainMeshSpacing_m;
      // The summary's errors are positions and angles; the shape column is
      // left to spine-score (it costs ~10 s per score at 1 mm).
      options.point_to_surface = false;
      options.snapshot = o.snapshot;
      std::optional<ScoreTemplates> templates;
      std::vector<std::string> skipped;
      int scored = 0;
      for (Side side : {Side::kLeft, Side::kRight}) {
        const std::string side_name = SideName(side);
        const fs::path reference = patient / "bending" / (side_name + "_reconstruction.csv");
        if (!fs::is_regular_file(reference)) {
          skipped.push_back("no " + side_name + " reconstruction (bending/" + side_name +
                            "_reconstruction.csv)");
          continue;
        }
        // (folder name, prediction, summary prefix or empty)
        std::vector<std::tuple<std::string, std::string, std::string>> jobs;
        for (size_t k = 0; k < ik_dirs.size(); ++k) {
          jobs.emplace_back("score-ik-" + ik_dirs[k].first + "-" + side_name, ik_dirs[k].second,
                            k == 0 ? "ik_" + side_name : "");
        }
        if (ik_dirs.empty()) skipped.push_back("IK at the " + side_name + " film: " + why_no_ik);
        for (const char* kind : {"bend", "bend_personalised"}) {
          const auto it = bend_dirs.find(std::string(kind) + "_" + side_name);
          if (it == bend_dirs.end()) {
            if (std::string(kind) == "bend_personalised")
              skipped.push_back("personalised bend " + side_name + ": " + why_no_personalised);
            continue;
          }
          std::string folder = "score-" + std::string(kind) + "-" + side_name;
          std::replace(folder.begin(), folder.end(), '_', '-');
          jobs.emplace_back(folder, it->second, std::string(kind) + "_" + side_name);
        }
        for (const auto& [folder, prediction, prefix] : jobs) {
          if (!templates) templates = MakeScoreTemplates(options);
          options.side = side_name;
          const ScoreStepResult r = RunScoreStep(prediction, reference.string(), options,
                                                 *templates, out.PathOf(folder), step_policy);
          if (r.score.status != ScoreStatus::kOk)
            throw std::runtime_error(folder + ": " + r.score.message);
          const ScoreTableRow& all = r.score.table.back();
          log << folder << ": 3D " << units::MToMm(all.cells[0].mae) << " mm"
              << (r.prediction.frame_rule.empty() ? "" : "; " + r.prediction.frame_rule) << "\n";
          ++scored;
          if (prefix.rfind("ik_", 0) == 0) {
            std::vector<double>& errors = summary.ik_error_m[side == Side::kLeft ? 0 : 1];
            errors.assign(kNumVertebrae, std::nan(""));
            for (const ScoreTableRow& row : r.score.table) {
              if (const auto level = ParseLevel(row.name)) errors[*level] = row.cells[0].mae;
            }
          }
          if (prefix.empty()) continue;
          for (const ScoreTableRow& row : r.score.table)
            AddScoreRow(row, row.name == "All" ? prefix : prefix + "_" + row.name, &result.numbers);
        }
      }
      std::string reasons;
      for (const std::string& why : skipped) reasons += (reasons.empty() ? "" : "; ") + why;
      if (scored == 0) {
        clock.Skip(reasons.empty() ? "nothing to score" : reasons);
      } else if (!reasons.empty()) {
        log << "score: not scored: " << reasons << "\n";
      }
    } else if (s == "discover") {
      if (!any_film) {
        clock.Skip("patient.json has no bending film");
        continue;
      }
      const DiscoveryResult r =
          RunDiscoverStep(inputs, {}, out.PathOf("discover"), step_policy, o.snapshot);
      log << "discover: " << r.message << "\n";
      if (r.status != DiscoveryStatus::kCompleted) throw std::runtime_error(r.message);
      std::string effects;
      for (const NamedEffect& e : r.named_effects) effects += (effects.empty() ? "" : ";") + e.name;
      result.labels["discover_effects"] = effects.empty() ? "none" : effects;
      summary.named_effects = effects.empty() ? "none" : effects;
      summary.unexplained_residual = r.unexplained_residual;
      result.numbers["discover_chi2_before"] = r.gap_before.chi2;
      result.numbers["discover_chi2_after"] = r.gap_after.chi2;
    } else if (s == "render") {
      // The steps' pictures are written by the steps (o.snapshot); the
      // summary page gathers them.
      if (!o.snapshot) {
        clock.Skip("no pictures asked for (--snapshot)");
        continue;
      }
      const Figure page = DrawPatientSummary(summary);
      out.WriteFile("summary.png", page.EncodePng(kSummaryPngScale));
      out.WriteFile("summary.pdf", page.EncodePdf());
    } else {
      throw std::logic_error("step '" + s + "' is not available in this build");
    }
  }
  return result;
}

}  // namespace spine
