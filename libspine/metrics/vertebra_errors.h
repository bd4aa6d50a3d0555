#pragma once
// Accuracy of a predicted spine pose against a reference pose, per vertebra
// and over the spine, as Tables 2 and 3 of the 2023 multimodal paper:
// centre-of-mass position errors (3D and per anatomical axis of G),
// orientation errors (ISB X-Y'-Z'' and plane-projected angles), the
// point-to-surface distances between the vertebra meshes placed by each
// pose, and optional marker distance errors. SI units (m, rad).

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "anatomy/level.h"
#include "anatomy/spine_pose.h"
#include "mesh/point_to_surface.h"
#include "mesh/triangle_mesh.h"
#include "metrics/isb_angles.h"

namespace spine {

/// Errors of one vertebra (predicted minus reference, in G).
struct VertebraError {
  Level level = 0;
  Eigen::Vector3d com_pred_G_m = Eigen::Vector3d::Zero();  ///< centre of mass, predicted pose
  Eigen::Vector3d com_ref_G_m = Eigen::Vector3d::Zero();   ///< centre of mass, reference pose
  /// com_pred - com_ref: x = antero-posterior, y = medio-lateral, z = infero-superior.
  Eigen::Vector3d com_error_G_m = Eigen::Vector3d::Zero();
  double com_distance_m = 0.0;  ///< |com_error|
  IsbAngles isb_relative;       ///< X-Y'-Z'' of R_Vref_Vpred
  IsbAngles isb_difference;     ///< absolute angles, predicted minus reference
  PlaneAngles plane_angles;     ///< section 2.4 projections
  /// Vertices of the predicted-pose mesh to the reference-pose surface.
  std::optional<DistanceStats> point_to_surface;
};

/// Columns of the Table 2/3 layout.
enum class ScoreColumn {
  k3dDistance,
  kAnteroPosterior,
  kMedioLateral,
  kInferoSuperior,
  kCoronal,
  kSagittal,
  kAxial,
  kPointToSurface,
};
inline constexpr int kNumScoreColumns = 8;
/// "3D distance", "Anteropos.", ... as in the paper.
std::string ScoreColumnTitle(ScoreColumn column);
/// True for the angle columns (rad), false for lengths (m).
bool IsAngleColumn(ScoreColumn column);

/// Mean absolute error and its sample SD (n - 1; 0 for one sample), SI.
struct MeanSd {
  int count = 0;
  double mae = 0.0;
  double sd = 0.0;
};

/// One row of the table: a vertebra ("T1".."L5") or "All".
struct ScoreTableRow {
  std::string name;
  std::array<MeanSd, kNumScoreColumns> cells;
};

enum class ScoreStatus { kOk, kFailed };

struct SpineScoreOptions {
  bool point_to_surface = true;  ///< needs meshes; off skips the shape column
};

struct SpineScore {
  ScoreStatus status = ScoreStatus::kFailed;
  std::string message;
  std::vector<VertebraError> vertebrae;  ///< T1..L5
  std::vector<ScoreTableRow> table;      ///< one row per vertebra, then "All"
  /// Marker distance errors over all markers, when markers were given.
  std::optional<DistanceStats> markers;
};

/// Centre of mass of the vertebra mesh (solid) in its body frame V, m.
/// @throws std::invalid_argument if the mesh is not a closed oriented solid.
Eigen::Vector3d CalcMeshCentreOfMass_V(const TriangleMesh& mesh_V);

/// Errors of one vertebra whose mesh (in V) is placed by X_G_Vpred and X_G_Vref.
/// com_V is CalcMeshCentreOfMass_V(mesh_V) (passed to avoid recomputing it).
VertebraError CalcVertebraError(Level level, const Eigen::Isometry3d& X_G_Vpred,
                                const Eigen::Isometry3d& X_G_Vref, const TriangleMesh& mesh_V,
                                const Eigen::Vector3d& com_V, bool point_to_surface);

/// Distances between corresponding markers (columns, G, m).
/// @throws std::invalid_argument if the sizes differ or are empty.
DistanceStats CalcMarkerErrors(const Eigen::Matrix3Xd& predicted_G_m,
                               const Eigen::Matrix3Xd& reference_G_m);

/// Scores every vertebra and builds the table. meshes_V[v] is the mesh of
/// vertebra v in its frame V (templates or reconstructions).
/// markers_pred/ref: optional corresponding markers (G, m).
SpineScore ScoreSpinePose(const SpinePose& predicted, const SpinePose& reference,
                          const std::array<TriangleMesh, kNumVertebrae>& meshes_V,
                          const SpineScoreOptions& options = {},
                          const std::optional<Eigen::Matrix3Xd>& markers_pred_G_m = std::nullopt,
                          const std::optional<Eigen::Matrix3Xd>& markers_ref_G_m = std::nullopt);

/// The same with each mesh's centre of mass given (CalcMeshCentreOfMass_V
/// of meshes_V[v], computed once for several scores with the same meshes).
SpineScore ScoreSpinePose(const SpinePose& predicted, const SpinePose& reference,
                          const std::array<TriangleMesh, kNumVertebrae>& meshes_V,
                          const std::array<Eigen::Vector3d, kNumVertebrae>& com_V,
                          const SpineScoreOptions& options = {},
                          const std::optional<Eigen::Matrix3Xd>& markers_pred_G_m = std::nullopt,
                          const std::optional<Eigen::Matrix3Xd>& markers_ref_G_m = std::nullopt);

}  // namespace spine
