#pragma once
// The 18 radio-opaque markers of the 2023 paper (section 2.1) on a phantom's
// back, placed near T1, T4, T7, T10 and L3 without palpation accuracy, seen
// in two acquisitions: the biplanar X-rays (frame G, the reconstruction) and
// a surface scan of the back (frame S, X_SG) taken in a slightly different
// pose. See docs/phantom.md, "Back surface and radio-opaque markers".

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "anatomy/level.h"
#include "anatomy/morphometry.h"
#include "core/units.h"
#include "mesh/triangle_mesh.h"
#include "phantom/phantom_patient.h"
#include "phantom/skin_surface.h"

namespace spine {

/// Nominal place of one marker: on the skin behind `level`'s spinous
/// process, `lateral_m` to the left (+) or right (-) and `cranial_m` up.
struct MarkerSpec {
  std::string name;  ///< "<level>_mid", "_L", "_R", "_LL", "_RR", "_low" (ik/avatar_marker_sets.h)
  Level level = 0;
  double lateral_m = 0.0;
  double cranial_m = 0.0;
  bool on_scapula = false;  ///< T4_LL, T4_RR: over the scapulae
};

/// The 18-marker layout, same names and nominal places as
/// MakeRadioOpaqueMarkerSet(): T1 mid, +-40 mm; T4 mid, +-50 mm, +-100 mm
/// (scapulae); T7 mid, +-50 mm, mid 20 mm caudal; T10 and L3 mid, +-40 mm.
std::vector<MarkerSpec> RadioOpaqueMarkerLayout();

struct MarkerProtocolOptions {
  SkinSurfaceOptions skin;
  /// Placement without palpation: lateral and cranial offsets from the
  /// nominal place, N(0, sd) per axis, truncated at max.
  double placement_offset_sd_m = 5.0e-3;
  double placement_offset_max_m = 12.0e-3;
  /// Localisation of a marker in the radiographs (triangulation), per axis.
  double xray_noise_sd_m = 0.5e-3;
  /// Scanner noise of a marker located on the scan, per axis (then projected
  /// onto the scanned surface).
  double scan_noise_sd_m = 1.0e-3;
  /// X_SG: translation N(0, sd) per axis, rotation vector N(0, sd) per axis.
  double scan_translation_sd_m = 0.03;
  double scan_rotation_sd_rad = 3.0 * units::kPi / 180.0;
  /// Pose change of the scan: the upper trunk leans (about G's X) and twists
  /// (about G's Z) about the body centre of `pivot_level`, the rotation
  /// growing smoothly from 0 at the pivot to full `ramp_levels` above.
  double lean_sd_rad = 2.0 * units::kPi / 180.0;
  double twist_sd_rad = 2.0 * units::kPi / 180.0;
  Level pivot_level = 7;  ///< T8
  int ramp_levels = 3;    ///< full rotation from T5 up
  /// A marker "moved" when the pose change displaced it by more than this
  /// (twice the scanner noise: what a RANSAC inlier test could separate).
  double moved_threshold_m = 2.0e-3;
  /// Mixed into the phantom's seed so the scan has its own random stream.
  uint64_t seed_salt = 0x5ca7'5ca7'0001ULL;

  bool IsValid(std::string* error) const;
};

/// The scan's pose change (truth): p_scan = pivot + Exp(w(z) r)(p - pivot),
/// w rising smoothly (smoothstep) from 0 at z_start to 1 at z_full.
struct ScanPoseChange {
  Eigen::Vector3d pivot_G_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotation_G_rad =
      Eigen::Vector3d::Zero();  ///< rotation vector (lean x, 0, twist z)
  double z_start_m = 0.0;
  double z_full_m = 0.0;
  /// The point p_G (X-ray pose) in the scan pose, frame G.
  Eigen::Vector3d Apply(const Eigen::Vector3d& p_G_m) const;
};

struct PhantomScan {
  SkinSurface skin;          ///< the skin in the X-ray pose, frame G
  TriangleMesh scan_mesh_S;  ///< the scanned skin: scan pose, frame S
  Eigen::Isometry3d X_SG = Eigen::Isometry3d::Identity();
  ScanPoseChange pose_change;
  std::vector<MarkerSpec> layout;
  std::vector<Eigen::Vector2d> placement_offset_m;  ///< (lateral, cranial) from nominal
  std::vector<Eigen::Vector3d> p_G_exact_m;         ///< on the skin, X-ray pose (truth)
  std::vector<Eigen::Vector3d> p_G_xray_m;          ///< located in the radiographs (noisy)
  std::vector<Eigen::Vector3d>
      p_S_scan_m;  ///< located on the scan (pose change, noise), on scan_mesh_S
  std::vector<Eigen::Vector3d> pose_displacement_G_m;  ///< scan pose - X-ray pose, G
  std::vector<bool> moved;                             ///< |pose displacement| > moved_threshold_m
};

/// The skin, the markers and the scan of a phantom (deterministic for the
/// phantom's seed and options.seed_salt).
/// @throws std::invalid_argument for invalid options.
PhantomScan MakePhantomScan(const Phantom& phantom, const MorphometryTable& morphometry,
                            const MarkerProtocolOptions& options = {});

/// Standing vertebral frames of the phantom's exact reconstruction.
std::array<Eigen::Isometry3d, kNumVertebrae> StandingFrames(const Phantom& phantom);

}  // namespace spine
