#include "metrics/curve_angles.h"

#include <cmath>

#include "anatomy/vertebral_frame.h"

namespace spine {
namespace {
Eigen::Vector2d Frontal(const Eigen::Vector3d& p) { return {p.y(), p.z()}; }
// 2D cross product in (y, z): positive when b is counter-clockwise of a.
double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}
}  // namespace

double SignedFrontalAngle(const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
  // (y, z) with z up: a vector tilting toward +y from +z turns clockwise in
  // the (y, z) plane, so "toward left" is -Cross(from, to).
  return std::atan2(-Cross(from, to), from.dot(to));
}

double CalcFergusonAngle2D(const Eigen::Vector2d& upper, const Eigen::Vector2d& apex,
                           const Eigen::Vector2d& lower, SegmentKind kind) {
  return CalcChordAngle2D(upper, apex, lower, ConvexSide(kind));
}

double CalcChordAngle2D(const Eigen::Vector2d& upper, const Eigen::Vector2d& apex,
                        const Eigen::Vector2d& lower, int convex_sign) {
  const Eigen::Vector2d upper_line = upper - apex;  // from apex up
  const Eigen::Vector2d lower_line = apex - lower;  // from lower end up to apex
  // Angle between the lines: 0 for collinear points. Positive rotation from
  // lower_line to upper_line toward +Y means the apex lies right of the chord.
  const double turn_toward_left = SignedFrontalAngle(lower_line, upper_line);
  // Apex on the left of the chord: the upper line turns back to the right.
  return -turn_toward_left * convex_sign;
}

double CalcSagittalFergusonAngle(const SpinePose& pose, const CurveSegment& segment) {
  auto sagittal = [&](Level v) {
    const Eigen::Vector3d p = pose.X_G_V[v].translation();
    return Eigen::Vector2d(p.x(), p.z());
  };
  return CalcChordAngle2D(sagittal(segment.upper_end), sagittal(segment.apex),
                          sagittal(segment.lower_end), -1);
}

double CalcFergusonAngle(const SpinePose& pose, const CurveSegment& segment) {
  return CalcFergusonAngle2D(Frontal(pose.X_G_V[segment.upper_end].translation()),
                             Frontal(pose.X_G_V[segment.apex].translation()),
                             Frontal(pose.X_G_V[segment.lower_end].translation()), segment.kind);
}

double CalcCobbAngle(const SpinePose& pose, const CurveSegment& segment) {
  const Eigen::Vector2d y_upper = Frontal(pose.X_G_V[segment.upper_end].linear().col(1));
  const Eigen::Vector2d y_lower = Frontal(pose.X_G_V[segment.lower_end].linear().col(1));
  // The endplate lines turn like the body axes: for a curve convex to the
  // left they turn clockwise (toward the right) from the lower end vertebra
  // to the upper one, as the Ferguson lines do.
  return -SignedFrontalAngle(y_lower, y_upper) * ConvexSide(segment.kind);
}

double CalcBendingAmplitudeAt(const Eigen::Vector3d& p_G_T1, const Eigen::Vector3d& p_G_L5,
                              const PelvisLandmarks& pelvis, Eigen::Vector3d* grad_p_T1) {
  const Eigen::Vector2d n = CalcIliacNormalFrontal(pelvis);
  const Eigen::Vector2d v = Frontal(p_G_T1 - p_G_L5);
  const double s = -Cross(n, v);
  const double c = n.dot(v);
  if (grad_p_T1) {
    const double d = s * s + c * c;
    // ds/dv = (n_z, -n_y), dc/dv = (n_y, n_z).
    const Eigen::Vector2d ds(n.y(), -n.x());
    const Eigen::Vector2d dc(n.x(), n.y());
    const Eigen::Vector2d g = (c * ds - s * dc) / d;
    *grad_p_T1 = Eigen::Vector3d(0.0, g.x(), g.y());
  }
  return std::atan2(s, c);
}

double CalcBendingAmplitude(const SpinePose& pose, const PelvisLandmarks& pelvis) {
  return CalcBendingAmplitudeAt(pose.X_G_V[0].translation(),
                                pose.X_G_V[kNumVertebrae - 1].translation(), pelvis, nullptr);
}

}  // namespace spine
