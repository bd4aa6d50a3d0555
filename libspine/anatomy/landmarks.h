#pragma once
// Landmarks of the 3D reconstruction, in the X-ray (global) frame G:
// X anterior, Y left, Z cephalad, metres. See docs/conventions.md.

#include <array>

#include <Eigen/Core>

#include "anatomy/level.h"

namespace spine {

/// The six landmarks of one vertebra identified on PA and LAT radiographs
/// (Cheriet et al. 1999 reconstruction; Petit et al. 2004, section 2.1).
struct VertebraLandmarks {
  Eigen::Vector3d superior_endplate_centre;  ///< p_G_SupEP, m
  Eigen::Vector3d inferior_endplate_centre;  ///< p_G_InfEP, m
  Eigen::Vector3d pedicle_left_superior;     ///< superior tip of the left pedicle, m
  Eigen::Vector3d pedicle_left_inferior;     ///< inferior tip of the left pedicle, m
  Eigen::Vector3d pedicle_right_superior;    ///< superior tip of the right pedicle, m
  Eigen::Vector3d pedicle_right_inferior;    ///< inferior tip of the right pedicle, m
};

/// Pelvis landmarks, global frame, metres.
struct PelvisLandmarks {
  Eigen::Vector3d iliac_crest_left;       ///< superior tip of the left iliac crest
  Eigen::Vector3d iliac_crest_right;      ///< superior tip of the right iliac crest
  Eigen::Vector3d sacral_plateau_centre;  ///< centre of the S1 superior endplate
  Eigen::Vector3d acetabulum_left;        ///< left hip joint centre
  Eigen::Vector3d acetabulum_right;       ///< right hip joint centre
};

using SpineLandmarks = std::array<VertebraLandmarks, kNumVertebrae>;

/// The six landmarks of `v` in declaration order (the order of the patient
/// file format and of every loop over them).
inline std::array<Eigen::Vector3d*, 6> LandmarkPoints(VertebraLandmarks& v) {
  return {&v.superior_endplate_centre, &v.inferior_endplate_centre, &v.pedicle_left_superior,
          &v.pedicle_left_inferior,    &v.pedicle_right_superior,   &v.pedicle_right_inferior};
}

/// The five pelvic landmarks of `p` in declaration order.
inline std::array<Eigen::Vector3d*, 5> PelvisPoints(PelvisLandmarks& p) {
  return {&p.iliac_crest_left, &p.iliac_crest_right, &p.sacral_plateau_centre, &p.acetabulum_left,
          &p.acetabulum_right};
}

}  // namespace spine
