// A trial in memory as a stream, read back whole; a lookahead gives the
// frames it read ahead first, then the rest, in order.
#include "anatomy/marker_trial_stream.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <gtest/gtest.h>

namespace spine {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

MarkerTrial SmallTrial(int num_frames) {
  MarkerTrial trial;
  trial.source = "small.trc";
  trial.data_rate_Hz = 50.0;
  trial.camera_rate_Hz = 100.0;
  trial.file_units = "mm";
  trial.header = {{"DataRate", "50"}, {"Units", "mm"}};
  trial.marker_names = {"A", "B"};
  for (int f = 0; f < num_frames; ++f) {
    trial.frame_numbers.push_back(7 + f);
    trial.times_s.push_back(0.02 * f);
    trial.p_m.push_back({Eigen::Vector3d(f, 2.0 * f, 3.0), Eigen::Vector3d::Constant(kNaN)});
  }
  return trial;
}

void ExpectSameTrial(const MarkerTrial& a, const MarkerTrial& b) {
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(a.data_rate_Hz, b.data_rate_Hz);
  EXPECT_EQ(a.camera_rate_Hz, b.camera_rate_Hz);
  EXPECT_EQ(a.file_units, b.file_units);
  EXPECT_EQ(a.header, b.header);
  EXPECT_EQ(a.marker_names, b.marker_names);
  EXPECT_EQ(a.frame_numbers, b.frame_numbers);
  EXPECT_EQ(a.times_s, b.times_s);
  ASSERT_EQ(a.num_frames(), b.num_frames());
  for (int f = 0; f < a.num_frames(); ++f) {
    ASSERT_EQ(a.p_m[f].size(), b.p_m[f].size());
    for (std::size_t k = 0; k < a.p_m[f].size(); ++k) {
      for (int i = 0; i < 3; ++i) {
        const double x = a.p_m[f][k][i], y = b.p_m[f][k][i];
        EXPECT_TRUE(x == y || (std::isnan(x) && std::isnan(y))) << f << " " << k;
      }
    }
  }
}

TEST(MarkerTrialStream, AMemoryStreamReadsBackAsTheTrial) {
  const MarkerTrial trial = SmallTrial(5);
  MarkerTrialMemoryStream stream(trial);
  EXPECT_EQ(stream.header().num_frames, std::optional<int>(5));
  EXPECT_EQ(stream.header().FindMarker("B"), std::optional<int>(1));
  EXPECT_EQ(stream.header().FindMarker("C"), std::nullopt);
  ExpectSameTrial(ReadWholeTrial(stream), trial);
  MarkerTrialFrame frame;
  EXPECT_FALSE(stream.Next(&frame));
  // Without frame numbers the frames are numbered 1, 2, ...
  MarkerTrial unnumbered = trial;
  unnumbered.frame_numbers.clear();
  MarkerTrialMemoryStream numbered(unnumbered);
  ASSERT_TRUE(numbered.Next(&frame));
  ASSERT_TRUE(numbered.Next(&frame));
  EXPECT_EQ(frame.frame_number, 2);
  MarkerTrial bad = trial;
  bad.p_m[3].pop_back();
  EXPECT_THROW(MarkerTrialMemoryStream{bad}, std::invalid_argument);
}

TEST(MarkerTrialStream, ALookaheadGivesTheFramesItReadFirstThenTheRest) {
  const MarkerTrial trial = SmallTrial(6);
  MarkerTrialMemoryStream source(trial);
  MarkerTrialLookahead stream(source);
  // Until the frame numbered 9 (the third), at most 5.
  const MarkerTrial& ahead =
      stream.ReadAhead(5, [](const MarkerTrialFrame& f) { return f.frame_number == 9; });
  EXPECT_EQ(ahead.frame_numbers, (std::vector<int>{7, 8, 9}));
  EXPECT_EQ(ahead.marker_names, trial.marker_names);
  EXPECT_EQ(ahead.data_rate_Hz, 50.0);
  MarkerTrialFrame frame;
  ASSERT_TRUE(stream.Next(&frame));
  EXPECT_EQ(frame.frame_number, 7);
  // Reading further ahead drops what was given, keeps the rest, stops at
  // the limit.
  const MarkerTrial& more = stream.ReadAhead(3, [](const MarkerTrialFrame&) { return false; });
  EXPECT_EQ(more.frame_numbers, (std::vector<int>{8, 9, 10}));
  ExpectSameTrial(ReadWholeTrial(stream), [&] {
    MarkerTrial rest = trial;
    rest.frame_numbers.erase(rest.frame_numbers.begin());
    rest.times_s.erase(rest.times_s.begin());
    rest.p_m.erase(rest.p_m.begin());
    return rest;
  }());
}

}  // namespace
}  // namespace spine
