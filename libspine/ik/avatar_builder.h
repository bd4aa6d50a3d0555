#pragma once
// Building a patient's avatar from the X-ray reconstruction, the surface scan
// and the radio-opaque markers (2023 paper, sections 2.2-2.3):
//   1. RANSAC registration of the scan markers (S) onto the X-ray markers (G);
//   2. the scan skin brought into G by X_GS;
//   3. the scan markers (in G) transferred to the skin by nearest face;
//   4. the skin rigged to the avatar's bodies (linear blend skinning);
//   5. pose correction x': marker IK (equation 1) of the rigged skin markers
//      against the X-ray markers;
//   6. the skin re-posed with x' and bound as the reference skin of the
//      avatar (x' is then disregarded): at the reference pose the avatar's
//      markers lie on the corrected skin.
// SI inside. See docs/avatar.md.

#include <string>
#include <vector>

#include "ik/avatar_model.h"
#include "ik/avatar_stiffness.h"
#include "ik/ik_frame.h"
#include "ik/marker_ik.h"
#include "ik/skin_rig.h"
#include "mesh/triangle_mesh.h"
#include "registration/marker_registration.h"
#include "registration/marker_transfer.h"

namespace spine {

/// The radio-opaque markers located in both modalities, by name, m.
struct ScanMarkerSet {
  NamedMarkerPositions p_G_m;  ///< in the X-rays, frame G
  NamedMarkerPositions p_S_m;  ///< on the surface scan, frame S
};

struct AvatarBuildOptions {
  MarkerRegistrationOptions registration;
  MarkerTransferOptions transfer;
  SkinRigOptions rig;
  /// IK of the pose-correction step x' (equation 1).
  MarkerIkOptions correction_ik;
  AvatarOptions avatar;
  /// Use only the RANSAC inliers in the correction IK (false: all markers,
  /// as the paper's equation sums over all N_m markers).
  bool correction_inliers_only = false;
  /// Bind the corrected skin (step 6, the paper). False binds the rigidly
  /// registered skin instead (an ablation: the x' solve is still reported).
  bool bind_corrected_skin = true;
};

enum class AvatarBuildStatus {
  kOk,
  kRegistrationFailed,
  kTransferFailed,
  kCorrectionFailed,  ///< the x' IK did not converge (the avatar is still built)
};
std::string AvatarBuildStatusName(AvatarBuildStatus status);

/// Per marker, in name order (the avatar's marker order).
struct AvatarMarkerError {
  std::string name;
  bool registration_inlier = false;
  double registration_residual_m = 0.0;  ///< |X_GS p_S - p_G|
  double transfer_distance_m = 0.0;      ///< scan marker (in G) to the skin
  /// |m_A - m_D| of the marker on the rigidly registered skin (RANSAC only).
  double before_m = 0.0;
  /// |m_A(x') - m_D| after the pose correction.
  double after_m = 0.0;
  /// |m_A(reference pose) - m_D| of the final avatar (equals after_m up to
  /// the re-binding's rounding; before_m with bind_corrected_skin false).
  double final_m = 0.0;
};

struct AvatarBuildResult {
  AvatarBuildStatus status = AvatarBuildStatus::kRegistrationFailed;
  std::string message;
  MarkerRegistrationResult registration;
  MarkerTransferResult transfer;
  IkFrameResult correction;  ///< the x' solve
  std::vector<AvatarMarkerError> markers;
  double mean_before_m = 0.0, mean_after_m = 0.0, mean_final_m = 0.0;
  double std_before_m = 0.0, std_after_m = 0.0;
  TriangleMesh skin_registered_G;  ///< scan skin after X_GS
  TriangleMesh
      skin_corrected_G;  ///< the avatar's reference skin: re-posed by x' (or the registered one)
  /// The avatar's markers (weighted body points on the corrected skin).
  std::vector<AvatarMarker> avatar_markers;

  bool ok() const { return status == AvatarBuildStatus::kOk; }
};

/// Checks a skin scan before it is rigged: at least one face, no
/// non-manifold edge or vertex (an open surface is fine: scans of the back
/// are open), and a size plausible for a back (bounding-box diagonal 0.15 to
/// 2 m: a file in the wrong unit is off by ~1000).
/// @throws InputError naming `file` and the problem.
void CheckSkinScan(const TriangleMesh& skin, const std::string& file);

/// Runs steps 1-6. Never throws on a numerical failure (status instead);
/// @throws std::invalid_argument on invalid options or a mesh the rig refuses,
/// InputError on degenerate patient landmarks.
AvatarBuildResult BuildAvatar(const Patient& patient, const AvatarStiffnessTable& stiffness,
                              const TriangleMesh& skin_S, const ScanMarkerSet& markers,
                              const AvatarBuildOptions& options = AvatarBuildOptions());

}  // namespace spine
