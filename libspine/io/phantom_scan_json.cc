#include "io/phantom_scan_json.h"

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "io/internal/json_values.h"
#include "io/internal/result_envelope.h"

#include "core/error.h"
#include "core/rotation.h"
#include "core/units.h"
#include "io/trc.h"
#include "mesh/mesh_io.h"

namespace spine {
namespace {
using nlohmann::json;

void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw InputError(path.string(), "", "cannot write the file");
}
}  // namespace

std::string PhantomMarkersToJson(const PhantomScan& scan, const std::string& patient_id) {
  json doc;
  doc["format"] = "libspine-markers";
  doc["format_version"] = 1;
  doc["patient_id"] = patient_id;
  doc["units"] = {{"length", "mm"}};
  doc["frames"] = {{"G", "X-ray frame: X anterior, Y left, Z cephalad"},
                   {"S", "surface-scan frame (scan/back_surface_S.ply)"}};
  json markers = json::array();
  for (size_t i = 0; i < scan.layout.size(); ++i) {
    markers.push_back({{"name", scan.layout[i].name},
                       {"xray_G_mm", MmArray(scan.p_G_xray_m[i])},
                       {"scan_S_mm", MmArray(scan.p_S_scan_m[i])}});
  }
  doc["markers"] = markers;
  return doc.dump(2) + "\n";
}

std::string PhantomScanTruthToJson(const PhantomScan& scan, const std::string& program_version) {
  json doc = ResultEnvelope("libspine-phantom-scan-truth", 1, program_version);
  doc["units"] = {{"length", "mm"}, {"angle", "deg"}};
  json R = json::array();
  for (int r = 0; r < 3; ++r) {
    R.push_back({scan.X_SG.linear()(r, 0), scan.X_SG.linear()(r, 1), scan.X_SG.linear()(r, 2)});
  }
  const Eigen::Vector3d r_SG = units::RadToDeg(1.0) * LogSO3(scan.X_SG.linear());
  doc["X_SG"] = {{"R_SG", R},
                 {"p_SG_mm", MmArray(scan.X_SG.translation())},
                 {"rotation_vector_deg", {r_SG.x(), r_SG.y(), r_SG.z()}}};
  const ScanPoseChange& pc = scan.pose_change;
  const Eigen::Vector3d r = units::RadToDeg(1.0) * pc.rotation_G_rad;
  doc["scan_pose_change"] = {
      {"model", "p_scan = pivot + Exp(w(z) r)(p - pivot), w smoothstep from z_start to z_full"},
      {"pivot_G_mm", MmArray(pc.pivot_G_m)},
      {"rotation_vector_G_deg", {r.x(), r.y(), r.z()}},
      {"z_start_G_mm", units::MToMm(pc.z_start_m)},
      {"z_full_G_mm", units::MToMm(pc.z_full_m)}};
  json markers = json::array();
  for (size_t i = 0; i < scan.layout.size(); ++i) {
    const MarkerSpec& m = scan.layout[i];
    markers.push_back({{"name", m.name},
                       {"level", LevelName(m.level)},
                       {"on_scapula", m.on_scapula},
                       {"placement_offset_mm",
                        {units::MToMm(scan.placement_offset_m[i].x()),
                         units::MToMm(scan.placement_offset_m[i].y())}},
                       {"exact_G_mm", MmArray(scan.p_G_exact_m[i])},
                       {"pose_displacement_G_mm", MmArray(scan.pose_displacement_G_m[i])},
                       {"pose_displacement_mm", units::MToMm(scan.pose_displacement_G_m[i].norm())},
                       {"moved", static_cast<bool>(scan.moved[i])}});
  }
  doc["markers"] = markers;
  json levels = json::array();
  for (Level v = 0; v < kNumVertebrae; ++v) {
    levels.push_back({{"vertebra", LevelName(v)},
                      {"spinous_tip_G_mm", MmArray(scan.skin.spinous_tip_G_m[v])},
                      {"skin_midline_G_mm", MmArray(scan.skin.midline_G_m[v])},
                      {"soft_tissue_depth_mm", units::MToMm(scan.skin.soft_tissue_depth_m[v])},
                      {"half_width_mm", units::MToMm(scan.skin.half_width_m[v])},
                      {"rib_hump_mm", units::MToMm(scan.skin.rib_hump_m[v])},
                      {"rib_hump_side", scan.skin.rib_hump_side[v] > 0   ? "left"
                                        : scan.skin.rib_hump_side[v] < 0 ? "right"
                                                                         : "none"}});
  }
  doc["skin"] = {{"mesh", "truth/skin_G.ply (X-ray pose, frame G, mm)"},
                 {"vertices", scan.skin.mesh_G.NumVertices()},
                 {"faces", scan.skin.mesh_G.NumFaces()},
                 {"levels", levels}};
  return doc.dump(2) + "\n";
}

std::string TrialPosesToCsv(const PhantomMarkerTrial& trial) {
  std::string s =
      "frame,time_s,vertebra,x_G_mm,y_G_mm,z_G_mm,cardan_x_deg,cardan_y_deg,cardan_z_deg\n";
  for (size_t f = 0; f < trial.X_G_V.size(); ++f) {
    for (Level v = 0; v < kNumVertebrae; ++v) {
      const Eigen::Isometry3d& X = trial.X_G_V[f][v];
      const Eigen::Vector3d p = units::MToMm(1.0) * X.translation();
      const Eigen::Vector3d a = units::RadToDeg(1.0) * CardanXYZ(X.linear());
      s += fmt::format("{},{:.4f},{},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f}\n",
                       trial.trial.frame_numbers[f], trial.trial.times_s[f], LevelName(v), p.x(),
                       p.y(), p.z(), a.x(), a.y(), a.z());
    }
  }
  return s;
}

void WritePhantomScan(const PhantomScan& scan, const PhantomMarkerTrial& trial,
                      const std::string& patient_id, const std::string& patient_dir,
                      const std::string& program_version) {
  const std::filesystem::path dir(patient_dir);
  std::filesystem::create_directories(dir / "scan");
  std::filesystem::create_directories(dir / "trials");
  std::filesystem::create_directories(dir / "truth");
  constexpr double kMillimetre_m = 1e-3;
  WriteMesh(scan.scan_mesh_S, (dir / "scan" / "back_surface_S.ply").string(),
            MeshFileFormat::kPlyAscii, kMillimetre_m);
  WriteText(dir / "scan" / "markers.json", PhantomMarkersToJson(scan, patient_id));
  WriteTrc((dir / "trials" / "lateral_bending.trc").string(), trial.trial, TrcUnits::kMillimetres);
  WriteMesh(scan.skin.mesh_G, (dir / "truth" / "skin_G.ply").string(), MeshFileFormat::kPlyAscii,
            kMillimetre_m);
  WriteText(dir / "truth" / "scan_truth.json", PhantomScanTruthToJson(scan, program_version));
  WriteText(dir / "truth" / "lateral_bending_poses.csv", TrialPosesToCsv(trial));
  json t = ResultEnvelope("libspine-phantom-trial-truth", 1, program_version);
  t["trial"] = "trials/lateral_bending.trc";
  t["poses"] = "truth/lateral_bending_poses.csv";
  t["units"] = {{"length", "mm"}};
  t["frames"] = trial.trial.num_frames();
  t["rate_Hz"] = trial.trial.data_rate_Hz;
  t["profile"] = "bending fraction sin(2 pi t / T): + left, - right";
  t["scapular_marker_sliding"] = trial.scapular_sliding;
  t["max_artefact_mm"] = units::MToMm(trial.max_artefact_m);
  t["missing_samples"] = trial.missing_samples;
  t["gap"] = {{"marker", trial.gap_marker >= 0 ? scan.layout[trial.gap_marker].name : ""},
              {"first_frame", trial.gap_first_frame + 1},
              {"frames", trial.gap_frames}};
  WriteText(dir / "truth" / "lateral_bending_truth.json", t.dump(2) + "\n");

  // The markers as located on the bending radiographs: the trial's samples
  // at the peak of each bending (skin artefact and 1 mm noise included;
  // empty cells where the sample is missing).
  std::filesystem::create_directories(dir / "bending");
  for (Side side : {Side::kLeft, Side::kRight}) {
    const int peak = PeakBendingFrame(trial, side);
    std::ostringstream csv;
    csv << std::setprecision(10) << "marker,x_mm,y_mm,z_mm\n";
    for (int m = 0; m < trial.trial.num_markers(); ++m) {
      const Eigen::Vector3d& p = trial.trial.p_m[peak][m];
      csv << trial.trial.marker_names[m];
      if (p.allFinite()) {
        csv << ',' << units::MToMm(p.x()) << ',' << units::MToMm(p.y()) << ','
            << units::MToMm(p.z()) << '\n';
      } else {
        csv << ",,,\n";
      }
    }
    WriteText(dir / "bending" / (SideName(side) + "_xray_markers.csv"), csv.str());
  }
}

}  // namespace spine
