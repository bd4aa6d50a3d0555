#pragma once
// A patient: 3D reconstruction, curve segments and bending measurements.
// Everything in SI (m, rad), global X-ray frame G (X anterior, Y left,
// Z cephalad). Files use mm and degrees; io/patient_json converts.

#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "anatomy/curve_segment.h"
#include "anatomy/landmarks.h"

namespace spine {

enum class Side { kLeft, kRight };
std::string SideName(Side side);
/// +1 for left (+Y), -1 for right.
inline int SideSign(Side side) { return side == Side::kLeft ? +1 : -1; }

/// Frontal-plane (Y, Z) endplate midpoints of one vertebra read on a bending
/// radiograph, m.
struct FrontalEndplateMidpoints {
  Eigen::Vector2d superior;
  Eigen::Vector2d inferior;
};

/// The largest lateral-bending amplitude libspine accepts, rad (68.75 deg):
/// the one limit for a film's measured amplitude (patient readers), a
/// simulation target (BendingOptions, --amplitude) and the phantoms.
/// Supine side-bending films of scoliotic patients stay far below it; the
/// bending continuation is exercised up to it.
inline constexpr double kMaxBendingAmplitude_rad = 1.2;

/// What was measured on one supine bending radiograph.
struct BendingMeasurement {
  /// Bending amplitude toward this side, rad: the angle between the T1-L5
  /// line and the normal to the iliac-crest line, positive toward the side
  /// of the bending (Petit 2004, section 2.2).
  double amplitude_rad = 0.0;
  /// Signed Ferguson angle per segment, rad (positive = convex toward the
  /// segment's named side); nullopt when not measured.
  std::array<std::optional<double>, kNumSegmentKinds> ferguson_rad;
  /// Sagittal Ferguson angle per segment, rad (CalcSagittalFergusonAngle:
  /// + = kyphotic), when a lateral bending radiograph was reconstructed.
  std::array<std::optional<double>, kNumSegmentKinds> sagittal_ferguson_rad;
  /// Endplate midpoints per vertebra, when read on the radiograph.
  std::array<std::optional<FrontalEndplateMidpoints>, kNumVertebrae> endplate_midpoints;
  /// The 3D reconstruction of the bending radiograph pair, when available
  /// (PATIENT_DIR/bending/<side>_reconstruction.csv): per vertebra the pose
  /// X_G_V of the vertebra frame (anatomy/landmarks.h) in the bent posture.
  std::array<std::optional<Eigen::Isometry3d>, kNumVertebrae> reconstruction_X_G_V;
  /// Radio-opaque skin markers located on this bending radiograph pair, by
  /// name, global frame G, m (PATIENT_DIR/bending/<side>_xray_markers.csv);
  /// markers not seen are absent.
  std::map<std::string, Eigen::Vector3d> markers_G_m;
};

/// Optional per-vertebra overrides of the morphometric defaults.
struct VertebraOverrides {
  std::optional<double> superior_endplate_depth_m;
};

struct Patient {
  std::string id;
  SpineLandmarks vertebrae;
  PelvisLandmarks pelvis;
  std::array<VertebraOverrides, kNumVertebrae> overrides;
  CurveSegments segments;
  /// The same skin markers located on the standing radiographs, by name, G,
  /// m (the xray_G_mm of PATIENT_DIR/scan/markers.json), when available.
  std::map<std::string, Eigen::Vector3d> standing_markers_G_m;
  std::optional<BendingMeasurement> left_bending;
  std::optional<BendingMeasurement> right_bending;

  const std::optional<BendingMeasurement>& bending(Side side) const {
    return side == Side::kLeft ? left_bending : right_bending;
  }
};

/// Every landmark of the patient's 3D reconstruction: the six of each
/// vertebra T1..L5 (LandmarkPoints), then the five pelvic ones.
std::vector<Eigen::Vector3d*> ReconstructionPoints(Patient* patient);

}  // namespace spine
