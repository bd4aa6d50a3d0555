#include "io/patient_json.h"

#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "io/internal/json_reader.h"

#include "core/csv.h"
#include "core/error.h"
#include "core/rotation.h"
#include "core/units.h"

namespace spine {
namespace {

using nlohmann::json;

const char* kLandmarkNames[6] = {"superior_endplate_centre", "inferior_endplate_centre",
                                 "pedicle_left_superior",    "pedicle_left_inferior",
                                 "pedicle_right_superior",   "pedicle_right_inferior"};
const char* kPelvisNames[5] = {"iliac_crest_left", "iliac_crest_right", "sacral_plateau_centre",
                               "acetabulum_left", "acetabulum_right"};

// Plausible ranges that catch a file written in metres (or cm) instead of mm.
constexpr double kMinBodyHeight_mm = 5.0;
constexpr double kMaxBodyHeight_mm = 60.0;
constexpr double kMinSpineSpan_mm = 150.0;
constexpr double kMaxSpineSpan_mm = 900.0;
constexpr double kMaxCoordinate_mm = 5000.0;

// kLandmarkNames[i] / kPelvisNames[i] name LandmarkPoints(v)[i] / PelvisPoints(p)[i].
Eigen::Vector3d* Landmark(VertebraLandmarks& v, int i) { return LandmarkPoints(v)[i]; }
const Eigen::Vector3d& Landmark(const VertebraLandmarks& v, int i) {
  return *Landmark(const_cast<VertebraLandmarks&>(v), i);
}
Eigen::Vector3d* PelvisPoint(PelvisLandmarks& p, int i) { return PelvisPoints(p)[i]; }

CurveSegments ReadSegments(const JsonReader& rd, const json& node) {
  CurveSegments segments;
  std::set<std::string> names;
  for (int k = 0; k < kNumSegmentKinds; ++k) names.insert(SegmentName(static_cast<SegmentKind>(k)));
  rd.OnlyKeys(node, names, "segments",
              "segment (expected left_thoracic, right_thoracic, left_lumbar)");
  for (const auto& item : node.items()) {
    const std::string field = "segments." + item.key();
    rd.OnlyKeys(item.value(), {"upper_end", "apex", "lower_end"}, field, "field");
    CurveSegment s;
    s.kind = *ParseSegment(item.key());
    s.upper_end = rd.Vertebra(rd.Child(item.value(), "upper_end", field), field + ".upper_end");
    s.apex = rd.Vertebra(rd.Child(item.value(), "apex", field), field + ".apex");
    s.lower_end = rd.Vertebra(rd.Child(item.value(), "lower_end", field), field + ".lower_end");
    if (!(s.upper_end < s.apex && s.apex < s.lower_end)) {
      rd.Fail(field, "expected upper_end above apex above lower_end, got " +
                         LevelName(s.upper_end) + ", " + LevelName(s.apex) + ", " +
                         LevelName(s.lower_end));
    }
    segments[static_cast<int>(s.kind)] = s;
  }
  // Segments are ordered LT above RT above LL and may share end vertebrae only.
  int last_lower = -1;
  std::string last_name;
  for (const auto& s : segments) {
    if (!s) continue;
    if (s->upper_end < last_lower) {
      rd.Fail("segments." + SegmentName(s->kind),
              "overlaps " + last_name + " (upper_end " + LevelName(s->upper_end) +
                  " is above its lower_end " + LevelName(last_lower) + ")");
    }
    last_lower = s->lower_end;
    last_name = SegmentName(s->kind);
  }
  return segments;
}

BendingMeasurement ReadBending(const JsonReader& rd, const json& node, const std::string& field) {
  rd.OnlyKeys(node, {"amplitude", "ferguson", "sagittal_ferguson", "endplate_midpoints"}, field,
              "field");
  BendingMeasurement m;
  const double amplitude_deg = rd.Number(rd.Child(node, "amplitude", field), field + ".amplitude");
  if (!(std::abs(units::DegToRad(amplitude_deg)) <= kMaxBendingAmplitude_rad)) {
    rd.Fail(field + ".amplitude", "implausible bending amplitude " + ShortJsonText(amplitude_deg) +
                                      " degrees (the model bends within +-" +
                                      units::FormatDegrees(kMaxBendingAmplitude_rad) + " degrees)");
  }
  m.amplitude_rad = units::DegToRad(amplitude_deg);
  for (const char* key : {"ferguson", "sagittal_ferguson"}) {
    if (!node.contains(key)) continue;
    auto& target = std::string(key) == "ferguson" ? m.ferguson_rad : m.sagittal_ferguson_rad;
    const json& f = node[key];
    std::set<std::string> names;
    for (int k = 0; k < kNumSegmentKinds; ++k)
      names.insert(SegmentName(static_cast<SegmentKind>(k)));
    rd.OnlyKeys(f, names, field + "." + key, "segment");
    for (const auto& item : f.items()) {
      const std::string sub = field + "." + key + "." + item.key();
      const double deg = rd.Number(item.value(), sub);
      if (std::abs(deg) > 180.0) rd.Fail(sub, "implausible Ferguson angle " + ShortJsonText(deg));
      target[static_cast<int>(*ParseSegment(item.key()))] = units::DegToRad(deg);
    }
  }
  if (node.contains("endplate_midpoints")) {
    const json& mids = node["endplate_midpoints"];
    const std::string sub = field + ".endplate_midpoints";
    rd.Object(mids, sub);
    for (const auto& item : mids.items()) {
      const auto level = ParseLevel(item.key());
      if (!level) rd.Fail(sub + "." + item.key(), "unknown vertebra");
      const std::string vf = sub + "." + item.key();
      rd.OnlyKeys(item.value(), {"superior", "inferior"}, vf, "field");
      FrontalEndplateMidpoints p;
      p.superior = units::MmToM(1.0) *
                   rd.Vector<2>(rd.Child(item.value(), "superior", vf), vf + ".superior");
      p.inferior = units::MmToM(1.0) *
                   rd.Vector<2>(rd.Child(item.value(), "inferior", vf), vf + ".inferior");
      m.endplate_midpoints[*level] = p;
    }
  }
  return m;
}

void CheckScale(const JsonReader& rd, const Patient& patient) {
  for (Level v = 0; v < kNumVertebrae; ++v) {
    const VertebraLandmarks& lm = patient.vertebrae[v];
    for (int i = 0; i < 6; ++i) {
      if (Landmark(lm, i).cwiseAbs().maxCoeff() > units::MmToM(kMaxCoordinate_mm)) {
        rd.Fail("vertebrae." + LevelName(v) + "." + kLandmarkNames[i],
                "coordinate beyond 5000 mm: units must be millimetres");
      }
    }
    const double height_mm =
        units::MToMm((lm.superior_endplate_centre - lm.inferior_endplate_centre).norm());
    if (height_mm < kMinBodyHeight_mm || height_mm > kMaxBodyHeight_mm) {
      rd.Fail("vertebrae." + LevelName(v),
              "implausible vertebral body height " + std::to_string(height_mm) +
                  " mm between the endplate centres (expected 5..60 mm; are the units mm?)");
    }
  }
  const Eigen::Vector3d top = 0.5 * (patient.vertebrae[0].superior_endplate_centre +
                                     patient.vertebrae[0].inferior_endplate_centre);
  const VertebraLandmarks& l5 = patient.vertebrae[kNumVertebrae - 1];
  const Eigen::Vector3d bottom = 0.5 * (l5.superior_endplate_centre + l5.inferior_endplate_centre);
  const double span_mm = units::MToMm((top - bottom).norm());
  if (span_mm < kMinSpineSpan_mm || span_mm > kMaxSpineSpan_mm) {
    rd.Fail("vertebrae", "implausible T1-L5 distance " + std::to_string(span_mm) +
                             " mm (expected 150..900 mm; are the units mm?)");
  }
}

// Files carry 0.1 micrometre and 1e-6 degree resolution: far below any
// measurement, and short enough to read.
double RoundMm(double m) { return std::round(units::MToMm(m) * 1e4) / 1e4; }
double RoundDeg(double rad) { return std::round(units::RadToDeg(rad) * 1e6) / 1e6; }

json Array(const Eigen::Vector3d& p_m) {
  return json::array({RoundMm(p_m.x()), RoundMm(p_m.y()), RoundMm(p_m.z())});
}

// Largest plausible distance, mm, between a point read on a bending
// radiograph (a vertebra's reconstructed centre, a marker) and its standing
// position: bending moves T1 by ~100 mm; a file in metres or with swapped
// columns lands far outside.
constexpr double kMaxBendingDisplacement_mm = 300.0;

// Throws InputError(file, where) if `what` at p_mm lies farther than
// kMaxBendingDisplacement_mm from its standing position.
void CheckNearStanding(const std::string& file, const std::string& where, const std::string& what,
                       const Eigen::Vector3d& p_mm, const Eigen::Vector3d& standing_mm) {
  const double distance_mm = (p_mm - standing_mm).norm();
  if (distance_mm <= kMaxBendingDisplacement_mm) return;
  std::ostringstream msg;
  msg << what << " at (" << p_mm.transpose() << ") mm is " << static_cast<int>(distance_mm)
      << " mm from its standing position (at most " << kMaxBendingDisplacement_mm
      << " mm expected: wrong unit or columns?)";
  throw InputError(file, where, msg.str());
}

// PATIENT_DIR/bending/<side>_reconstruction.csv (docs/formats.md), if the
// file exists: vertebra, x_mm, y_mm, z_mm, rot_x_deg, rot_y_deg, rot_z_deg
// (R_G_V as intrinsic X-Y'-Z'' Cardan angles).
void ReadBendingReconstruction(const std::filesystem::path& file, const Patient& patient,
                               BendingMeasurement* m) {
  if (!std::filesystem::exists(file)) return;
  const CsvTable t = ReadCsv(file.string());
  const int name = t.Column("vertebra");
  const int cols[6] = {t.Column("x_mm"),      t.Column("y_mm"),      t.Column("z_mm"),
                       t.Column("rot_x_deg"), t.Column("rot_y_deg"), t.Column("rot_z_deg")};
  for (size_t row = 0; row < t.rows.size(); ++row) {
    const int r = static_cast<int>(row);
    const std::string where = "line " + std::to_string(t.line_numbers[r]) + ", column 'vertebra'";
    const std::optional<Level> v = ParseLevel(t.rows[r][name]);
    if (!v)
      throw InputError(t.path, where,
                       "unknown vertebra '" + t.rows[r][name] + "' (expected T1..T12, L1..L5)");
    if (m->reconstruction_X_G_V[*v])
      throw InputError(t.path, where, "vertebra " + LevelName(*v) + " given twice");
    Eigen::Vector3d p_mm, a_deg;
    for (int i = 0; i < 3; ++i) {
      p_mm[i] = t.Number(r, cols[i]);
      a_deg[i] = t.Number(r, cols[3 + i]);
    }
    const VertebraLandmarks& lm = patient.vertebrae[*v];
    const Eigen::Vector3d standing_mm =
        units::MToMm(0.5) * (lm.superior_endplate_centre + lm.inferior_endplate_centre);
    CheckNearStanding(t.path, "line " + std::to_string(t.line_numbers[r]), LevelName(*v), p_mm,
                      standing_mm);
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = FromCardanXYZ(units::DegToRad(1.0) * a_deg);
    X.translation() = units::MmToM(1.0) * p_mm;
    m->reconstruction_X_G_V[*v] = X;
  }
}

// Standing X-ray marker positions from PATIENT_DIR/scan/markers.json
// (format libspine-markers, docs/formats.md), if the file exists.
void ReadStandingMarkers(const std::filesystem::path& file, Patient* patient) {
  if (!std::filesystem::exists(file)) return;
  const JsonReader rd(file.string());
  const json doc = ParseJsonFile(file.string());
  const json& markers = rd.Array(rd.Child(doc, "markers", ""), "markers");
  for (size_t i = 0; i < markers.size(); ++i) {
    const std::string field = "markers[" + std::to_string(i) + "]";
    const std::string name = rd.String(rd.Child(markers[i], "name", field), field + ".name");
    if (patient->standing_markers_G_m.count(name))
      rd.Fail(field + ".name", "duplicate marker \"" + name + "\"");
    patient->standing_markers_G_m[name] =
        units::MmToM(1.0) *
        rd.Vector<3>(rd.Child(markers[i], "xray_G_mm", field), field + ".xray_G_mm");
  }
}

// PATIENT_DIR/bending/<side>_xray_markers.csv (marker, x_mm, y_mm, z_mm;
// three empty cells for a marker not seen), if the file exists.
void ReadBendingMarkers(const std::filesystem::path& file, const Patient& patient,
                        BendingMeasurement* m) {
  if (!std::filesystem::exists(file)) return;
  const CsvTable t = ReadCsv(file.string());
  const int name = t.Column("marker");
  const int cols[3] = {t.Column("x_mm"), t.Column("y_mm"), t.Column("z_mm")};
  for (size_t row = 0; row < t.rows.size(); ++row) {
    const int r = static_cast<int>(row);
    const std::string& marker = t.rows[r][name];
    const std::string where = "line " + std::to_string(t.line_numbers[r]);
    if (m->markers_G_m.count(marker))
      throw InputError(t.path, where, "marker '" + marker + "' given twice");
    int empty = 0;
    for (int c : cols) empty += t.rows[r][c].empty();
    if (empty == 3) continue;  // not seen on this radiograph
    Eigen::Vector3d p_mm;
    for (int i = 0; i < 3; ++i) p_mm[i] = t.Number(r, cols[i]);
    const auto standing = patient.standing_markers_G_m.find(marker);
    if (standing != patient.standing_markers_G_m.end()) {
      CheckNearStanding(t.path, where, "marker " + marker, p_mm,
                        units::MToMm(1.0) * standing->second);
    }
    m->markers_G_m[marker] = units::MmToM(1.0) * p_mm;
  }
}

}  // namespace

Patient ReadPatient(const std::string& patient_dir_or_file) {
  std::filesystem::path path(patient_dir_or_file);
  if (path.extension() != ".json") path /= "patient.json";
  const std::string file = path.string();
  const JsonReader rd(file);
  const json doc = ParseJsonFile(file);
  rd.OnlyKeys(doc,
              {"format", "format_version", "patient_id", "units", "frame", "vertebrae", "pelvis",
               "segments", "bending", "standing", "comment"},
              "", "top-level field");
  rd.Format(doc, kPatientFormatName, kPatientFormatVersion);
  const json& unit = rd.Child(doc, "units", "");
  rd.OnlyKeys(unit, {"length", "angle"}, "units", "field");
  if (rd.String(rd.Child(unit, "length", "units"), "units.length") != "mm") {
    rd.Fail("units.length", "expected \"mm\", got " + ShortJsonText(unit["length"]));
  }
  if (rd.String(rd.Child(unit, "angle", "units"), "units.angle") != "deg") {
    rd.Fail("units.angle", "expected \"deg\", got " + ShortJsonText(unit["angle"]));
  }

  Patient patient;
  patient.id = rd.String(rd.Child(doc, "patient_id", ""), "patient_id");
  // The id names the patient in every result, summary and message.
  constexpr size_t kMaxPatientIdBytes = 128;
  if (patient.id.empty() || patient.id.size() > kMaxPatientIdBytes ||
      EscapeControlCharacters(patient.id) != patient.id) {
    rd.Fail("patient_id", "expected 1 to " + std::to_string(kMaxPatientIdBytes) +
                              " bytes without control characters, got " +
                              ShortJsonText(patient.id));
  }

  const json& vertebrae = rd.Object(rd.Child(doc, "vertebrae", ""), "vertebrae");
  for (const auto& item : vertebrae.items()) {
    if (!ParseLevel(item.key())) {
      rd.Fail("vertebrae." + item.key(), "unknown vertebra name (expected T1..T12, L1..L5)");
    }
  }
  std::set<std::string> vertebra_keys(std::begin(kLandmarkNames), std::end(kLandmarkNames));
  vertebra_keys.insert("superior_endplate_depth");
  for (Level v = 0; v < kNumVertebrae; ++v) {
    const std::string field = "vertebrae." + LevelName(v);
    const json& node = rd.Child(vertebrae, LevelName(v), "vertebrae");
    rd.OnlyKeys(node, vertebra_keys, field, "landmark");
    for (int i = 0; i < 6; ++i) {
      *Landmark(patient.vertebrae[v], i) =
          units::MmToM(1.0) *
          rd.Vector<3>(rd.Child(node, kLandmarkNames[i], field), field + "." + kLandmarkNames[i]);
    }
    if (node.contains("superior_endplate_depth")) {
      const std::string sub = field + ".superior_endplate_depth";
      const double depth_mm = rd.Number(node["superior_endplate_depth"], sub);
      if (depth_mm < 5.0 || depth_mm > 80.0) {
        rd.Fail(sub,
                "implausible endplate depth " + ShortJsonText(depth_mm) + " mm (expected 5..80)");
      }
      patient.overrides[v].superior_endplate_depth_m = units::MmToM(depth_mm);
    }
  }
  const json& pelvis = rd.Child(doc, "pelvis", "");
  rd.OnlyKeys(pelvis, std::set<std::string>(std::begin(kPelvisNames), std::end(kPelvisNames)),
              "pelvis", "landmark");
  for (int i = 0; i < 5; ++i) {
    *PelvisPoint(patient.pelvis, i) =
        units::MmToM(1.0) * rd.Vector<3>(rd.Child(pelvis, kPelvisNames[i], "pelvis"),
                                         std::string("pelvis.") + kPelvisNames[i]);
  }
  CheckScale(rd, patient);
  if (doc.contains("segments")) patient.segments = ReadSegments(rd, doc["segments"]);
  if (doc.contains("bending")) {
    const json& bending = doc["bending"];
    rd.OnlyKeys(bending, {"left", "right"}, "bending", "side (expected left, right)");
    if (bending.contains("left"))
      patient.left_bending = ReadBending(rd, bending["left"], "bending.left");
    if (bending.contains("right"))
      patient.right_bending = ReadBending(rd, bending["right"], "bending.right");
  }
  // Measurements kept beside patient.json (docs/formats.md).
  ReadStandingMarkers(path.parent_path() / "scan" / "markers.json", &patient);
  const std::filesystem::path bending_dir = path.parent_path() / "bending";
  for (Side side : {Side::kLeft, Side::kRight}) {
    std::optional<BendingMeasurement>& m =
        side == Side::kLeft ? patient.left_bending : patient.right_bending;
    if (!m) continue;
    ReadBendingReconstruction(bending_dir / (SideName(side) + "_reconstruction.csv"), patient, &*m);
    ReadBendingMarkers(bending_dir / (SideName(side) + "_xray_markers.csv"), patient, &*m);
  }
  return patient;
}

std::string PatientToJson(const Patient& patient) {
  json doc;
  doc["format"] = kPatientFormatName;
  doc["format_version"] = kPatientFormatVersion;
  doc["patient_id"] = patient.id;
  doc["units"] = {{"length", "mm"}, {"angle", "deg"}};
  doc["frame"] = "X-ray frame: X anterior, Y left, Z cephalad";
  json vertebrae = json::object();
  for (Level v = 0; v < kNumVertebrae; ++v) {
    json node;
    for (int i = 0; i < 6; ++i) node[kLandmarkNames[i]] = Array(Landmark(patient.vertebrae[v], i));
    if (patient.overrides[v].superior_endplate_depth_m) {
      node["superior_endplate_depth"] = RoundMm(*patient.overrides[v].superior_endplate_depth_m);
    }
    vertebrae[LevelName(v)] = node;
  }
  doc["vertebrae"] = vertebrae;
  json pelvis;
  for (int i = 0; i < 5; ++i) {
    pelvis[kPelvisNames[i]] = Array(*PelvisPoint(const_cast<PelvisLandmarks&>(patient.pelvis), i));
  }
  doc["pelvis"] = pelvis;
  json segments = json::object();
  for (const auto& s : patient.segments) {
    if (!s) continue;
    segments[SegmentName(s->kind)] = {{"upper_end", LevelName(s->upper_end)},
                                      {"apex", LevelName(s->apex)},
                                      {"lower_end", LevelName(s->lower_end)}};
  }
  doc["segments"] = segments;
  json bending = json::object();
  for (Side side : {Side::kLeft, Side::kRight}) {
    const auto& m = patient.bending(side);
    if (!m) continue;
    json node;
    node["amplitude"] = RoundDeg(m->amplitude_rad);
    json ferguson = json::object();
    for (int k = 0; k < kNumSegmentKinds; ++k) {
      if (m->ferguson_rad[k]) {
        ferguson[SegmentName(static_cast<SegmentKind>(k))] = RoundDeg(*m->ferguson_rad[k]);
      }
    }
    node["ferguson"] = ferguson;
    json sagittal = json::object();
    for (int k = 0; k < kNumSegmentKinds; ++k) {
      if (m->sagittal_ferguson_rad[k]) {
        sagittal[SegmentName(static_cast<SegmentKind>(k))] = RoundDeg(*m->sagittal_ferguson_rad[k]);
      }
    }
    if (!sagittal.empty()) node["sagittal_ferguson"] = sagittal;
    json mids = json::object();
    for (Level v = 0; v < kNumVertebrae; ++v) {
      const auto& p = m->endplate_midpoints[v];
      if (!p) continue;
      mids[LevelName(v)] = {{"superior", {RoundMm(p->superior.x()), RoundMm(p->superior.y())}},
                            {"inferior", {RoundMm(p->inferior.x()), RoundMm(p->inferior.y())}}};
    }
    if (!mids.empty()) node["endplate_midpoints"] = mids;
    bending[SideName(side)] = node;
  }
  doc["bending"] = bending;
  return doc.dump(2) + "\n";
}

}  // namespace spine
