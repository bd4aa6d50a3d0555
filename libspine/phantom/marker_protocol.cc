#include "phantom/marker_protocol.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "anatomy/vertebral_frame.h"
#include "core/random.h"
#include "core/rotation.h"
#include "mesh/point_to_surface.h"

namespace spine {

std::vector<MarkerSpec> RadioOpaqueMarkerLayout() {
  return {
      {"T1_mid", 0, 0.0, 0.0, false},  {"T1_L", 0, 0.04, 0.0, false},
      {"T1_R", 0, -0.04, 0.0, false},  {"T4_mid", 3, 0.0, 0.0, false},
      {"T4_L", 3, 0.05, 0.0, false},   {"T4_R", 3, -0.05, 0.0, false},
      {"T4_LL", 3, 0.10, 0.0, true},   {"T4_RR", 3, -0.10, 0.0, true},
      {"T7_mid", 6, 0.0, 0.0, false},  {"T7_L", 6, 0.05, 0.0, false},
      {"T7_R", 6, -0.05, 0.0, false},  {"T7_low", 6, 0.0, -0.02, false},
      {"T10_mid", 9, 0.0, 0.0, false}, {"T10_L", 9, 0.04, 0.0, false},
      {"T10_R", 9, -0.04, 0.0, false}, {"L3_mid", 14, 0.0, 0.0, false},
      {"L3_L", 14, 0.04, 0.0, false},  {"L3_R", 14, -0.04, 0.0, false},
  };
}

bool MarkerProtocolOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = "MarkerProtocolOptions: " + m;
    return false;
  };
  if (!skin.IsValid(error)) return false;
  for (double x : {placement_offset_sd_m, placement_offset_max_m, xray_noise_sd_m, scan_noise_sd_m,
                   scan_translation_sd_m, scan_rotation_sd_rad, lean_sd_rad, twist_sd_rad,
                   moved_threshold_m}) {
    if (!(x >= 0.0) || !std::isfinite(x)) return fail("SDs and thresholds must be finite and >= 0");
  }
  if (pivot_level < 1 || pivot_level >= kNumVertebrae) return fail("pivot_level must be T2..L5");
  if (ramp_levels < 1 || ramp_levels > pivot_level)
    return fail("ramp_levels must be in 1..pivot_level");
  return true;
}

Eigen::Vector3d ScanPoseChange::Apply(const Eigen::Vector3d& p_G_m) const {
  const double t = std::clamp((p_G_m.z() - z_start_m) / (z_full_m - z_start_m), 0.0, 1.0);
  const double w = t * t * (3.0 - 2.0 * t);  // smoothstep
  return pivot_G_m + ExpSO3(w * rotation_G_rad) * (p_G_m - pivot_G_m);
}

std::array<Eigen::Isometry3d, kNumVertebrae> StandingFrames(const Phantom& phantom) {
  std::array<Eigen::Isometry3d, kNumVertebrae> X_G_V;
  for (Level v = 0; v < kNumVertebrae; ++v) {
    X_G_V[v] = CalcVertebralFrame(phantom.truth.exact_patient.vertebrae[v]);
  }
  return X_G_V;
}

PhantomScan MakePhantomScan(const Phantom& phantom, const MorphometryTable& morphometry,
                            const MarkerProtocolOptions& o) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument(error);
  SeededRandom rng(phantom.truth.seed ^ o.seed_salt);
  PhantomScan scan;
  scan.skin = GenerateSkinSurface(StandingFrames(phantom), morphometry,
                                  phantom.truth.spec.size_scale, o.skin);
  const SurfaceDistanceQuery skin_query(scan.skin.mesh_G);
  scan.layout = RadioOpaqueMarkerLayout();

  // Markers on the skin in the X-ray pose: nominal place plus a placement
  // offset, projected onto the surface.
  const double scale = phantom.truth.spec.size_scale;
  for (const MarkerSpec& m : scan.layout) {
    const Eigen::Vector2d offset(std::clamp(rng.Normal(0.0, o.placement_offset_sd_m),
                                            -o.placement_offset_max_m, o.placement_offset_max_m),
                                 std::clamp(rng.Normal(0.0, o.placement_offset_sd_m),
                                            -o.placement_offset_max_m, o.placement_offset_max_m));
    const Eigen::Vector3d nominal = scan.skin.midline_G_m[m.level] +
                                    (scale * m.lateral_m + offset.x()) * Eigen::Vector3d::UnitY() +
                                    (scale * m.cranial_m + offset.y()) * Eigen::Vector3d::UnitZ();
    scan.placement_offset_m.push_back(offset);
    scan.p_G_exact_m.push_back(skin_query.ClosestPoint(nominal));
  }
  for (const Eigen::Vector3d& p : scan.p_G_exact_m) {
    scan.p_G_xray_m.push_back(p + o.xray_noise_sd_m *
                                      Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal()));
  }

  // The scanner's frame and the scan's pose change.
  const Eigen::Vector3d r_SG(rng.Normal(0.0, o.scan_rotation_sd_rad),
                             rng.Normal(0.0, o.scan_rotation_sd_rad),
                             rng.Normal(0.0, o.scan_rotation_sd_rad));
  const Eigen::Vector3d p_SG(rng.Normal(0.0, o.scan_translation_sd_m),
                             rng.Normal(0.0, o.scan_translation_sd_m),
                             rng.Normal(0.0, o.scan_translation_sd_m));
  scan.X_SG.linear() = ExpSO3(r_SG);
  scan.X_SG.translation() = p_SG;
  ScanPoseChange& pc = scan.pose_change;
  pc.pivot_G_m = scan.skin.X_G_V[o.pivot_level].translation();
  pc.rotation_G_rad =
      Eigen::Vector3d(rng.Normal(0.0, o.lean_sd_rad), 0.0, rng.Normal(0.0, o.twist_sd_rad));
  pc.z_start_m = scan.skin.midline_G_m[o.pivot_level].z();
  pc.z_full_m = scan.skin.midline_G_m[o.pivot_level - o.ramp_levels].z();

  TriangleMesh posed = scan.skin.mesh_G;
  for (int i = 0; i < posed.NumVertices(); ++i) {
    posed.vertices_m.col(i) = pc.Apply(scan.skin.mesh_G.vertices_m.col(i));
  }
  scan.scan_mesh_S = Transformed(posed, scan.X_SG);
  const SurfaceDistanceQuery scan_query(scan.scan_mesh_S);
  for (const Eigen::Vector3d& p : scan.p_G_exact_m) {
    const Eigen::Vector3d q = pc.Apply(p);
    scan.pose_displacement_G_m.push_back(q - p);
    scan.moved.push_back((q - p).norm() > o.moved_threshold_m);
    const Eigen::Vector3d noisy_S =
        scan.X_SG * q +
        o.scan_noise_sd_m * Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
    scan.p_S_scan_m.push_back(scan_query.ClosestPoint(noisy_S));
  }
  return scan;
}

}  // namespace spine
