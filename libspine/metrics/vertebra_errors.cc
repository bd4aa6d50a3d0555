#include "metrics/vertebra_errors.h"

#include <cmath>
#include <stdexcept>

namespace spine {
namespace {

MeanSd Summarize(const std::vector<double>& values) {
  MeanSd out;
  out.count = static_cast<int>(values.size());
  if (values.empty()) return out;
  double sum = 0.0;
  for (double v : values) sum += std::abs(v);
  out.mae = sum / out.count;
  if (out.count > 1) {
    double ss = 0.0;
    for (double v : values) ss += (std::abs(v) - out.mae) * (std::abs(v) - out.mae);
    out.sd = std::sqrt(ss / (out.count - 1));
  }
  return out;
}

}  // namespace

std::string ScoreColumnTitle(ScoreColumn column) {
  switch (column) {
    case ScoreColumn::k3dDistance:
      return "3D Distance";
    case ScoreColumn::kAnteroPosterior:
      return "Anteropos.";
    case ScoreColumn::kMedioLateral:
      return "Mediolat.";
    case ScoreColumn::kInferoSuperior:
      return "Inferosup.";
    case ScoreColumn::kCoronal:
      return "Coronal";
    case ScoreColumn::kSagittal:
      return "Sagittal";
    case ScoreColumn::kAxial:
      return "Axial";
    case ScoreColumn::kPointToSurface:
      return "PtS. Distance";
  }
  return "";
}

bool IsAngleColumn(ScoreColumn column) {
  return column == ScoreColumn::kCoronal || column == ScoreColumn::kSagittal ||
         column == ScoreColumn::kAxial;
}

Eigen::Vector3d CalcMeshCentreOfMass_V(const TriangleMesh& mesh_V) {
  std::string error;
  if (!mesh_V.IsValid(&error)) throw std::invalid_argument("vertebra mesh: " + error);
  if (!CalcMeshTopology(mesh_V).IsClosedOrientedManifold() ||
      !(std::abs(CalcEnclosedVolume(mesh_V)) > 0.0)) {
    throw std::invalid_argument("vertebra mesh: not a closed oriented solid, no centre of mass");
  }
  return CalcSolidCentroid(mesh_V);
}

VertebraError CalcVertebraError(Level level, const Eigen::Isometry3d& X_G_Vpred,
                                const Eigen::Isometry3d& X_G_Vref, const TriangleMesh& mesh_V,
                                const Eigen::Vector3d& com_V, bool point_to_surface) {
  VertebraError e;
  e.level = level;
  e.com_pred_G_m = X_G_Vpred * com_V;
  e.com_ref_G_m = X_G_Vref * com_V;
  e.com_error_G_m = e.com_pred_G_m - e.com_ref_G_m;
  e.com_distance_m = e.com_error_G_m.norm();
  e.isb_relative = CalcIsbRelativeAngles(X_G_Vpred.linear(), X_G_Vref.linear());
  e.isb_difference = CalcIsbAngleDifferences(X_G_Vpred.linear(), X_G_Vref.linear());
  e.plane_angles = CalcPlaneAngles(X_G_Vpred.linear(), X_G_Vref.linear());
  if (point_to_surface) {
    const TriangleMesh pred_G = Transformed(mesh_V, X_G_Vpred);
    const TriangleMesh ref_G = Transformed(mesh_V, X_G_Vref);
    e.point_to_surface = CalcPointToSurfaceDistances(pred_G, ref_G).stats;
  }
  return e;
}

DistanceStats CalcMarkerErrors(const Eigen::Matrix3Xd& predicted_G_m,
                               const Eigen::Matrix3Xd& reference_G_m) {
  if (predicted_G_m.cols() != reference_G_m.cols() || predicted_G_m.cols() == 0) {
    throw std::invalid_argument("CalcMarkerErrors: " + std::to_string(predicted_G_m.cols()) +
                                " predicted vs " + std::to_string(reference_G_m.cols()) +
                                " reference markers");
  }
  return SummarizeDistances((predicted_G_m - reference_G_m).colwise().norm().transpose());
}

SpineScore ScoreSpinePose(const SpinePose& predicted, const SpinePose& reference,
                          const std::array<TriangleMesh, kNumVertebrae>& meshes_V,
                          const SpineScoreOptions& options,
                          const std::optional<Eigen::Matrix3Xd>& markers_pred_G_m,
                          const std::optional<Eigen::Matrix3Xd>& markers_ref_G_m) {
  std::array<Eigen::Vector3d, kNumVertebrae> com_V;
  try {
    for (Level v = 0; v < kNumVertebrae; ++v) com_V[v] = CalcMeshCentreOfMass_V(meshes_V[v]);
  } catch (const std::invalid_argument& e) {
    SpineScore score;
    score.status = ScoreStatus::kFailed;
    score.message = e.what();
    return score;
  }
  return ScoreSpinePose(predicted, reference, meshes_V, com_V, options, markers_pred_G_m,
                        markers_ref_G_m);
}

SpineScore ScoreSpinePose(const SpinePose& predicted, const SpinePose& reference,
                          const std::array<TriangleMesh, kNumVertebrae>& meshes_V,
                          const std::array<Eigen::Vector3d, kNumVertebrae>& com_V,
                          const SpineScoreOptions& options,
                          const std::optional<Eigen::Matrix3Xd>& markers_pred_G_m,
                          const std::optional<Eigen::Matrix3Xd>& markers_ref_G_m) {
  SpineScore score;
  try {
    std::array<std::vector<double>, kNumScoreColumns> all;
    for (Level v = 0; v < kNumVertebrae; ++v) {
      const VertebraError e = CalcVertebraError(v, predicted.X_G_V[v], reference.X_G_V[v],
                                                meshes_V[v], com_V[v], options.point_to_surface);
      score.vertebrae.push_back(e);
      ScoreTableRow row;
      row.name = LevelName(v);
      const std::array<double, 7> values = {e.com_distance_m,           e.com_error_G_m.x(),
                                            e.com_error_G_m.y(),        e.com_error_G_m.z(),
                                            e.isb_relative.coronal_rad, e.isb_relative.sagittal_rad,
                                            e.isb_relative.axial_rad};
      for (int c = 0; c < 7; ++c) {
        row.cells[c] = Summarize({values[c]});
        all[c].push_back(values[c]);
      }
      if (e.point_to_surface) {
        const int pts = static_cast<int>(ScoreColumn::kPointToSurface);
        // Distances are non-negative: MAE is their mean, SD theirs.
        row.cells[pts] = {e.point_to_surface->count, e.point_to_surface->mean_m,
                          e.point_to_surface->sd_m};
        all[pts].push_back(e.point_to_surface->mean_m);
      }
      score.table.push_back(row);
    }
    ScoreTableRow total;
    total.name = "All";
    for (int c = 0; c < kNumScoreColumns; ++c) total.cells[c] = Summarize(all[c]);
    score.table.push_back(total);
    if (markers_pred_G_m && markers_ref_G_m)
      score.markers = CalcMarkerErrors(*markers_pred_G_m, *markers_ref_G_m);
    score.status = ScoreStatus::kOk;
    score.message = "scored " + std::to_string(kNumVertebrae) + " vertebrae";
  } catch (const std::invalid_argument& e) {
    score.status = ScoreStatus::kFailed;
    score.message = e.what();
  }
  return score;
}

}  // namespace spine
