#include "io/phantom_json.h"

#include <filesystem>
#include <iomanip>
#include <sstream>

#include <nlohmann/json.hpp>

#include "io/internal/result_envelope.h"

#include "core/output_dir.h"
#include "core/rotation.h"
#include "core/units.h"
#include "io/patient_json.h"

namespace spine {
namespace {
using nlohmann::json;
json OptDeg(const std::optional<double>& rad) {
  return rad ? json(units::RadToDeg(*rad)) : json(nullptr);
}
}  // namespace

std::string PhantomTruthToJson(const PhantomTruth& t, const std::string& program_version) {
  json doc = ResultEnvelope("libspine-phantom-truth", 1, program_version);
  doc["seed"] = t.seed;
  doc["units"] = {{"length", "mm"}, {"angle", "deg"}};
  json effects = json::array();
  for (HiddenEffect e : t.effects) effects.push_back(HiddenEffectName(e));
  doc["hidden_effects"] = effects;
  json alpha = json::object();
  for (int k = 0; k < kNumSegmentKinds; ++k)
    alpha[SegmentName(static_cast<SegmentKind>(k))] = t.alpha[k];
  doc["alpha"] = alpha;
  doc["beta"] = t.beta;
  doc["spring_stiffening_per_rad2"] = t.spring_stiffening_per_rad2;
  doc["pelvic_tilt_per_amplitude"] = t.pelvic_tilt_per_amplitude;
  json levels = json::array();
  for (int j = 0; j < kNumJoints; ++j) {
    const Eigen::Vector3d o = units::MToMm(1.0) * t.joint_offset_G_m[j];
    levels.push_back({{"joint", JointName(j)},
                      {"level_factor", t.level_factor[j]},
                      {"sagittal_factor", t.sagittal_factor[j]},
                      {"joint_offset_G_mm", {o.x(), o.y(), o.z()}}});
  }
  doc["joints"] = levels;
  doc["spec"] = {{"kyphosis_deg", units::RadToDeg(t.spec.kyphosis_rad)},
                 {"lordosis_deg", units::RadToDeg(t.spec.lordosis_rad)},
                 {"coronal_balance_mm", units::MToMm(t.spec.coronal_balance_m)},
                 {"size_scale", t.spec.size_scale}};
  json curves = json::array();
  for (const CoronalCurveSpec& c : t.spec.curves) {
    curves.push_back({{"segment", SegmentName(c.segment.kind)},
                      {"cobb_parameter_deg", units::RadToDeg(c.cobb_rad)},
                      {"apical_rotation_deg", units::RadToDeg(c.apical_rotation_rad)}});
  }
  doc["spec"]["curves"] = curves;
  json sides = json::object();
  for (int s = 0; s < 2; ++s) {
    json ferguson = json::object();
    for (int k = 0; k < kNumSegmentKinds; ++k) {
      const std::string name = SegmentName(static_cast<SegmentKind>(k));
      ferguson[name] = OptDeg(t.ferguson_rad[s][k]);
    }
    json poses = json::array();
    for (Level v = 0; v < kNumVertebrae; ++v) {
      const Eigen::Isometry3d& X = t.bent_X_G_V[s][v];
      const Eigen::Vector3d p = units::MToMm(1.0) * X.translation();
      const Eigen::Vector3d a = units::RadToDeg(1.0) * CardanXYZ(X.linear());
      poses.push_back({{"vertebra", LevelName(v)},
                       {"centre_G_mm", {p.x(), p.y(), p.z()}},
                       {"cardan_xyz_deg", {a.x(), a.y(), a.z()}}});
    }
    sides[s == 0 ? "left" : "right"] = {{"amplitude_deg", units::RadToDeg(t.amplitude_rad[s])},
                                        {"ferguson_deg", ferguson},
                                        {"t1_motion_ratio", t.t1_motion_ratio[s]},
                                        {"vertebra_poses", poses}};
  }
  doc["bending"] = sides;
  return doc.dump(2) + "\n";
}

void WritePhantom(const Phantom& phantom, const std::string& patient_dir,
                  const std::string& program_version,
                  const std::function<void(const std::string& staging_dir)>& extra,
                  const OutputPolicy& policy) {
  OutputDirectory out(patient_dir, policy);
  out.WriteFile("patient.json", PatientToJson(phantom.patient));
  std::filesystem::create_directory(out.PathOf("truth"));
  out.WriteFile("truth/truth.json", PhantomTruthToJson(phantom.truth, program_version));
  out.WriteFile("truth/exact_patient.json", PatientToJson(phantom.truth.exact_patient));
  std::filesystem::create_directory(out.PathOf("bending"));
  for (int s = 0; s < 2; ++s) {
    std::ostringstream csv;
    csv << std::setprecision(10) << "vertebra,x_mm,y_mm,z_mm,rot_x_deg,rot_y_deg,rot_z_deg\n";
    for (Level v = 0; v < kNumVertebrae; ++v) {
      const Eigen::Isometry3d& X = phantom.reconstructed_bent_X_G_V[s][v];
      const Eigen::Vector3d p = units::MToMm(1.0) * X.translation();
      const Eigen::Vector3d a = units::RadToDeg(1.0) * CardanXYZ(X.linear());
      csv << LevelName(v) << ',' << p.x() << ',' << p.y() << ',' << p.z() << ',' << a.x() << ','
          << a.y() << ',' << a.z() << '\n';
    }
    out.WriteFile(std::string("bending/") + (s == 0 ? "left" : "right") + "_reconstruction.csv",
                  csv.str());
  }
  if (extra) extra(out.PathOf(""));
  out.Commit();
}

}  // namespace spine
