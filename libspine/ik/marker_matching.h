#pragma once
// Which trial marker feeds which avatar marker: a trial's markers matched to
// the avatar's by name, once, with the markers excluded from the IK. The
// match gives the trial's frames in avatar marker order, the frames the IK
// solvers take. See docs/ik.md, "Trial markers".

#include <optional>
#include <string>
#include <vector>

#include "anatomy/marker_trial.h"
#include "ik/avatar_model.h"
#include "ik/ik_frame.h"

namespace spine {

/// A trial's markers matched to an avatar's by name.
struct TrialMarkerMatch {
  /// Per avatar marker (AvatarModel::markers() order): the trial's column
  /// (index into MarkerTrial::marker_names and each p_m[frame]) that feeds
  /// it; none when the trial lacks the marker or it is excluded.
  std::vector<std::optional<int>> trial_column;
  /// Trial markers the avatar does not have (ignored), in trial order.
  std::vector<std::string> trial_markers_unused;
  /// Avatar markers the trial does not have (missing in every frame),
  /// excluded or not, in avatar order.
  std::vector<std::string> model_markers_absent;

  /// Avatar markers fed by a trial column.
  int num_matched() const;
};

/// Matches the trial's marker names to the avatar's. `excluded` names
/// avatar markers never fed (no column, as if the trial lacked them; not
/// listed absent unless the trial lacks them); duplicates are allowed.
/// @throws InputError for an excluded name the avatar lacks, the first in
/// order: "--exclude: NAME: no such avatar marker (avatar has N markers)",
/// the message of spine-ik's --exclude.
TrialMarkerMatch MatchTrialMarkers(const AvatarModel& model, const MarkerTrial& trial,
                                   const std::vector<std::string>& excluded = {});

/// The trial's frames in avatar marker order: each avatar marker's position
/// from its column (m, the trial's frame), NaN when it has none.
/// Precondition: `match` is of `trial` (MatchTrialMarkers).
/// @throws std::invalid_argument for a column the trial does not have.
std::vector<MarkerFrame> TrialMarkerFrames(const MarkerTrial& trial, const TrialMarkerMatch& match);

}  // namespace spine
