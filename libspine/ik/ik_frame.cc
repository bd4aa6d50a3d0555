#include "ik/ik_frame.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace spine {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

std::string IkFrameStatusName(IkFrameStatus status) {
  switch (status) {
    case IkFrameStatus::kConverged:
      return "converged";
    case IkFrameStatus::kMaxIterations:
      return "max_iterations";
    case IkFrameStatus::kSolverFailed:
      return "solver_failed";
    case IkFrameStatus::kTooFewMarkers:
      return "too_few_markers";
    case IkFrameStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

bool CheckFrameSize(const AvatarModel& model, const MarkerFrame& measured, IkFrameResult* result) {
  if (static_cast<int>(measured.size()) == model.num_markers()) return true;
  result->status = IkFrameStatus::kInvalidInput;
  result->message = "frame has " + std::to_string(measured.size()) + " markers, the avatar " +
                    std::to_string(model.num_markers());
  return false;
}

void EvaluateIkFrame(const AvatarModel& model, const AvatarPose& pose, const MarkerFrame& measured,
                     const std::vector<double>& weights, double lambda_m2_per_J,
                     IkFrameResult* result) {
  result->pose = pose;
  result->X_G_B = model.CalcBodyFrames(pose);
  result->marker_error_m.assign(model.num_markers(), kNaN);
  result->model_energy_J = model.CalcEnergy(pose);
  result->marker_cost_m2 = 0.0;
  result->marker_max_m = 0.0;
  result->markers_used = 0;
  double sum_sq = 0.0;
  for (int i = 0; i < model.num_markers(); ++i) {
    if (!(weights[i] > 0.0) || !measured[i].allFinite()) continue;
    const double e = (model.CalcMarkerPosition(i, result->X_G_B) - measured[i]).norm();
    result->marker_error_m[i] = e;
    result->marker_cost_m2 += weights[i] * e * e;
    result->marker_max_m = std::max(result->marker_max_m, e);
    sum_sq += e * e;
    ++result->markers_used;
  }
  result->marker_rms_m = result->markers_used ? std::sqrt(sum_sq / result->markers_used) : 0.0;
  result->objective_m2 = result->marker_cost_m2 + lambda_m2_per_J * result->model_energy_J;
}

double CalcIkObjective(const AvatarModel& model, const AvatarPose& pose,
                       const MarkerFrame& measured, const std::vector<double>& weights,
                       double lambda_m2_per_J) {
  const AvatarBodyFrames X_G_B = model.CalcBodyFrames(pose);
  double f = lambda_m2_per_J * model.CalcEnergy(pose);
  for (int i = 0; i < model.num_markers(); ++i) {
    if (!(weights[i] > 0.0) || !measured[i].allFinite()) continue;
    f += weights[i] * (model.CalcMarkerPosition(i, X_G_B) - measured[i]).squaredNorm();
  }
  return f;
}

}  // namespace spine
