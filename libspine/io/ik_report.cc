#include "io/ik_report.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

#include "io/internal/result_envelope.h"

#include "anatomy/level.h"
#include "core/provenance.h"
#include "core/rotation.h"
#include "core/units.h"
#include "ik/ik_frame.h"

namespace spine {
namespace {

using nlohmann::json;

/// Fixed decimals of the text tables: 1e-6 mm and 1e-6 deg.
constexpr int kTableDecimals = 6;

std::string Fixed(double v) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", kTableDecimals, v);
  return buf;
}

json MmOrNull(double v_m) { return std::isfinite(v_m) ? json(units::MToMm(v_m)) : json(nullptr); }

json IsometryJson(const Eigen::Isometry3d& X) {
  json R = json::array();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) R.push_back(X.linear()(i, j));
  }
  const Eigen::Vector3d w = LogSO3(X.linear());
  return {{"R_row_major", R},
          {"p_mm",
           {units::MToMm(X.translation().x()), units::MToMm(X.translation().y()),
            units::MToMm(X.translation().z())}},
          {"rotation_vector_deg",
           {units::RadToDeg(w.x()), units::RadToDeg(w.y()), units::RadToDeg(w.z())}}};
}

}  // namespace

std::string AvatarBuildToJson(const AvatarBuildResult& r, const std::string& patient_id,
                              const std::string& program_version) {
  json doc = ResultEnvelope("libspine-avatar-result", 1, program_version, patient_id,
                            AvatarBuildStatusName(r.status));
  doc["units"] = {{"length", "mm"}, {"angle", "deg"}};
  doc["message"] = r.message;
  const MarkerRegistrationResult& g = r.registration;
  json residuals = json::object();
  for (const auto& [name, e] : g.residual_m) residuals[name] = units::MToMm(e);
  doc["registration"] = {{"status", MarkerRegistrationStatusName(g.status)},
                         {"message", g.message},
                         {"X_GS", IsometryJson(g.X_GS)},
                         {"inliers", g.inlier_names},
                         {"outliers", g.outlier_names},
                         {"ransac_inliers", g.ransac_inliers},
                         {"inlier_rms_mm", units::MToMm(g.inlier_rms_m)},
                         {"residual_mm", residuals}};
  doc["transfer"] = {{"status", MarkerTransferStatusName(r.transfer.status)},
                     {"max_distance_mm", units::MToMm(r.transfer.max_distance_m)}};
  const IkFrameResult& c = r.correction;
  doc["correction"] = {{"status", IkFrameStatusName(c.status)},
                       {"message", c.message},
                       {"iterations", c.iterations},
                       {"markers_used", c.markers_used},
                       {"model_energy_J", c.model_energy_J},
                       {"marker_rms_mm", units::MToMm(c.marker_rms_m)}};
  json markers = json::array();
  for (const AvatarMarkerError& e : r.markers) {
    markers.push_back({{"name", e.name},
                       {"registration_inlier", e.registration_inlier},
                       {"registration_residual_mm", units::MToMm(e.registration_residual_m)},
                       {"transfer_distance_mm", units::MToMm(e.transfer_distance_m)},
                       {"before_mm", units::MToMm(e.before_m)},
                       {"after_mm", units::MToMm(e.after_m)},
                       {"final_mm", units::MToMm(e.final_m)}});
  }
  doc["markers"] = markers;
  doc["marker_error_mm"] = {{"mean_before", units::MToMm(r.mean_before_m)},
                            {"std_before", units::MToMm(r.std_before_m)},
                            {"mean_after", units::MToMm(r.mean_after_m)},
                            {"std_after", units::MToMm(r.std_after_m)},
                            {"mean_final", units::MToMm(r.mean_final_m)}};
  return doc.dump(2) + "\n";
}

std::string AvatarMarkerErrorsToCsv(const AvatarBuildResult& r) {
  std::ostringstream out;
  out << "marker,registration_inlier,registration_residual_mm,before_mm,after_mm,final_mm\n";
  for (const AvatarMarkerError& e : r.markers) {
    out << e.name << ',' << (e.registration_inlier ? 1 : 0) << ','
        << Fixed(units::MToMm(e.registration_residual_m)) << ',' << Fixed(units::MToMm(e.before_m))
        << ',' << Fixed(units::MToMm(e.after_m)) << ',' << Fixed(units::MToMm(e.final_m)) << '\n';
  }
  return out.str();
}

std::string IkPosesToCsv(const AvatarModel& /*model*/, const MarkerTrial& trial,
                         const IkTrialRun& run) {
  std::ostringstream out;
  out << "frame,time_s,vertebra,x_mm,y_mm,z_mm,cardan_x_deg,cardan_y_deg,cardan_z_deg,status\n";
  for (std::size_t f = 0; f < run.result.frames.size(); ++f) {
    const IkFrameResult& fr = run.result.frames[f];
    const std::string status = IkFrameStatusName(fr.status);
    for (int v = 0; v < kNumVertebrae; ++v) {
      const Eigen::Isometry3d& X = fr.X_G_B[v];
      const Eigen::Vector3d a = CardanXYZ(X.linear());
      out << trial.frame_numbers[f] << ',' << Fixed(trial.times_s[f]) << ',' << LevelName(v);
      for (int k = 0; k < 3; ++k) out << ',' << Fixed(units::MToMm(X.translation()[k]));
      for (int k = 0; k < 3; ++k) out << ',' << Fixed(units::RadToDeg(a[k]));
      out << ',' << status << '\n';
    }
  }
  return out.str();
}

std::string IkPosesToSto(const AvatarModel& /*model*/, const MarkerTrial& trial,
                         const IkTrialRun& run) {
  const int rows = static_cast<int>(run.result.frames.size());
  const int columns = 1 + 6 * kNumAvatarBodies;
  std::ostringstream out;
  out << "poses\n"
      << "version=1\n"
      << "nRows=" << rows << "\n"
      << "nColumns=" << columns << "\n"
      << "inDegrees=yes\n"
      << "units: positions mm (global X-ray frame G), rotations deg (intrinsic X-Y'-Z'' of R_GB)\n"
      << "endheader\n";
  out << "time";
  static const char* kSuffix[6] = {"_x", "_y", "_z", "_rx", "_ry", "_rz"};
  for (int b = 0; b < kNumAvatarBodies; ++b) {
    for (const char* s : kSuffix) out << '\t' << AvatarBodyName(b) << s;
  }
  out << '\n';
  for (int f = 0; f < rows; ++f) {
    const IkFrameResult& fr = run.result.frames[f];
    out << Fixed(trial.times_s[f]);
    for (int b = 0; b < kNumAvatarBodies; ++b) {
      const Eigen::Isometry3d& X = fr.X_G_B[b];
      const Eigen::Vector3d a = CardanXYZ(X.linear());
      for (int k = 0; k < 3; ++k) out << '\t' << Fixed(units::MToMm(X.translation()[k]));
      for (int k = 0; k < 3; ++k) out << '\t' << Fixed(units::RadToDeg(a[k]));
    }
    out << '\n';
  }
  return out.str();
}

std::string IkMarkerErrorsToCsv(const AvatarModel& model, const MarkerTrial& trial,
                                const IkTrialRun& run) {
  std::ostringstream out;
  out << "frame,time_s,status,markers_used,rms_mm,max_mm";
  for (const AvatarMarker& m : model.markers()) out << ',' << m.name << "_mm";
  out << '\n';
  for (std::size_t f = 0; f < run.result.frames.size(); ++f) {
    const IkFrameResult& fr = run.result.frames[f];
    out << trial.frame_numbers[f] << ',' << Fixed(trial.times_s[f]) << ','
        << IkFrameStatusName(fr.status) << ',' << fr.markers_used << ','
        << Fixed(units::MToMm(fr.marker_rms_m)) << ',' << Fixed(units::MToMm(fr.marker_max_m));
    for (int i = 0; i < model.num_markers(); ++i) {
      const double e =
          i < static_cast<int>(fr.marker_error_m.size()) ? fr.marker_error_m[i] : std::nan("");
      out << ',' << Fixed(units::MToMm(e));
    }
    out << '\n';
  }
  return out.str();
}

std::string IkRunToJson(const AvatarModel& model, const MarkerTrial& trial, const IkTrialRun& run,
                        const std::string& program_version, const std::string& avatar_path) {
  const IkTrialResult& r = run.result;
  const std::string status =
      r.num_converged == trial.num_frames() ? "ok" : (r.num_converged > 0 ? "partial" : "failed");
  json doc = ResultEnvelope("libspine-ik-result", 1, program_version, model.patient_id(), status);
  doc["trial"] = PathRelativeToOutput(trial.source);
  if (!avatar_path.empty()) doc["avatar"] = PathRelativeToOutput(avatar_path);
  doc["units"] = {{"length", "mm"}, {"angle", "deg"}};
  doc["frames"] = trial.num_frames();
  doc["frames_converged"] = r.num_converged;
  doc["frames_not_solved"] = r.num_not_solved;
  doc["frames_failed"] = r.num_failed;
  doc["message"] = r.message;
  doc["mean_rms_mm"] = MmOrNull(run.mean_rms_m);
  doc["max_marker_error_mm"] = units::MToMm(run.max_error_m);
  doc["wall_time_s"] = run.wall_time_s;
  doc["frames_per_second"] = run.frames_per_second;
  doc["avatar_markers_absent_from_trial"] = r.model_markers_absent;
  doc["trial_markers_ignored"] = r.trial_markers_unused;
  json failed = json::array();
  for (std::size_t f = 0; f < r.frames.size(); ++f) {
    if (r.frames[f].IsSolutionUsable()) continue;
    failed.push_back({{"frame", trial.frame_numbers[f]},
                      {"status", IkFrameStatusName(r.frames[f].status)},
                      {"message", r.frames[f].message}});
  }
  doc["frames_not_converged"] = failed;
  return doc.dump(2) + "\n";
}

}  // namespace spine
