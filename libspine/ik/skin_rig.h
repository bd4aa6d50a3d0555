#pragma once
// The skin rigged to the avatar's bodies by linear blend skinning (2023
// paper, section 2.3: "a skin surface that is rigged by the articulated rigid
// bodies"): every skin vertex follows a weighted blend of 2-3 neighbouring
// bodies along the spine, and a transferred skin marker becomes an
// AvatarMarker of weighted body points the IK can drive. See
// docs/registration.md.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ik/avatar_model.h"
#include "mesh/triangle_mesh.h"
#include "registration/marker_transfer.h"

namespace spine {

struct SkinRigOptions {
  /// Half-width of the weight kernel, in bodies along the spine chain
  /// (pelvis, L5, ..., T1). With h in [1, 1.5] every vertex has 2 or 3
  /// bodies of non-zero weight (1 only exactly at a chain end or body); 1.5
  /// blends a vertex level with a body over it and its two neighbours.
  double support_bodies = 1.5;

  /// False (and *error set if not null) unless 1 <= support_bodies <= 1.5.
  bool IsValid(std::string* error) const;
};

/// Up to 3 influences per vertex (the rest weight 0).
inline constexpr int kMaxSkinInfluences = 3;

/// A skin mesh rigged to the avatar's bodies. v(pose) = sum_b w_b X_GB(pose)
/// X_GB(ref)^-1 v(ref), sum_b w_b = 1 per vertex.
struct SkinRig {
  TriangleMesh reference_skin_G;  ///< the skin in the reference pose, G, m
  AvatarBodyFrames X_G_B_ref;     ///< the bodies in the reference pose
  /// Per vertex (column): bodies (-1 = unused slot) and weights (0 there).
  Eigen::Matrix<int, kMaxSkinInfluences, Eigen::Dynamic> bodies;
  Eigen::Matrix<double, kMaxSkinInfluences, Eigen::Dynamic> weights;
  /// Per vertex: its position along the chain, in bodies (0 = pelvis, 17 = T1).
  Eigen::VectorXd chain_coordinate;
};

/// Position of body b along the chain pelvis (0), L5 (1) .. T1 (17).
inline double SkinChainCoordinate(int body) { return static_cast<double>(kAvatarPelvis - body); }

/// Rigs `skin_G` (reference pose, G) to the bodies at X_G_B_ref: each vertex
/// is projected onto the polyline through the body origins (pelvis, L5 ..
/// T1), its chain coordinate u is where it lands (fractional index), and
/// body b gets w_b = K(|u - u_b| / h), K(x) = (1 - x^2)^2 for x < 1 (0
/// beyond), normalised. @throws std::invalid_argument on invalid options or mesh.
SkinRig BuildSkinRig(const TriangleMesh& skin_G, const AvatarBodyFrames& X_G_B_ref,
                     const SkinRigOptions& options = SkinRigOptions());

/// The skin vertices in the pose X_G_B (linear blend skinning), m.
Eigen::Matrix3Xd CalcSkinnedVertices(const SkinRig& rig, const AvatarBodyFrames& X_G_B);
/// The skin mesh in the pose X_G_B (faces of the reference skin).
TriangleMesh CalcSkinnedMesh(const SkinRig& rig, const AvatarBodyFrames& X_G_B);

/// A marker transferred onto the rig's reference skin, as an avatar marker:
/// m(pose) = sum_k beta_k v_k(pose) = sum_b W_b X_GB(pose) p_B with W_b =
/// sum_k beta_k w_kb and p_B the W-weighted mean of the vertices in B's
/// reference frame, i.e. exactly the transferred marker on the skinned mesh.
/// @throws std::invalid_argument if the face is not in the rig's mesh.
AvatarMarker MakeRiggedSkinMarker(const SkinRig& rig, const TransferredMarker& marker);

}  // namespace spine
