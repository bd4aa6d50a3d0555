#pragma once
// Vertebral body frames from the six landmarks.

#include <Eigen/Geometry>

#include "anatomy/landmarks.h"

namespace spine {

/// X_GV: the frame V of a vertebra in the global frame G (Petit 2004, Fig. 1):
///  - origin: centre of the vertebral body, midpoint of the endplate centres;
///  - Z (cephalad): from the inferior to the superior endplate centre;
///  - Y (left): from the mean of the right pedicle landmarks to the mean of
///    the left ones, made orthogonal to Z;
///  - X (anterior) = Y x Z.
/// @throws std::invalid_argument if the landmarks are degenerate (coincident
/// endplate centres, pedicles collinear with the body axis) or if the pedicles
/// lie anterior to the body centre (left and right swapped, or mislabelled).
Eigen::Isometry3d CalcVertebralFrame(const VertebraLandmarks& landmarks);

/// The frontal-plane (Y-Z) reference frame of the pelvis used for the bending
/// amplitude: the unit normal to the iliac-crest line in the frontal plane,
/// pointing cephalad (Petit 2004, section 2.2). Returned as (y, z).
Eigen::Vector2d CalcIliacNormalFrontal(const PelvisLandmarks& pelvis);

}  // namespace spine
