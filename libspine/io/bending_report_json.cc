#include "io/bending_report_json.h"

#include <iomanip>
#include <sstream>

#include <nlohmann/json.hpp>

#include "io/internal/json_values.h"
#include "io/internal/result_envelope.h"

#include "core/rotation.h"
#include "core/units.h"

namespace spine {
namespace {
using nlohmann::json;

json Matrix(const Eigen::Matrix3d& M) {
  json rows = json::array();
  for (int i = 0; i < 3; ++i) rows.push_back(json::array({M(i, 0), M(i, 1), M(i, 2)}));
  return rows;
}
json Vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json Segments(const std::array<std::optional<SegmentMeasures>, kNumSegmentKinds>& measures,
              const CurveSegments& segments) {
  json out = json::object();
  for (int k = 0; k < kNumSegmentKinds; ++k) {
    if (!measures[k]) continue;
    const SegmentMeasures& m = *measures[k];
    json node = {{"upper_end", LevelName(segments[k]->upper_end)},
                 {"apex", LevelName(segments[k]->apex)},
                 {"lower_end", LevelName(segments[k]->lower_end)},
                 {"ferguson_deg", units::RadToDeg(m.ferguson_rad)},
                 {"cobb_deg", units::RadToDeg(m.cobb_rad)}};
    if (m.measured_ferguson_rad) {
      node["measured_ferguson_deg"] = units::RadToDeg(*m.measured_ferguson_rad);
      node["ferguson_error_deg"] = units::RadToDeg(m.ferguson_rad - *m.measured_ferguson_rad);
    }
    out[SegmentName(m.kind)] = node;
  }
  return out;
}
}  // namespace

std::string BendingReportToJson(const SpineModel& model, const BendingReport& report,
                                const std::string& program_version, const BendModelSource& source) {
  const BendingSummary& s = report.summary;
  json doc = ResultEnvelope("libspine-bend-result", 1, program_version, model.patient_id,
                            SolveStatusName(s.status));
  doc["side"] = SideName(report.side);
  doc["message"] = s.message;
  json stiffness = {{"kind", source.kind}};
  if (source.kind != "table1") {
    stiffness["personalisation"] = source.personalisation;
    stiffness["protocol"] = source.protocol;
  }
  json factors = json::object();
  for (int k = 0; k < kNumSegmentKinds; ++k) {
    if (!model.segments[k]) continue;
    factors[SegmentName(static_cast<SegmentKind>(k))] = {{"alpha", source.factors[k].alpha},
                                                         {"beta", source.factors[k].beta}};
  }
  stiffness["segment_factors"] = factors;
  doc["stiffness_model"] = stiffness;
  doc["units"] = {{"length", "mm"},
                  {"angle", "deg"},
                  {"moment", "N*m"},
                  {"force", "N"},
                  {"stiffness", "N*m/rad"}};
  doc["amplitude"] = {{"target_deg", units::RadToDeg(report.target_amplitude_rad)},
                      {"reached_deg", units::RadToDeg(s.amplitude_rad)},
                      {"error_deg", units::RadToDeg(s.amplitude_error_rad)},
                      {"standing_deg", units::RadToDeg(report.standing_amplitude_rad)}};
  doc["equilibrium"] = {{"max_generalized_force_Nm", s.residual_moment_Nm},
                        {"newton_iterations", s.newton_iterations},
                        {"continuation_steps", s.continuation_steps},
                        {"t1_lateral_force_N", s.lateral_force_N},
                        {"t1_lateral_displacement_mm", units::MToMm(s.t1_lateral_displacement_m)}};
  doc["segments_standing"] = Segments(report.standing, model.segments);
  doc["segments_bent"] = Segments(report.bent, model.segments);
  json levels = json::array();
  json joints = json::array();
  for (int j = 0; j < kNumJoints; ++j) {
    const JointModel& joint = model.joints[j];
    const Eigen::Vector3d& M = s.moment_F_Nm[j];
    const Eigen::Matrix3d R_G_F_bent = s.pose.X_G_V[joint.inferior].linear();
    levels.push_back({{"joint", JointName(j)},
                      {"rotation_F_deg", Vec(units::RadToDeg(1.0) * s.solution.r_F_rad[j])},
                      {"moment_F_Nm", Vec(M)},
                      {"frontal_moment_Nm", M.x()},
                      {"frontal_moment_G_Nm", (R_G_F_bent * M).x()}});
    joints.push_back(
        {{"joint", JointName(j)},
         {"superior", LevelName(joint.superior)},
         {"inferior", LevelName(joint.inferior)},
         {"centre_G_mm", MmArray(joint.p_G_J_m)},
         {"R_G_F", Matrix(joint.R_G_F)},
         {"segment", joint.segment ? json(SegmentName(*joint.segment)) : json(nullptr)},
         {"K_F_Nm_per_rad", Matrix(joint.K_F)}});
  }
  doc["levels"] = levels;
  json vertebrae = json::array();
  for (Level v = 0; v < kNumVertebrae; ++v) {
    vertebrae.push_back({{"vertebra", LevelName(v)},
                         {"centre_G_mm", MmArray(model.X_G_V[v].translation())},
                         {"R_G_V", Matrix(model.X_G_V[v].linear())}});
  }
  doc["model"] = {{"description",
                   "Petit et al. 2004 flexible multibody spine: ball joints at the posterior "
                   "superior endplate of the inferior vertebra, M = K r with r the rotation "
                   "vector of R_FM in the joint frame F; L5 and pelvis fixed"},
                  {"vertebrae", vertebrae},
                  {"pelvis",
                   {{"iliac_crest_left_G_mm", MmArray(model.pelvis.iliac_crest_left)},
                    {"iliac_crest_right_G_mm", MmArray(model.pelvis.iliac_crest_right)},
                    {"sacral_plateau_centre_G_mm", MmArray(model.pelvis.sacral_plateau_centre)},
                    {"acetabulum_left_G_mm", MmArray(model.pelvis.acetabulum_left)},
                    {"acetabulum_right_G_mm", MmArray(model.pelvis.acetabulum_right)}}},
                  {"joints", joints}};
  return doc.dump(2) + "\n";
}

std::string BendingPosesToCsv(const SpineModel& model, const BendingReport& report) {
  std::ostringstream out;
  out << std::setprecision(10);
  out << "vertebra,state,x_mm,y_mm,z_mm,rot_x_deg,rot_y_deg,rot_z_deg\n";
  for (int state = 0; state < 2; ++state) {
    for (Level v = 0; v < kNumVertebrae; ++v) {
      const Eigen::Isometry3d& X = state == 0 ? model.X_G_V[v] : report.summary.pose.X_G_V[v];
      const Eigen::Vector3d p = X.translation();
      const Eigen::Vector3d a = CardanXYZ(X.linear());
      out << LevelName(v) << ',' << (state == 0 ? "standing" : "bent") << ',' << units::MToMm(p.x())
          << ',' << units::MToMm(p.y()) << ',' << units::MToMm(p.z()) << ','
          << units::RadToDeg(a.x()) << ',' << units::RadToDeg(a.y()) << ','
          << units::RadToDeg(a.z()) << '\n';
    }
  }
  return out.str();
}

}  // namespace spine
