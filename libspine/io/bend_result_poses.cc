#include "io/bend_result_poses.h"

#include <array>
#include <cmath>
#include <filesystem>
#include <sstream>

#include <nlohmann/json.hpp>

#include "io/internal/json_reader.h"
#include "io/internal/plausible_values.h"

#include "core/csv.h"
#include "core/error.h"
#include "core/rotation.h"
#include "core/units.h"

namespace spine {
namespace {

using nlohmann::json;

/// An amplitude or a Ferguson angle is an angle between two lines of the
/// frontal plane: within +-180 deg.
constexpr double kMaxFrontalAngle_deg = 180.0;

void CheckRotation(const Eigen::Matrix3d& R, const std::string& file, const std::string& field) {
  const double off = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (off > kRotationFileTolerance || R.determinant() < 0.0) {
    std::ostringstream what;
    what << "not a rotation matrix (|R^T R - I| = " << off << ", det = " << R.determinant() << ")";
    throw InputError(file, field, what.str());
  }
}

// Each level exactly once.
void CheckComplete(const std::array<bool, kNumVertebrae>& seen, const std::string& file,
                   const std::string& field) {
  for (Level v = 0; v < kNumVertebrae; ++v) {
    if (!seen[v]) throw InputError(file, field, "vertebra " + LevelName(v) + " missing");
  }
}

SpinePose ReadStanding(const JsonReader& rd, const json& doc) {
  if (!doc.contains("model") || !doc["model"].is_object() || !doc["model"].contains("vertebrae") ||
      !doc["model"]["vertebrae"].is_array()) {
    rd.Fail("model.vertebrae", "missing (expected an array of 17 vertebrae)");
  }
  const json& list = doc["model"]["vertebrae"];
  SpinePose pose;
  std::array<bool, kNumVertebrae> seen{};
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string at = "model.vertebrae[" + std::to_string(i) + "]";
    const json& node = list[i];
    const Level level = rd.ListedVertebra(node, at, &seen);
    const std::string name = LevelName(level);
    const std::string field = "model.vertebrae." + name;
    if (!node.contains("centre_G_mm")) rd.Fail(field + ".centre_G_mm", "missing");
    if (!node.contains("R_G_V")) rd.Fail(field + ".R_G_V", "missing");
    const Eigen::Vector3d centre_mm = rd.Vector<3>(node["centre_G_mm"], field + ".centre_G_mm");
    CheckCoordinatesMm(rd.file(), field + ".centre_G_mm", centre_mm);
    const json& rows = node["R_G_V"];
    if (!rows.is_array() || rows.size() != 3) {
      rd.Fail(field + ".R_G_V", "expected 3 rows of 3 numbers, got " + ShortJsonText(rows));
    }
    Eigen::Matrix3d R;
    for (int r = 0; r < 3; ++r) R.row(r) = rd.Vector<3>(rows[r], field + ".R_G_V").transpose();
    CheckRotation(R, rd.file(), field + ".R_G_V");
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = R;
    X.translation() = units::MmToM(1.0) * centre_mm;
    pose.X_G_V[level] = X;
  }
  CheckComplete(seen, rd.file(), "model.vertebrae");
  return pose;
}

SpinePose ReadBent(const std::string& path) {
  if (!std::filesystem::exists(path)) {
    throw InputError(path, "", "missing: the bent pose is read from poses.csv beside result.json");
  }
  const CsvTable table = ReadCsv(path);
  const int c_vertebra = table.Column("vertebra"), c_state = table.Column("state");
  const std::array<int, 6> c = {table.Column("x_mm"),      table.Column("y_mm"),
                                table.Column("z_mm"),      table.Column("rot_x_deg"),
                                table.Column("rot_y_deg"), table.Column("rot_z_deg")};
  SpinePose pose;
  std::array<bool, kNumVertebrae> seen{};
  for (int row = 0; row < static_cast<int>(table.rows.size()); ++row) {
    const std::string at = "line " + std::to_string(table.line_numbers[row]);
    const std::string& state = table.rows[row][c_state];
    if (state != "bent" && state != "standing") {
      throw InputError(path, at + ", column 'state'",
                       "expected 'standing' or 'bent', got '" + state + "'");
    }
    if (state != "bent") continue;
    const std::string& name = table.rows[row][c_vertebra];
    const std::optional<Level> level = ParseLevel(name);
    if (!level)
      throw InputError(path, at + ", column 'vertebra'", "unknown vertebra '" + name + "'");
    if (seen[*level])
      throw InputError(path, at + ", column 'vertebra'", "duplicate bent row for " + name);
    seen[*level] = true;
    Eigen::Vector3d p_mm, angles_deg;
    for (int k = 0; k < 3; ++k) {
      p_mm(k) = table.Number(row, c[k]);
      angles_deg(k) = table.Number(row, c[3 + k]);
    }
    CheckCoordinatesMm(path, at + ", columns x_mm..z_mm", p_mm);
    CheckCardanDeg(path, at + ", columns rot_x_deg..rot_z_deg", angles_deg);
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = FromCardanXYZ(units::DegToRad(1.0) * angles_deg);
    X.translation() = units::MmToM(1.0) * p_mm;
    pose.X_G_V[*level] = X;
  }
  CheckComplete(seen, path, "state 'bent'");
  return pose;
}

std::optional<PelvisLandmarks> ReadPelvis(const JsonReader& rd, const json& doc) {
  if (!doc["model"].contains("pelvis")) return std::nullopt;
  const json& node = rd.Object(doc["model"]["pelvis"], "model.pelvis");
  PelvisLandmarks pelvis;
  const std::pair<const char*, Eigen::Vector3d*> points[] = {
      {"iliac_crest_left_G_mm", &pelvis.iliac_crest_left},
      {"iliac_crest_right_G_mm", &pelvis.iliac_crest_right},
      {"sacral_plateau_centre_G_mm", &pelvis.sacral_plateau_centre},
      {"acetabulum_left_G_mm", &pelvis.acetabulum_left},
      {"acetabulum_right_G_mm", &pelvis.acetabulum_right}};
  for (const auto& [name, point] : points) {
    const std::string field = std::string("model.pelvis.") + name;
    const Eigen::Vector3d p_mm = rd.Vector<3>(rd.Child(node, name, "model.pelvis"), field);
    CheckCoordinatesMm(rd.file(), field, p_mm);
    *point = units::MmToM(1.0) * p_mm;
  }
  return pelvis;
}

void ReadAmplitudes(const JsonReader& rd, const json& doc, BendResultPoses* out) {
  if (!doc.contains("amplitude")) return;
  const json& node = rd.Object(doc["amplitude"], "amplitude");
  const std::pair<const char*, double*> values[] = {{"reached_deg", &out->amplitude_rad},
                                                    {"target_deg", &out->target_amplitude_rad},
                                                    {"standing_deg", &out->standing_amplitude_rad}};
  for (const auto& [name, value] : values) {
    if (!node.contains(name)) continue;
    const std::string field = std::string("amplitude.") + name;
    const double deg = rd.Number(node[name], field);
    if (std::abs(deg) > kMaxFrontalAngle_deg) {
      rd.Fail(field, "implausible angle " + ShortJsonText(node[name]) + " deg");
    }
    *value = units::DegToRad(deg);
  }
}

void ReadBentSegments(const JsonReader& rd, const json& doc, BendResultPoses* out) {
  if (!doc.contains("segments_bent")) return;
  const json& node = rd.Object(doc["segments_bent"], "segments_bent");
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string at = "segments_bent." + it.key();
    const std::optional<SegmentKind> kind = ParseSegment(it.key());
    if (!kind) rd.Fail(at, "unknown segment '" + it.key() + "'");
    const json& entry = rd.Object(it.value(), at);
    CurveSegment seg;
    seg.kind = *kind;
    seg.upper_end = rd.Vertebra(rd.Child(entry, "upper_end", at), at + ".upper_end");
    seg.apex = rd.Vertebra(rd.Child(entry, "apex", at), at + ".apex");
    seg.lower_end = rd.Vertebra(rd.Child(entry, "lower_end", at), at + ".lower_end");
    if (!(seg.upper_end < seg.apex && seg.apex < seg.lower_end)) {
      rd.Fail(at, "expected upper_end < apex < lower_end, got " + LevelName(seg.upper_end) + ", " +
                      LevelName(seg.apex) + ", " + LevelName(seg.lower_end));
    }
    const double deg = rd.Number(rd.Child(entry, "ferguson_deg", at), at + ".ferguson_deg");
    if (std::abs(deg) > kMaxFrontalAngle_deg) {
      rd.Fail(at + ".ferguson_deg", "implausible angle " + ShortJsonText(entry["ferguson_deg"]));
    }
    const int k = static_cast<int>(*kind);
    out->segments[k] = seg;
    out->bent_ferguson_rad[k] = units::DegToRad(deg);
  }
}

}  // namespace

BendResultPoses ReadBendResultPoses(const std::string& result_json_path) {
  const JsonReader rd(result_json_path);
  const json doc = ParseJsonFile(result_json_path);
  if (!doc.is_object()) rd.Fail("", "expected a JSON object");
  if (doc.contains("format") && doc["format"] != "libspine-bend-result") {
    rd.Fail("format", "expected \"libspine-bend-result\", got " + ShortJsonText(doc["format"]));
  }
  if (doc.contains("units") && doc["units"].is_object() && doc["units"].contains("length") &&
      doc["units"]["length"] != "mm") {
    rd.Fail("units.length", "expected \"mm\", got " + ShortJsonText(doc["units"]["length"]));
  }
  BendResultPoses out;
  if (doc.contains("patient_id") && doc["patient_id"].is_string())
    out.patient_id = doc["patient_id"];
  if (doc.contains("side") && doc["side"].is_string()) out.side = doc["side"];
  out.standing = ReadStanding(rd, doc);
  out.pelvis = ReadPelvis(rd, doc);
  ReadAmplitudes(rd, doc, &out);
  ReadBentSegments(rd, doc, &out);
  out.poses_csv_path =
      (std::filesystem::path(result_json_path).parent_path() / "poses.csv").string();
  out.bent = ReadBent(out.poses_csv_path);
  return out;
}

}  // namespace spine
