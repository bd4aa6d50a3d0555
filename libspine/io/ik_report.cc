#include "io/ik_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "io/internal/result_envelope.h"

#include "anatomy/level.h"
#include "core/provenance.h"
#include "core/rotation.h"
#include "core/units.h"
#include "ik/ik_frame.h"

namespace spine {
namespace {

namespace fs = std::filesystem;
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

namespace {

// The rows of spine-ik's tables, shared by the whole-trial strings and the
// streamed files so that both are the same bytes.

void WritePosesCsvHeader(std::ostream& out) {
  out << "frame,time_s,vertebra,x_mm,y_mm,z_mm,cardan_x_deg,cardan_y_deg,cardan_z_deg,status\n";
}

void WritePosesCsvRows(std::ostream& out, int frame_number, double time_s,
                       const IkFrameResult& fr) {
  const std::string status = IkFrameStatusName(fr.status);
  for (int v = 0; v < kNumVertebrae; ++v) {
    const Eigen::Isometry3d& X = fr.X_G_B[v];
    const Eigen::Vector3d a = CardanXYZ(X.linear());
    out << frame_number << ',' << Fixed(time_s) << ',' << LevelName(v);
    for (int k = 0; k < 3; ++k) out << ',' << Fixed(units::MToMm(X.translation()[k]));
    for (int k = 0; k < 3; ++k) out << ',' << Fixed(units::RadToDeg(a[k]));
    out << ',' << status << '\n';
  }
}

void WriteStoHeader(std::ostream& out, int rows) {
  const int columns = 1 + 6 * kNumAvatarBodies;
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
}

void WriteStoRow(std::ostream& out, double time_s, const IkFrameResult& fr) {
  out << Fixed(time_s);
  for (int b = 0; b < kNumAvatarBodies; ++b) {
    const Eigen::Isometry3d& X = fr.X_G_B[b];
    const Eigen::Vector3d a = CardanXYZ(X.linear());
    for (int k = 0; k < 3; ++k) out << '\t' << Fixed(units::MToMm(X.translation()[k]));
    for (int k = 0; k < 3; ++k) out << '\t' << Fixed(units::RadToDeg(a[k]));
  }
  out << '\n';
}

void WriteMarkerErrorsHeader(std::ostream& out, const AvatarModel& model) {
  out << "frame,time_s,status,markers_used,rms_mm,max_mm";
  for (const AvatarMarker& m : model.markers()) out << ',' << m.name << "_mm";
  out << '\n';
}

void WriteMarkerErrorsRow(std::ostream& out, const AvatarModel& model, int frame_number,
                          double time_s, const IkFrameResult& fr) {
  out << frame_number << ',' << Fixed(time_s) << ',' << IkFrameStatusName(fr.status) << ','
      << fr.markers_used << ',' << Fixed(units::MToMm(fr.marker_rms_m)) << ','
      << Fixed(units::MToMm(fr.marker_max_m));
  for (int i = 0; i < model.num_markers(); ++i) {
    const double e =
        i < static_cast<int>(fr.marker_error_m.size()) ? fr.marker_error_m[i] : std::nan("");
    out << ',' << Fixed(units::MToMm(e));
  }
  out << '\n';
}

}  // namespace

std::string IkPosesToCsv(const AvatarModel& /*model*/, const MarkerTrial& trial,
                         const IkTrialRun& run) {
  std::ostringstream out;
  WritePosesCsvHeader(out);
  for (std::size_t f = 0; f < run.result.frames.size(); ++f)
    WritePosesCsvRows(out, trial.frame_numbers[f], trial.times_s[f], run.result.frames[f]);
  return out.str();
}

std::string IkPosesToSto(const AvatarModel& /*model*/, const MarkerTrial& trial,
                         const IkTrialRun& run) {
  const int rows = static_cast<int>(run.result.frames.size());
  std::ostringstream out;
  WriteStoHeader(out, rows);
  for (int f = 0; f < rows; ++f) WriteStoRow(out, trial.times_s[f], run.result.frames[f]);
  return out.str();
}

std::string IkMarkerErrorsToCsv(const AvatarModel& model, const MarkerTrial& trial,
                                const IkTrialRun& run) {
  std::ostringstream out;
  WriteMarkerErrorsHeader(out, model);
  for (std::size_t f = 0; f < run.result.frames.size(); ++f) {
    WriteMarkerErrorsRow(out, model, trial.frame_numbers[f], trial.times_s[f],
                         run.result.frames[f]);
  }
  return out.str();
}

struct IkTableWriter::Impl {
  Impl(const std::string& folder, const AvatarModel& m, std::optional<int> n)
      : model(m),
        num_frames(n),
        csv_path((fs::path(folder) / "poses.csv").string()),
        sto_path((fs::path(folder) / "poses.sto").string()),
        sto_rows_path((fs::path(folder) / kIkStoRowsFile).string()),
        errors_path((fs::path(folder) / "marker_errors.csv").string()) {}

  void Open(std::ofstream* out, const std::string& path) {
    out->open(path, std::ios::binary | std::ios::trunc);
    Check(*out, path);
  }
  static void Check(const std::ostream& out, const std::string& path) {
    if (!out) throw std::runtime_error("cannot write " + path);
  }
  const std::string& sto_target() const { return num_frames ? sto_path : sto_rows_path; }

  const AvatarModel& model;
  std::optional<int> num_frames;
  std::string csv_path, sto_path, sto_rows_path, errors_path;
  std::ofstream csv, sto, errors;
  int rows = 0;
  bool finished = false;
};

IkTableWriter::IkTableWriter(const std::string& folder, const AvatarModel& model,
                             std::optional<int> num_frames)
    : impl_(std::make_unique<Impl>(folder, model, num_frames)) {
  Impl& s = *impl_;
  s.Open(&s.csv, s.csv_path);
  s.Open(&s.sto, s.sto_target());
  s.Open(&s.errors, s.errors_path);
  WritePosesCsvHeader(s.csv);
  if (num_frames) WriteStoHeader(s.sto, *num_frames);
  WriteMarkerErrorsHeader(s.errors, model);
  Impl::Check(s.csv, s.csv_path);
  Impl::Check(s.sto, s.sto_target());
  Impl::Check(s.errors, s.errors_path);
}

IkTableWriter::~IkTableWriter() = default;

void IkTableWriter::Add(int frame_number, double time_s, const IkFrameResult& result) {
  Impl& s = *impl_;
  if (s.finished) throw std::logic_error("IkTableWriter::Add after Finish");
  WritePosesCsvRows(s.csv, frame_number, time_s, result);
  WriteStoRow(s.sto, time_s, result);
  WriteMarkerErrorsRow(s.errors, s.model, frame_number, time_s, result);
  ++s.rows;
  Impl::Check(s.csv, s.csv_path);
  Impl::Check(s.sto, s.sto_target());
  Impl::Check(s.errors, s.errors_path);
}

void IkTableWriter::Finish() {
  Impl& s = *impl_;
  if (s.finished) throw std::logic_error("IkTableWriter::Finish called twice");
  s.finished = true;
  if (s.num_frames && *s.num_frames != s.rows) {
    throw std::logic_error("IkTableWriter: " + std::to_string(s.rows) + " frames written, " +
                           std::to_string(*s.num_frames) + " announced in poses.sto");
  }
  s.csv.close();
  Impl::Check(s.csv, s.csv_path);
  s.sto.close();
  Impl::Check(s.sto, s.sto_target());
  s.errors.close();
  Impl::Check(s.errors, s.errors_path);
  if (s.num_frames) return;
  // The header, now that the rows are counted, then the rows.
  std::ofstream sto;
  s.Open(&sto, s.sto_path);
  WriteStoHeader(sto, s.rows);
  std::ifstream rows(s.sto_rows_path, std::ios::binary);
  if (!rows) throw std::runtime_error("cannot read " + s.sto_rows_path);
  if (s.rows > 0) sto << rows.rdbuf();
  sto.close();
  Impl::Check(sto, s.sto_path);
  rows.close();
  std::error_code ec;
  fs::remove(s.sto_rows_path, ec);
  if (ec) throw std::runtime_error("cannot remove " + s.sto_rows_path + ": " + ec.message());
}

namespace {

json X_GL_ToJson(const Eigen::Isometry3d& X_GL) {
  json rows = json::array();
  for (int r = 0; r < 4; ++r) {
    json row = json::array();
    for (int c = 0; c < 4; ++c) {
      const double v = X_GL.matrix()(r, c);
      row.push_back(c == 3 && r < 3 ? units::MToMm(v) : v);
    }
    rows.push_back(row);
  }
  return rows;
}

json TrialFrameFitToJson(const TrialFrameFit& fit) {
  const MarkerRegistrationResult& r = fit.registration;
  json residual = json::object();
  double max_m = 0.0;
  for (const auto& [name, d] : r.residual_m) {
    residual[name] = units::MToMm(d);
    max_m = std::max(max_m, d);
  }
  json doc = {{"on", fit.what},
              {"status", MarkerRegistrationStatusName(r.status)},
              {"markers", fit.num_markers},
              {"inliers", r.inlier_names},
              {"outliers", r.outlier_names},
              {"inlier_rms_mm", units::MToMm(r.inlier_rms_m)},
              {"max_residual_mm", units::MToMm(max_m)},
              {"rotation_deg", units::RadToDeg(fit.rotation_rad)},
              {"shift_mm", units::MToMm(fit.shift_m)},
              {"residual_mm", residual}};
  if (fit.frame_number) doc["frame"] = *fit.frame_number;
  return doc;
}

}  // namespace

std::string IkTrialSummaryToJson(const AvatarModel& model, const std::string& trial_file,
                                 const IkTrialSummary& r, const std::string& program_version,
                                 const std::string& avatar_path, const TrialFrameResolution* frame,
                                 const MarkerMapApplication* labels,
                                 const std::string& marker_map_path) {
  const std::string status =
      r.num_converged == r.num_frames ? "ok" : (r.num_converged > 0 ? "partial" : "failed");
  json doc = ResultEnvelope("libspine-ik-result", 1, program_version, model.patient_id(), status);
  doc["trial"] = PathRelativeToOutput(trial_file);
  if (!avatar_path.empty()) doc["avatar"] = PathRelativeToOutput(avatar_path);
  doc["units"] = {{"length", "mm"}, {"angle", "deg"}};
  doc["frames"] = r.num_frames;
  doc["frames_converged"] = r.num_converged;
  doc["frames_not_solved"] = r.num_not_solved;
  doc["frames_failed"] = r.num_failed;
  json by_status = json::object();
  for (const auto& [s, n] : r.num_by_status) by_status[IkFrameStatusName(s)] = n;
  doc["frames_by_status"] = by_status;
  doc["message"] = r.message;
  doc["mean_rms_mm"] = MmOrNull(r.mean_rms_m);
  doc["max_marker_error_mm"] = units::MToMm(r.max_error_m);
  doc["wall_time_s"] = r.wall_time_s;
  doc["frames_per_second"] = r.frames_per_second;
  json solver = {{"smoother", IkSmootherName(r.smoother)}};
  if (r.smoother == IkSmoother::kWindow) {
    solver["window_frames"] = r.window.window_frames;
    solver["overlap_frames"] = r.window.overlap_frames;
  }
  doc["ik_solver"] = solver;
  doc["avatar_markers_absent_from_trial"] = r.model_markers_absent;
  doc["trial_markers_ignored"] = r.trial_markers_unused;
  json failed = json::array();
  for (const IkFrameFailure& f : r.failures) {
    failed.push_back({{"frame", f.frame_number},
                      {"status", IkFrameStatusName(f.status)},
                      {"message", f.message}});
  }
  doc["frames_not_converged"] = failed;
  doc["frames_not_converged_unlisted"] = r.num_unlisted_failures();
  if (frame) {
    json f = {{"trial_frame", frame->TrialFrameName()},
              {"method", frame->method},
              {"how", frame->how},
              {"X_GL", X_GL_ToJson(frame->X_GL)},
              {"X_GL_units", "rotation dimensionless, translation mm; p_G = X_GL p_L"}};
    if (!frame->source.empty()) f["source"] = PathRelativeToOutput(frame->source);
    if (frame->registration) f["registration"] = TrialFrameFitToJson(*frame->registration);
    if (frame->check) f["check"] = TrialFrameFitToJson(*frame->check);
    doc["trial_frame"] = f;
  }
  if (labels && !marker_map_path.empty()) {
    json mapped = json::object();
    for (const auto& [lab, avatar] : labels->mapped) mapped[lab] = avatar;
    doc["marker_map"] = {{"file", PathRelativeToOutput(marker_map_path)},
                         {"mapped", mapped},
                         {"map_labels_absent_from_trial", labels->map_labels_absent_from_trial},
                         {"trial_labels_unmapped", labels->labels_unmapped}};
  }
  return doc.dump(2) + "\n";
}

}  // namespace spine
