#include "ik/skin_rig.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

namespace spine {
namespace {

// Chain index k (0 = pelvis .. 17 = T1) to body index.
int ChainBody(int k) { return kAvatarPelvis - k; }

// Closest point of the polyline through the body origins to p: the chain
// coordinate (segment index + parameter).
double ProjectOnChain(const AvatarBodyFrames& X_G_B, const Eigen::Vector3d& p) {
  double best_d2 = std::numeric_limits<double>::infinity();
  double best_u = 0.0;
  for (int k = 0; k + 1 < kNumAvatarBodies; ++k) {
    const Eigen::Vector3d a = X_G_B[ChainBody(k)].translation();
    const Eigen::Vector3d b = X_G_B[ChainBody(k + 1)].translation();
    const Eigen::Vector3d ab = b - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const double d2 = (a + t * ab - p).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best_u = k + t;
    }
  }
  return best_u;
}

}  // namespace

bool SkinRigOptions::IsValid(std::string* error) const {
  std::string e;
  if (!(support_bodies >= 1.0 && support_bodies <= 1.5)) e = "support_bodies must be in [1, 1.5]";
  if (error != nullptr) *error = e;
  return e.empty();
}

SkinRig BuildSkinRig(const TriangleMesh& skin_G, const AvatarBodyFrames& X_G_B_ref,
                     const SkinRigOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("skin rig: " + error);
  if (!skin_G.IsValid(&error)) throw std::invalid_argument("skin rig: invalid mesh: " + error);
  SkinRig rig;
  rig.reference_skin_G = skin_G;
  rig.X_G_B_ref = X_G_B_ref;
  const int n = skin_G.NumVertices();
  rig.bodies.setConstant(kMaxSkinInfluences, n, -1);
  rig.weights.setZero(kMaxSkinInfluences, n);
  rig.chain_coordinate.resize(n);
  const double h = options.support_bodies;
  for (int v = 0; v < n; ++v) {
    const double u = ProjectOnChain(X_G_B_ref, skin_G.vertices_m.col(v));
    rig.chain_coordinate(v) = u;
    int slot = 0;
    double sum = 0.0;
    // |u - k| < h <= 1.5 holds for at most 3 consecutive k.
    for (int k = 0; k < kNumAvatarBodies && slot < kMaxSkinInfluences; ++k) {
      const double x = std::abs(u - k) / h;
      if (x >= 1.0) continue;
      const double w = (1.0 - x * x) * (1.0 - x * x);
      rig.bodies(slot, v) = ChainBody(k);
      rig.weights(slot, v) = w;
      sum += w;
      ++slot;
    }
    rig.weights.col(v) /= sum;  // sum > 0: the nearest k is within 0.5 <= h
  }
  return rig;
}

Eigen::Matrix3Xd CalcSkinnedVertices(const SkinRig& rig, const AvatarBodyFrames& X_G_B) {
  std::array<Eigen::Isometry3d, kNumAvatarBodies> M;  // reference G -> posed G, per body
  for (int b = 0; b < kNumAvatarBodies; ++b) M[b] = X_G_B[b] * rig.X_G_B_ref[b].inverse();
  const Eigen::Matrix3Xd& v_ref = rig.reference_skin_G.vertices_m;
  Eigen::Matrix3Xd v(3, v_ref.cols());
  for (Eigen::Index i = 0; i < v_ref.cols(); ++i) {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (int s = 0; s < kMaxSkinInfluences; ++s) {
      const int b = rig.bodies(s, i);
      if (b < 0) continue;
      p += rig.weights(s, i) * (M[b] * Eigen::Vector3d(v_ref.col(i)));
    }
    v.col(i) = p;
  }
  return v;
}

TriangleMesh CalcSkinnedMesh(const SkinRig& rig, const AvatarBodyFrames& X_G_B) {
  TriangleMesh mesh;
  mesh.vertices_m = CalcSkinnedVertices(rig, X_G_B);
  mesh.faces = rig.reference_skin_G.faces;
  return mesh;
}

AvatarMarker MakeRiggedSkinMarker(const SkinRig& rig, const TransferredMarker& marker) {
  const TriangleMesh& mesh = rig.reference_skin_G;
  if (marker.face < 0 || marker.face >= mesh.NumFaces()) {
    throw std::invalid_argument("marker '" + marker.name + "': face " +
                                std::to_string(marker.face) + " not in the rig's skin");
  }
  // Per body: W_b = sum_k beta_k w_kb and sum_k beta_k w_kb v_k (G, reference).
  std::map<int, std::pair<double, Eigen::Vector3d>> per_body;
  const double beta_sum = marker.barycentric.sum();
  for (int k = 0; k < 3; ++k) {
    const double beta = marker.barycentric(k) / beta_sum;
    const int v = mesh.faces(k, marker.face);
    for (int s = 0; s < kMaxSkinInfluences; ++s) {
      const int b = rig.bodies(s, v);
      if (b < 0) continue;
      const double w = beta * rig.weights(s, v);
      if (!(w > 0.0)) continue;
      auto& [W, sum_p] = per_body.try_emplace(b, 0.0, Eigen::Vector3d::Zero()).first->second;
      W += w;
      sum_p += w * mesh.vertices_m.col(v);
    }
  }
  AvatarMarker out;
  out.name = marker.name;
  for (const auto& [b, entry] : per_body) {
    const auto& [W, sum_p] = entry;
    out.attachment.influences.push_back({b, W, rig.X_G_B_ref[b].inverse() * (sum_p / W)});
  }
  return out;
}

}  // namespace spine
