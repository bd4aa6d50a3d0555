#include "ik/marker_matching.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include "core/error.h"

namespace spine {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

int TrialMarkerMatch::num_matched() const {
  return static_cast<int>(
      std::count_if(trial_column.begin(), trial_column.end(),
                    [](const std::optional<int>& column) { return column.has_value(); }));
}

TrialMarkerMatch MatchTrialMarkers(const AvatarModel& model, const MarkerTrial& trial,
                                   const std::vector<std::string>& excluded) {
  std::vector<bool> is_excluded(model.num_markers(), false);
  for (const std::string& name : excluded) {
    const auto i = model.FindMarker(name);
    if (!i) {
      throw InputError(
          "--exclude", name,
          "no such avatar marker (avatar has " + std::to_string(model.num_markers()) + " markers)");
    }
    is_excluded[*i] = true;
  }
  TrialMarkerMatch match;
  match.trial_column.resize(model.num_markers());
  for (int i = 0; i < model.num_markers(); ++i) {
    const auto c = trial.FindMarker(model.markers()[i].name);
    if (!c) {
      match.model_markers_absent.push_back(model.markers()[i].name);
    } else if (!is_excluded[i]) {
      match.trial_column[i] = *c;
    }
  }
  for (const std::string& name : trial.marker_names) {
    if (!model.FindMarker(name)) match.trial_markers_unused.push_back(name);
  }
  return match;
}

std::vector<MarkerFrame> TrialMarkerFrames(const MarkerTrial& trial,
                                           const TrialMarkerMatch& match) {
  const int num_markers = static_cast<int>(match.trial_column.size());
  for (const std::optional<int>& c : match.trial_column) {
    if (c && (*c < 0 || *c >= trial.num_markers())) {
      throw std::invalid_argument("TrialMarkerFrames: column " + std::to_string(*c) +
                                  " of a trial with " + std::to_string(trial.num_markers()) +
                                  " markers");
    }
  }
  std::vector<MarkerFrame> frames(trial.num_frames(),
                                  MarkerFrame(num_markers, Eigen::Vector3d::Constant(kNaN)));
  for (int f = 0; f < trial.num_frames(); ++f) {
    for (int i = 0; i < num_markers; ++i) {
      if (match.trial_column[i]) frames[f][i] = trial.p_m[f][*match.trial_column[i]];
    }
  }
  return frames;
}

}  // namespace spine
