#include "ik/marker_matching.h"

#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.h"
#include "ik/avatar_marker_sets.h"
#include "ik/ik_frame.h"
#include "ik/ik_trial.h"
#include "ik/marker_ik.h"
#include "test_support.h"
#include "testing/synthetic_motion.h"

namespace spine {
namespace {

using testing::MarkersAt;

const AvatarModel& RadioOpaqueAvatar() {
  static const AvatarModel model(testing::ExamplePatient(), testing::AvatarTable(),
                                 MakeRadioOpaqueMarkerSet());
  return model;
}

/// A trial at 100 Hz of `num_frames` frames of `pose` (noise-free) holding
/// the avatar markers `indices` in that order, then the extra names, whose
/// positions are (1, 2, 3) m.
MarkerTrial TrialOf(const AvatarModel& model, const std::vector<int>& indices,
                    const std::vector<std::string>& extra, int num_frames) {
  MarkerTrial trial;
  trial.data_rate_Hz = 100.0;
  for (int i : indices) trial.marker_names.push_back(model.markers()[i].name);
  for (const std::string& name : extra) trial.marker_names.push_back(name);
  for (int f = 0; f < num_frames; ++f) {
    const MarkerFrame all = MarkersAt(model, LateralBendingPose(model, 0.02 * f));
    std::vector<Eigen::Vector3d> row;
    for (int i : indices) row.push_back(all[i]);
    for (std::size_t k = 0; k < extra.size(); ++k) row.emplace_back(1.0, 2.0, 3.0);
    trial.frame_numbers.push_back(f + 1);
    trial.times_s.push_back(f / 100.0);
    trial.p_m.push_back(row);
  }
  return trial;
}

TEST(IkMarkerMatching, AnExcludedNameNotOnTheAvatarIsRefusedWithSpineIksMessage) {
  const AvatarModel& model = RadioOpaqueAvatar();
  ASSERT_EQ(model.num_markers(), 18);
  std::vector<int> all(18);
  for (int i = 0; i < 18; ++i) all[i] = i;
  const MarkerTrial trial = TrialOf(model, all, {}, 1);
  try {
    MatchTrialMarkers(model, trial, {"T4_LL", "NOPE", "ALSO_NOT"});
    FAIL() << "an unknown excluded name was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "--exclude: NOPE: no such avatar marker (avatar has 18 markers)");
    EXPECT_EQ(e.file(), "--exclude");
    EXPECT_EQ(e.field(), "NOPE");
  }
  // Known names, repeated or not, are accepted.
  EXPECT_EQ(MatchTrialMarkers(model, trial, {"T4_LL", "T4_LL", "T1_mid"}).num_matched(), 16);
}

// Trial markers in another order than the avatar's, two avatar markers the
// trial lacks, two trial markers the avatar lacks, one excluded marker the
// trial has and one it lacks.
TEST(IkMarkerMatching, ListsUnusedAndAbsentMarkersAndFeedsTheRest) {
  const AvatarModel& model = RadioOpaqueAvatar();
  const std::vector<int> held = {17, 0, 1, 2, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14, 15, 16};
  const MarkerTrial trial = TrialOf(model, held, {"Sternum", "C7"}, 3);
  const std::string excluded_held = model.markers()[6].name;    // T4_LL
  const std::string excluded_absent = model.markers()[3].name;  // also absent
  const TrialMarkerMatch match = MatchTrialMarkers(model, trial, {excluded_held, excluded_absent});

  ASSERT_EQ(match.trial_column.size(), 18u);
  for (int k = 0; k < static_cast<int>(held.size()); ++k) {
    const int i = held[k];
    if (i == 6) {
      EXPECT_FALSE(match.trial_column[i].has_value()) << "excluded";
    } else {
      EXPECT_EQ(match.trial_column[i], std::optional<int>(k)) << model.markers()[i].name;
    }
  }
  EXPECT_FALSE(match.trial_column[3].has_value());
  EXPECT_FALSE(match.trial_column[10].has_value());
  EXPECT_EQ(match.num_matched(), 15);
  EXPECT_EQ(match.trial_markers_unused, (std::vector<std::string>{"Sternum", "C7"}));
  EXPECT_EQ(match.model_markers_absent,
            (std::vector<std::string>{model.markers()[3].name, model.markers()[10].name}));

  // The frames in avatar order: a marker the trial lacks and an excluded one
  // are missing in every frame; the others are the trial's positions.
  const std::vector<MarkerFrame> frames = TrialMarkerFrames(trial, match);
  ASSERT_EQ(frames.size(), 3u);
  for (int f = 0; f < 3; ++f) {
    ASSERT_EQ(frames[f].size(), 18u);
    for (int i : {3, 6, 10}) EXPECT_TRUE(frames[f][i].array().isNaN().all()) << f << " " << i;
    for (int k = 0; k < static_cast<int>(held.size()); ++k) {
      if (held[k] == 6) continue;
      EXPECT_EQ(frames[f][held[k]], trial.p_m[f][k]) << f << " " << k;
    }
  }
  // Without exclusions T4_LL is fed from its column (6 in the trial, too).
  const TrialMarkerMatch plain = MatchTrialMarkers(model, trial);
  EXPECT_EQ(plain.trial_column[6], std::optional<int>(6));
  EXPECT_EQ(plain.num_matched(), 16);
  EXPECT_EQ(plain.model_markers_absent, match.model_markers_absent);

  TrialMarkerMatch foreign = plain;
  foreign.trial_column[0] = 18;  // the trial has 18 columns: 0..17
  EXPECT_THROW(TrialMarkerFrames(trial, foreign), std::invalid_argument);
}

// A marker the trial holds but never measured (NaN in every frame) keeps its
// column and is not listed absent; the solvers skip it in every frame, as
// they skip one the trial lacks.
TEST(IkMarkerMatching, AMarkerMissingInEveryFrameIsSkippedLikeAnAbsentOne) {
  const AvatarModel& model = RadioOpaqueAvatar();
  std::vector<int> held;
  for (int i = 0; i < 18; ++i) {
    if (i != 10) held.push_back(i);
  }
  MarkerTrial trial = TrialOf(model, held, {}, 4);
  for (auto& row : trial.p_m) row[2] = Eigen::Vector3d::Constant(std::nan(""));
  const TrialMarkerMatch match = MatchTrialMarkers(model, trial);
  EXPECT_EQ(match.trial_column[2], std::optional<int>(2));
  EXPECT_EQ(match.model_markers_absent, std::vector<std::string>{model.markers()[10].name});
  EXPECT_TRUE(match.trial_markers_unused.empty());
  EXPECT_EQ(match.num_matched(), 17);

  MarkerIkOptions options;
  options.temporal_sd_per_sqrt_s = 0.0;
  AvatarIkSolver solver(model, options);
  const IkTrialResult result = solver.SolveTrial(trial, match);
  EXPECT_EQ(result.model_markers_absent, match.model_markers_absent);
  EXPECT_TRUE(result.trial_markers_unused.empty());
  ASSERT_EQ(result.frames.size(), 4u);
  EXPECT_EQ(result.num_converged, 4) << result.message;
  for (const IkFrameResult& frame : result.frames) {
    EXPECT_EQ(frame.markers_used, 16);
    EXPECT_TRUE(std::isnan(frame.marker_error_m[2]));
    EXPECT_TRUE(std::isnan(frame.marker_error_m[10]));
    EXPECT_LT(frame.marker_max_m, 1e-3);
  }
}

// RunIkTrial counts the avatar markers the trial names, the options'
// excluded ones included, and refuses fewer than min_matched_markers.
TEST(IkMarkerMatching, RunIkTrialRefusesTooFewMatchedNames) {
  const AvatarModel& model = RadioOpaqueAvatar();
  IkTrialRunOptions options;
  ASSERT_EQ(options.min_matched_markers, 3);
  options.ik.excluded_markers = {model.markers()[0].name};
  try {
    RunIkTrial(model, TrialOf(model, {0, 5}, {"Sternum"}, 2), options);
    FAIL() << "two matched names were accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              "only 2 of the trial's markers match the avatar's 18 (at least 3 needed)");
  }
  // Three names, one excluded: accepted; every frame has 2 usable markers.
  const IkTrialRun run = RunIkTrial(model, TrialOf(model, {0, 5, 9}, {}, 2), options);
  ASSERT_EQ(run.result.frames.size(), 2u);
  EXPECT_EQ(run.result.num_not_solved, 2);
  EXPECT_EQ(run.result.frames[0].status, IkFrameStatus::kTooFewMarkers);
  EXPECT_EQ(run.result.model_markers_absent.size(), 15u);
}

}  // namespace
}  // namespace spine
