#include "ik/avatar_builder.h"

#include "core/error.h"
#include "mesh/mesh_io.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/units.h"

namespace spine {

namespace {

double Mean(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

/// Sample standard deviation (n - 1), as papers report.
double StdDev(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double m = Mean(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

TriangleMesh TransformMesh(const TriangleMesh& mesh, const Eigen::Isometry3d& X) {
  TriangleMesh out = mesh;
  out.vertices_m = (X.linear() * mesh.vertices_m).colwise() + X.translation();
  return out;
}

}  // namespace

std::string AvatarBuildStatusName(AvatarBuildStatus status) {
  switch (status) {
    case AvatarBuildStatus::kOk:
      return "ok";
    case AvatarBuildStatus::kRegistrationFailed:
      return "registration_failed";
    case AvatarBuildStatus::kTransferFailed:
      return "transfer_failed";
    case AvatarBuildStatus::kCorrectionFailed:
      return "correction_failed";
  }
  return "unknown";
}

void CheckSkinScan(const TriangleMesh& skin, const std::string& file) {
  if (skin.faces.cols() == 0) throw InputError(file, "faces", "the skin mesh has no faces");
  const MeshTopology topology = CalcMeshTopology(skin);
  if (!topology.IsManifold()) {
    throw InputError(
        file, "faces",
        "the skin mesh is not manifold (" + std::to_string(topology.non_manifold_edges) +
            " edges shared by more than two faces, " +
            std::to_string(topology.non_manifold_vertices) + " non-manifold vertices)");
  }
  // A back from C7 to the sacrum: 0.15 .. 2 m of bounding-box diagonal.
  constexpr double kMinBackDiagonal_m = 0.15, kMaxBackDiagonal_m = 2.0;
  const MeshSizeCheck size = CheckMeshSize(skin, kMinBackDiagonal_m, kMaxBackDiagonal_m);
  if (size.verdict != MeshSizeVerdict::kPlausible) throw InputError(file, "vertices", size.message);
}

AvatarBuildResult BuildAvatar(const Patient& patient, const AvatarStiffnessTable& stiffness,
                              const TriangleMesh& skin_S, const ScanMarkerSet& markers,
                              const AvatarBuildOptions& options) {
  AvatarBuildResult result;

  // 1. Scan markers onto the X-ray markers.
  result.registration = RegisterMarkersRansac(markers.p_S_m, markers.p_G_m, options.registration);
  if (!result.registration.IsUsable()) {
    result.status = AvatarBuildStatus::kRegistrationFailed;
    result.message = "registration: " + result.registration.message;
    return result;
  }
  const Eigen::Isometry3d& X_GS = result.registration.X_GS;

  // 2. The scan skin in G.
  result.skin_registered_G = TransformMesh(skin_S, X_GS);

  // 3. The scan markers (in G) onto the skin, nearest face.
  NamedMarkerPositions scan_in_G;
  for (const auto& [name, p_S] : markers.p_S_m) scan_in_G[name] = X_GS * p_S;
  result.transfer = TransferMarkersToMesh(scan_in_G, result.skin_registered_G, options.transfer);
  if (result.transfer.status != MarkerTransferStatus::kTransferred) {
    result.status = AvatarBuildStatus::kTransferFailed;
    result.message = "marker transfer: " + result.transfer.message;
    return result;
  }

  // 4. The skin rigged to the bodies at the reconstruction.
  const AvatarBodyFrames X_G_B_ref = CalcAvatarReferenceFrames(patient);
  const SkinRig rig = BuildSkinRig(result.skin_registered_G, X_G_B_ref, options.rig);
  std::vector<AvatarMarker> rigged;
  rigged.reserve(result.transfer.markers.size());
  for (const TransferredMarker& t : result.transfer.markers) {
    AvatarMarker m = MakeRiggedSkinMarker(rig, t);
    m.name = t.name;
    rigged.push_back(std::move(m));
  }
  const AvatarModel model_scan(patient, stiffness, rigged, options.avatar);

  // 5. Pose correction x': equation (1) against the X-ray markers.
  MarkerIkOptions ik_options = options.correction_ik;
  if (options.correction_inliers_only) {
    for (const std::string& name : result.registration.outlier_names) {
      ik_options.excluded_markers.push_back(name);
    }
  }
  MarkerFrame measured(model_scan.num_markers());
  for (int i = 0; i < model_scan.num_markers(); ++i) {
    measured[i] = markers.p_G_m.at(model_scan.markers()[i].name);
  }
  AvatarIkSolver solver(model_scan, ik_options);
  solver.SetWarmStart(model_scan.ReferencePose());
  result.correction = solver.SolveFrame(measured);

  // 6. The skin re-posed by x' and bound at the reference pose.
  result.skin_corrected_G = options.bind_corrected_skin
                                ? CalcSkinnedMesh(rig, result.correction.X_G_B)
                                : result.skin_registered_G;
  const SkinRig corrected_rig = BuildSkinRig(result.skin_corrected_G, X_G_B_ref, options.rig);
  result.avatar_markers.clear();
  for (const TransferredMarker& t : result.transfer.markers) {
    AvatarMarker m = MakeRiggedSkinMarker(corrected_rig, t);
    m.name = t.name;
    result.avatar_markers.push_back(std::move(m));
  }
  const AvatarModel model_final(patient, stiffness, result.avatar_markers, options.avatar);

  // Errors per marker.
  const std::vector<Eigen::Vector3d> before = model_scan.CalcMarkerPositions(X_G_B_ref);
  const std::vector<Eigen::Vector3d> after =
      model_scan.CalcMarkerPositions(result.correction.X_G_B);
  const std::vector<Eigen::Vector3d> final_ref = model_final.CalcMarkerPositions(X_G_B_ref);
  std::vector<double> e_before, e_after, e_final;
  for (int i = 0; i < model_scan.num_markers(); ++i) {
    AvatarMarkerError e;
    e.name = model_scan.markers()[i].name;
    const auto& inl = result.registration.inlier_names;
    e.registration_inlier = std::find(inl.begin(), inl.end(), e.name) != inl.end();
    e.registration_residual_m = result.registration.residual_m.at(e.name);
    e.transfer_distance_m = result.transfer.markers[i].distance_m;
    e.before_m = (before[i] - measured[i]).norm();
    e.after_m = (after[i] - measured[i]).norm();
    e.final_m = (final_ref[i] - measured[i]).norm();
    e_before.push_back(e.before_m);
    e_after.push_back(e.after_m);
    e_final.push_back(e.final_m);
    result.markers.push_back(e);
  }
  result.mean_before_m = Mean(e_before);
  result.mean_after_m = Mean(e_after);
  result.mean_final_m = Mean(e_final);
  result.std_before_m = StdDev(e_before);
  result.std_after_m = StdDev(e_after);

  if (result.correction.IsSolutionUsable()) {
    result.status = AvatarBuildStatus::kOk;
    result.message = "marker error " + std::to_string(units::MToMm(result.mean_before_m)) +
                     " mm -> " + std::to_string(units::MToMm(result.mean_after_m)) +
                     " mm (mean of " + std::to_string(result.markers.size()) + ")";
  } else {
    result.status = AvatarBuildStatus::kCorrectionFailed;
    result.message = "pose correction: " + IkFrameStatusName(result.correction.status) + ": " +
                     result.correction.message;
  }
  return result;
}

}  // namespace spine
