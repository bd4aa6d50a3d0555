#pragma once
// Clinical angles measured on a spine pose, in the frontal plane (the global
// Y-Z plane, a PA radiograph). See docs/outputs.md for the definitions.

#include <Eigen/Core>

#include "anatomy/curve_segment.h"
#include "anatomy/landmarks.h"
#include "anatomy/spine_pose.h"

namespace spine {

/// Signed angle (rad) from the frontal (y, z) vector `from` to `to`, positive
/// when `to` is turned toward the patient's left (+Y) from `from`, as for a
/// cephalad vector tilting left (docs/conventions.md).
double SignedFrontalAngle(const Eigen::Vector2d& from, const Eigen::Vector2d& to);

/// Ferguson angle of a segment (rad): the angle between the line from the
/// upper end vertebra's body centre to the apex's and the line from the apex
/// to the lower end vertebra's, frontal projection. Signed: positive when the
/// apex lies on the segment's named convex side of the end-to-end chord
/// (left for LT and LL, right for RT); negative when the curve is reversed.
double CalcFergusonAngle(const SpinePose& pose, const CurveSegment& segment);

/// Ferguson angle from frontal-plane body centres (y, z), m. Same convention.
double CalcFergusonAngle2D(const Eigen::Vector2d& upper, const Eigen::Vector2d& apex,
                           const Eigen::Vector2d& lower, SegmentKind kind);

/// Ferguson angle of 2D points (first coordinate "lateral", second up),
/// positive when the apex lies toward +first coordinate of the chord times
/// convex_sign (+1 or -1).
double CalcChordAngle2D(const Eigen::Vector2d& upper, const Eigen::Vector2d& apex,
                        const Eigen::Vector2d& lower, int convex_sign);

/// Sagittal Ferguson angle of a segment (rad): the same construction in the
/// sagittal (X-Z) projection, positive when the apex lies posterior (-X) of
/// the end-to-end chord (kyphotic), negative when anterior (lordotic).
double CalcSagittalFergusonAngle(const SpinePose& pose, const CurveSegment& segment);

/// Cobb angle of a segment (rad): the angle between the frontal projections of
/// the transverse (Y) axes of the upper and lower end vertebrae, i.e. of their
/// endplates, which the six-landmark model takes parallel to Y. Same sign
/// convention as the Ferguson angle.
double CalcCobbAngle(const SpinePose& pose, const CurveSegment& segment);

/// Bending amplitude (rad): the angle between the T1-L5 body-centre line and
/// the cephalad normal to the iliac-crest line, frontal projection; positive
/// when T1 lies to the patient's left (Petit 2004, section 2.2).
double CalcBendingAmplitude(const SpinePose& pose, const PelvisLandmarks& pelvis);

/// The same from a T1 centre position, with L5 centre and pelvis given.
/// If grad_p_T1 is not null it receives d(amplitude)/d(p_T1), 1/m.
double CalcBendingAmplitudeAt(const Eigen::Vector3d& p_G_T1, const Eigen::Vector3d& p_G_L5,
                              const PelvisLandmarks& pelvis, Eigen::Vector3d* grad_p_T1);

}  // namespace spine
