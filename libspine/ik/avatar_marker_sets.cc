#include "ik/avatar_marker_sets.h"

namespace spine {
namespace {
// Skin of the back behind the vertebral body centre, m (body centre to
// spinous process tip plus soft tissue, adolescent back).
constexpr double kSkinDepth_m = 0.075;
}  // namespace

std::vector<AvatarMarker> MakeRadioOpaqueMarkerSet() {
  struct Spec {
    const char* level;
    const char* suffix;
    double y_m, z_m;
  };
  static const Spec kSpecs[] = {
      {"T1", "mid", 0.0, 0.0},  {"T1", "L", 0.04, 0.0},   {"T1", "R", -0.04, 0.0},
      {"T4", "mid", 0.0, 0.0},  {"T4", "L", 0.05, 0.0},   {"T4", "R", -0.05, 0.0},
      {"T4", "LL", 0.10, 0.0},  {"T4", "RR", -0.10, 0.0}, {"T7", "mid", 0.0, 0.0},
      {"T7", "L", 0.05, 0.0},   {"T7", "R", -0.05, 0.0},  {"T7", "low", 0.0, -0.02},
      {"T10", "mid", 0.0, 0.0}, {"T10", "L", 0.04, 0.0},  {"T10", "R", -0.04, 0.0},
      {"L3", "mid", 0.0, 0.0},  {"L3", "L", 0.04, 0.0},   {"L3", "R", -0.04, 0.0},
  };
  std::vector<AvatarMarker> markers;
  for (const Spec& s : kSpecs) {
    markers.push_back(MakeRigidMarker(std::string(s.level) + "_" + s.suffix,
                                      *ParseAvatarBody(s.level),
                                      Eigen::Vector3d(-kSkinDepth_m, s.y_m, s.z_m)));
  }
  return markers;
}

std::vector<AvatarMarker> MakeBodyTriadMarkerSet() {
  std::vector<AvatarMarker> markers;
  for (int b = 0; b < kNumAvatarBodies; ++b) {
    const std::string name = AvatarBodyName(b);
    if (b == kAvatarPelvis) {
      // Near the anterior superior iliac spines and the sacrum (pelvis
      // frame: origin between the hip joint centres).
      markers.push_back(MakeRigidMarker(name + "_a", b, Eigen::Vector3d(0.05, 0.11, 0.05)));
      markers.push_back(MakeRigidMarker(name + "_b", b, Eigen::Vector3d(0.05, -0.11, 0.05)));
      markers.push_back(MakeRigidMarker(name + "_c", b, Eigen::Vector3d(-0.09, 0.0, 0.08)));
    } else {
      markers.push_back(MakeRigidMarker(name + "_a", b, Eigen::Vector3d(-kSkinDepth_m, 0.0, 0.0)));
      markers.push_back(
          MakeRigidMarker(name + "_b", b, Eigen::Vector3d(-kSkinDepth_m, 0.04, 0.01)));
      markers.push_back(
          MakeRigidMarker(name + "_c", b, Eigen::Vector3d(-kSkinDepth_m + 0.01, -0.035, -0.015)));
    }
  }
  return markers;
}

}  // namespace spine
