// spine-ik's tables written a row at a time (IkTableWriter) are the bytes of
// the whole-trial strings, with poses.sto's row count known up front or not;
// result.json of a summary.
#include "io/ik_report.h"

#include <filesystem>
#include <limits>
#include <stdexcept>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "ik/avatar_marker_sets.h"
#include "ik/ik_trial.h"
#include "test_support.h"
#include "testing/synthetic_motion.h"

namespace spine {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const AvatarModel& RadioOpaqueAvatar() {
  static const AvatarModel model(testing::ExamplePatient(), testing::AvatarTable(),
                                 MakeRadioOpaqueMarkerSet());
  return model;
}

// 12 frames of a bend; frames 4 and 5 hold two markers (not solved).
MarkerTrial SmallTrial(const AvatarModel& model) {
  MarkerTrial trial;
  trial.source = "small.trc";
  trial.data_rate_Hz = 100.0;
  for (const AvatarMarker& m : model.markers()) trial.marker_names.push_back(m.name);
  for (int f = 0; f < 12; ++f) {
    MarkerFrame row = testing::MarkersAt(model, LateralBendingPose(model, 0.01 * f), 1e-3, f + 3);
    if (f == 4 || f == 5) {
      for (std::size_t i = 2; i < row.size(); ++i) row[i] = Eigen::Vector3d::Constant(kNaN);
    }
    trial.frame_numbers.push_back(f + 1);
    trial.times_s.push_back(f / 100.0);
    trial.p_m.push_back(row);
  }
  return trial;
}

TEST(IkTableWriter, WritesTheBytesOfTheWholeTrialTablesWithOrWithoutTheRowCount) {
  const AvatarModel& model = RadioOpaqueAvatar();
  const MarkerTrial trial = SmallTrial(model);
  const IkTrialRun run = RunIkTrial(model, trial);
  ASSERT_EQ(run.result.num_not_solved, 2) << run.result.message;
  for (const bool count_known : {true, false}) {
    const std::string dir = testing::MakeTempDir("ik_tables");
    IkTableWriter writer(dir, model,
                         count_known ? std::optional<int>(trial.num_frames()) : std::nullopt);
    for (int f = 0; f < trial.num_frames(); ++f)
      writer.Add(trial.frame_numbers[f], trial.times_s[f], run.result.frames[f]);
    EXPECT_EQ(fs::exists(fs::path(dir) / IkTableWriter::kIkStoRowsFile), !count_known);
    writer.Finish();
    EXPECT_EQ(testing::Slurp(dir + "/poses.csv"), IkPosesToCsv(model, trial, run)) << count_known;
    EXPECT_EQ(testing::Slurp(dir + "/poses.sto"), IkPosesToSto(model, trial, run)) << count_known;
    EXPECT_EQ(testing::Slurp(dir + "/marker_errors.csv"), IkMarkerErrorsToCsv(model, trial, run))
        << count_known;
    int files = 0;
    for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
    EXPECT_EQ(files, 3) << "the temporary rows file is left";
    fs::remove_all(dir);
  }
}

TEST(IkTableWriter, AnnouncedRowsMustBeWrittenAndAnUnwritableFolderFails) {
  const AvatarModel& model = RadioOpaqueAvatar();
  const MarkerTrial trial = SmallTrial(model);
  const IkTrialRun run = RunIkTrial(model, trial);
  const std::string dir = testing::MakeTempDir("ik_tables");
  IkTableWriter writer(dir, model, 5);
  writer.Add(1, 0.0, run.result.frames[0]);
  EXPECT_THROW(writer.Finish(), std::logic_error);
  fs::remove_all(dir);
  try {
    IkTableWriter absent(dir + "/no/such/folder", model, 1);
    FAIL() << "opened files in a missing folder";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write " + dir + "/no/such/folder/poses.csv"),
              std::string::npos)
        << e.what();
  }
}

TEST(IkTableWriter, ResultJsonCountsEveryStatusAndTheFailuresNotListed) {
  const AvatarModel& model = RadioOpaqueAvatar();
  const MarkerTrial trial = SmallTrial(model);
  const IkTrialSummary summary = SummarizeIkTrial(trial, RunIkTrial(model, trial), 1);
  const nlohmann::json doc =
      nlohmann::json::parse(IkTrialSummaryToJson(model, "small.trc", summary, "0.0"));
  EXPECT_EQ(doc["format"], "libspine-ik-result");
  EXPECT_EQ(doc["status"], "partial");
  EXPECT_EQ(doc["trial"], "small.trc");
  EXPECT_EQ(doc["frames"], 12);
  EXPECT_EQ(doc["frames_converged"], 10);
  EXPECT_EQ(doc["frames_not_solved"], 2);
  EXPECT_EQ(doc["frames_by_status"], nlohmann::json({{"converged", 10},
                                                     {"max_iterations", 0},
                                                     {"solver_failed", 0},
                                                     {"too_few_markers", 2},
                                                     {"invalid_input", 0}}));
  ASSERT_EQ(doc["frames_not_converged"].size(), 1u);
  EXPECT_EQ(doc["frames_not_converged"][0]["frame"], 5);
  EXPECT_EQ(doc["frames_not_converged"][0]["status"], "too_few_markers");
  EXPECT_EQ(doc["frames_not_converged_unlisted"], 1);
  EXPECT_DOUBLE_EQ(doc["mean_rms_mm"].get<double>(), 1e3 * summary.mean_rms_m);
}

}  // namespace
}  // namespace spine
