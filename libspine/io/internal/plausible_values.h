#pragma once
// Bounds on the values read from outside files, one per quantity, shared by
// every reader in io/: a value beyond them is a unit or export error, refused
// as bad input before it reaches a computation (internal to io/).

#include <string>

#include <Eigen/Core>

namespace spine {

/// Largest coordinate accepted in a position read from a file, in mm: 10 m
/// is beyond any X-ray or laboratory frame, so a value beyond it is a unit or
/// export error (1e300 "mm" would otherwise reach the scores as inf).
constexpr double kMaxCoordinate_mm = 1e4;

/// Largest angle accepted in a Cardan triple read from a file, in degrees.
constexpr double kMaxCardanAngle_deg = 360.0;

/// Throws InputError(file, field, ...) unless every coordinate of p_mm is
/// within +-kMaxCoordinate_mm (and finite).
void CheckCoordinatesMm(const std::string& file, const std::string& field,
                        const Eigen::Vector3d& p_mm);

/// Throws InputError(file, field, ...) unless every angle is within
/// +-kMaxCardanAngle_deg (and finite).
void CheckCardanDeg(const std::string& file, const std::string& field,
                    const Eigen::Vector3d& angles_deg);

}  // namespace spine
