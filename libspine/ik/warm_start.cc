#include "ik/warm_start.h"

#include <cmath>

#include "core/rotation.h"

namespace spine {

double TemporalPriorWeight(double sd_per_sqrt_s, double rate_Hz, int frames_elapsed) {
  if (!(sd_per_sqrt_s > 0.0) || !(rate_Hz > 0.0) || frames_elapsed < 1) return 0.0;
  // sigma in mm or mrad; T = (1 mm)^2 sum (1e3 dx / sigma)^2 = sum dx^2 / sigma^2 (m^2).
  const double sigma = sd_per_sqrt_s * std::sqrt(frames_elapsed / rate_Hz);
  return 1.0 / (sigma * sigma);
}

double CalcTemporalPriorCost(const AvatarPose& pose, const AvatarPose& prior, double weight) {
  if (!(weight > 0.0)) return 0.0;
  double sum = 0.0;
  for (int j = 0; j < kNumAvatarJoints; ++j) {
    sum += (pose.r_F_rad[j] - prior.r_F_rad[j]).squaredNorm() +
           (pose.d_F_m[j] - prior.d_F_m[j]).squaredNorm();
  }
  sum += LogSO3(pose.X_G_P.linear() * prior.X_G_P.linear().transpose()).squaredNorm() +
         (pose.X_G_P.translation() - prior.X_G_P.translation()).squaredNorm();
  return weight * sum;
}

AvatarPose ExtrapolatePose(const AvatarPose& a, const AvatarPose& b) {
  AvatarPose pose;
  for (int j = 0; j < kNumAvatarJoints; ++j) {
    pose.r_F_rad[j] = 2.0 * b.r_F_rad[j] - a.r_F_rad[j];
    pose.d_F_m[j] = 2.0 * b.d_F_m[j] - a.d_F_m[j];
  }
  const Eigen::Matrix3d R_b = b.X_G_P.linear();
  // Re-orthonormalised: the product of three rotations drifts by rounding.
  pose.X_G_P.linear() = ExpSO3(LogSO3(R_b * a.X_G_P.linear().transpose() * R_b));
  pose.X_G_P.translation() = 2.0 * b.X_G_P.translation() - a.X_G_P.translation();
  return pose;
}

AvatarPose IkWarmStart::Start(const AvatarModel& model, const MarkerFrame& measured,
                              const std::vector<double>& weights, double lambda_m2_per_J,
                              bool predict, bool* predicted, double temporal_weight) const {
  if (predicted) *predicted = false;
  if (!predict || !has_velocity_) return last_;
  AvatarPose extrapolated = ExtrapolatePose(before_last_, last_);
  // The prior's term is 0 at last_ itself.
  const double f_extrapolated =
      CalcIkObjective(model, extrapolated, measured, weights, lambda_m2_per_J) +
      CalcTemporalPriorCost(extrapolated, last_, temporal_weight);
  if (!(f_extrapolated < CalcIkObjective(model, last_, measured, weights, lambda_m2_per_J))) {
    return last_;
  }
  if (predicted) *predicted = true;
  return extrapolated;
}

}  // namespace spine
