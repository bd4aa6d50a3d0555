#include "io/avatar_file.h"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "io/internal/json_reader.h"
#include "io/internal/json_values.h"
#include "io/internal/result_envelope.h"

#include "core/error.h"
#include "core/units.h"
#include "io/patient_json.h"

namespace spine {
namespace {

using nlohmann::json;

// The point `value`, written in millimetres, in metres.
Eigen::Vector3d ReadPoint_m(const JsonReader& r, const json& value, const std::string& field) {
  return units::MmToM(1.0) * r.Vector<3>(value, field);
}

}  // namespace

std::string AvatarFileToJson(const AvatarFile& avatar, const std::string& program_version) {
  json doc =
      ResultEnvelope(kAvatarFormatName, kAvatarFormatVersion, program_version, avatar.patient_id);
  doc["units"] = {{"length", "mm"}};
  doc["frame"] =
      "body frames of the avatar (docs/ik.md); reference pose = the X-ray reconstruction";
  doc["patient"] = avatar.patient_path;
  doc["stiffness_table"] = avatar.stiffness_path;
  doc["avatar_options"] = {
      {"t12_l1_region", SpinalRegionName(avatar.avatar_options.t12_l1_region)}};
  json markers = json::array();
  for (const AvatarMarker& m : avatar.markers) {
    json influences = json::array();
    for (const MarkerInfluence& inf : m.attachment.influences) {
      influences.push_back({{"body", AvatarBodyName(inf.body)},
                            {"weight", inf.weight},
                            {"p_B_mm", MmArray(inf.p_B_m)}});
    }
    markers.push_back({{"name", m.name}, {"influences", influences}});
  }
  doc["markers"] = markers;
  const MarkerIkOptions& o = avatar.ik_options;
  json weights = json::object();
  for (const auto& [name, w] : o.marker_weights) weights[name] = w;
  doc["ik_options"] = {{"lambda_m2_per_J", o.lambda_m2_per_J},
                       {"marker_weights", weights},
                       {"excluded_markers", o.excluded_markers},
                       {"min_markers", o.min_markers},
                       {"tolerance", o.tolerance},
                       {"max_iterations", o.max_iterations},
                       {"warm_start", o.warm_start},
                       {"predict_warm_start", o.predict_warm_start},
                       {"temporal_sd_per_sqrt_s", o.temporal_sd_per_sqrt_s}};
  return doc.dump(2) + "\n";
}

AvatarFile ReadAvatarFile(const std::string& path) {
  const JsonReader r(path);
  const json doc = ParseJsonFile(path);
  r.Format(doc, kAvatarFormatName, kAvatarFormatVersion);
  AvatarFile a;
  a.patient_id = r.String(r.Child(doc, "patient_id", ""), "patient_id");
  // Relative paths are relative to the folder of avatar.json.
  const auto resolve = [&](const std::string& p) {
    const std::filesystem::path given(p);
    return given.is_absolute()
               ? p
               : (std::filesystem::path(path).parent_path() / given).lexically_normal().string();
  };
  a.patient_path = resolve(r.String(r.Child(doc, "patient", ""), "patient"));
  a.stiffness_path = resolve(r.String(r.Child(doc, "stiffness_table", ""), "stiffness_table"));
  if (doc.contains("avatar_options")) {
    const json& ao = doc["avatar_options"];
    if (ao.contains("t12_l1_region")) {
      const std::string region = r.String(ao["t12_l1_region"], "avatar_options.t12_l1_region");
      if (region == SpinalRegionName(SpinalRegion::kThoracic)) {
        a.avatar_options.t12_l1_region = SpinalRegion::kThoracic;
      } else if (region == SpinalRegionName(SpinalRegion::kLumbar)) {
        a.avatar_options.t12_l1_region = SpinalRegion::kLumbar;
      } else {
        r.Fail("avatar_options.t12_l1_region", "unknown region \"" + region + "\"");
      }
    }
  }
  const json& markers = r.Array(r.Child(doc, "markers", ""), "markers");
  for (std::size_t i = 0; i < markers.size(); ++i) {
    const std::string field = "markers[" + std::to_string(i) + "]";
    AvatarMarker m;
    m.name = r.String(r.Child(markers[i], "name", field), field + ".name");
    const json& infl = r.Array(r.Child(markers[i], "influences", field), field + ".influences");
    if (infl.empty()) r.Fail(field + ".influences", "empty");
    for (std::size_t k = 0; k < infl.size(); ++k) {
      const std::string f = field + ".influences[" + std::to_string(k) + "]";
      MarkerInfluence inf;
      const std::string body = r.String(r.Child(infl[k], "body", f), f + ".body");
      const auto b = ParseAvatarBody(body);
      if (!b) r.Fail(f + ".body", "unknown body \"" + body + "\"");
      inf.body = *b;
      inf.weight = r.Number(r.Child(infl[k], "weight", f), f + ".weight");
      inf.p_B_m = ReadPoint_m(r, r.Child(infl[k], "p_B_mm", f), f + ".p_B_mm");
      m.attachment.influences.push_back(inf);
    }
    a.markers.push_back(std::move(m));
  }
  // A file without the key predates the temporal prior: off, as it was
  // solved then (whatever MarkerIkOptions' default).
  a.ik_options.temporal_sd_per_sqrt_s = 0.0;
  if (doc.contains("ik_options")) {
    const json& o = doc["ik_options"];
    MarkerIkOptions& k = a.ik_options;
    const std::string f = "ik_options";
    if (o.contains("temporal_sd_per_sqrt_s"))
      k.temporal_sd_per_sqrt_s =
          r.Number(o["temporal_sd_per_sqrt_s"], f + ".temporal_sd_per_sqrt_s");
    if (o.contains("lambda_m2_per_J"))
      k.lambda_m2_per_J = r.Number(o["lambda_m2_per_J"], f + ".lambda_m2_per_J");
    if (o.contains("tolerance")) k.tolerance = r.Number(o["tolerance"], f + ".tolerance");
    if (o.contains("min_markers")) k.min_markers = r.Integer(o["min_markers"], f + ".min_markers");
    if (o.contains("max_iterations"))
      k.max_iterations = r.Integer(o["max_iterations"], f + ".max_iterations");
    if (o.contains("warm_start")) k.warm_start = r.Bool(o["warm_start"], f + ".warm_start");
    if (o.contains("predict_warm_start"))
      k.predict_warm_start = r.Bool(o["predict_warm_start"], f + ".predict_warm_start");
    if (o.contains("excluded_markers")) {
      for (const json& n : r.Array(o["excluded_markers"], f + ".excluded_markers")) {
        k.excluded_markers.push_back(r.String(n, f + ".excluded_markers"));
      }
    }
    if (o.contains("marker_weights")) {
      for (const auto& item : r.Object(o["marker_weights"], f + ".marker_weights").items()) {
        k.marker_weights[item.key()] = r.Number(item.value(), f + ".marker_weights." + item.key());
      }
    }
    std::string error;
    if (!k.IsValid(&error)) r.Fail(f, error);
  }
  return a;
}

AvatarModel MakeAvatarModel(const AvatarFile& avatar) {
  const Patient patient = ReadPatient(avatar.patient_path);
  const AvatarStiffnessTable stiffness = LoadAvatarStiffnessTable(avatar.stiffness_path);
  try {
    return AvatarModel(patient, stiffness, avatar.markers, avatar.avatar_options);
  } catch (const std::invalid_argument& e) {
    throw InputError("avatar", "markers", e.what());
  }
}

ScanMarkerSet ReadScanMarkers(const std::string& path) {
  const JsonReader r(path);
  const json doc = ParseJsonFile(path);
  r.Format(doc, "libspine-markers", 1);
  if (doc.contains("units")) {
    const json& u = doc["units"];
    if (u.contains("length") && r.String(u["length"], "units.length") != "mm") {
      r.Fail("units.length", "expected \"mm\", got " + ShortJsonText(u["length"]));
    }
  }
  ScanMarkerSet set;
  const json& markers = r.Array(r.Child(doc, "markers", ""), "markers");
  for (std::size_t i = 0; i < markers.size(); ++i) {
    const std::string field = "markers[" + std::to_string(i) + "]";
    const std::string name = r.String(r.Child(markers[i], "name", field), field + ".name");
    if (set.p_G_m.count(name)) r.Fail(field + ".name", "duplicate marker \"" + name + "\"");
    set.p_G_m[name] = ReadPoint_m(r, r.Child(markers[i], "xray_G_mm", field), field + ".xray_G_mm");
    set.p_S_m[name] = ReadPoint_m(r, r.Child(markers[i], "scan_S_mm", field), field + ".scan_S_mm");
  }
  if (set.p_G_m.size() < 3) r.Fail("markers", "fewer than 3 markers");
  return set;
}

}  // namespace spine
