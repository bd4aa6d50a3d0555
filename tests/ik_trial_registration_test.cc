// The trial's lab frame found by registration onto the avatar's reference
// markers, the checks that refuse a trial not in G or mislabelled, the
// static trial's median, the marker map and the view that applies them.
#include "ik/trial_registration.h"

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "anatomy/marker_trial_view.h"
#include "core/error.h"
#include "core/units.h"
#include "ik/avatar_marker_sets.h"
#include "ik/marker_map.h"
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

/// A lab frame rotated 90 deg about Z and tilted 10 deg about X, its origin
/// 1.5 m away: X_LG maps G into the lab.
Eigen::Isometry3d LabFromXray() {
  Eigen::Isometry3d X_LG = Eigen::Isometry3d::Identity();
  X_LG.linear() = (Eigen::AngleAxisd(units::DegToRad(90.0), Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(units::DegToRad(10.0), Eigen::Vector3d::UnitX()))
                      .toRotationMatrix();
  X_LG.translation() = Eigen::Vector3d(1.5, -0.3, 0.8);
  return X_LG;
}

std::vector<Eigen::Vector3d> Transformed(const Eigen::Isometry3d& X,
                                         std::vector<Eigen::Vector3d> p) {
  for (auto& q : p) q = X * q;
  return p;
}

TEST(TrialRegistration, RecoversTheLabFrameExactlyFromNoiseFreeReferenceMarkers) {
  const AvatarModel& model = RadioOpaqueAvatar();
  const Eigen::Isometry3d X_LG = LabFromXray();
  const std::vector<Eigen::Vector3d> p_L =
      Transformed(X_LG, MarkersAt(model, model.ReferencePose()));
  const TrialFrameFit fit = FitTrialFrame(model, p_L, {}, TrialRegistrationOptions(), "frame 1", 1);
  ASSERT_TRUE(fit.registration.IsUsable()) << fit.registration.message;
  EXPECT_EQ(fit.num_markers, 18);
  const Eigen::Isometry3d X_GL = X_LG.inverse();
  EXPECT_LT((fit.registration.X_GS.matrix() - X_GL.matrix()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(fit.rotation_rad, Eigen::AngleAxisd(X_GL.rotation()).angle(), 1e-9);
  EXPECT_NO_THROW(CheckTrialFrameFit(fit, TrialRegistrationOptions(), "t.trc"));
  // Said to be in G as read, it is refused as a lab frame.
  try {
    CheckTrialInXrayFrame(fit, TrialRegistrationOptions(), "t.trc", "as read");
    FAIL() << "a trial in a lab frame passed as G";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("probably in a lab frame"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("t.trc: frame 1"), std::string::npos) << e.what();
  }
}

TEST(TrialRegistration, NoisyBentStandingFrameRegistersWithinItsNoiseAndPassesTheChecks) {
  // Richer than the fit: the markers at a slightly bent pose (posture
  // differs from the X-rays') plus 1 mm of noise per axis.
  const AvatarModel& model = RadioOpaqueAvatar();
  const Eigen::Isometry3d X_LG = LabFromXray();
  constexpr double kNoise_m = 1e-3;
  const std::vector<Eigen::Vector3d> p_G =
      MarkersAt(model, LateralBendingPose(model, units::DegToRad(2.0)), kNoise_m, 11u);
  const TrialFrameFit fit =
      FitTrialFrame(model, Transformed(X_LG, p_G), {}, TrialRegistrationOptions(), "frame 7", 7);
  ASSERT_TRUE(fit.registration.IsUsable()) << fit.registration.message;
  EXPECT_TRUE(fit.registration.outlier_names.empty());
  // The fitted X_GL places the markers where the avatar's are up to the
  // noise and the 2-degree bend: residual RMS of a few mm. A rigid fit of a
  // bent trunk turns with part of the bend, so X_GL is off the true one by
  // less than the bend's angle (the posture a reference frame must not
  // have; docs/ik.md).
  EXPECT_LT(fit.registration.inlier_rms_m, 5e-3);
  const Eigen::Isometry3d error = fit.registration.X_GS * X_LG;
  EXPECT_LT(error.translation().norm(), 5e-3);
  EXPECT_LT(Eigen::AngleAxisd(error.rotation()).angle(), units::DegToRad(2.0));
  EXPECT_NO_THROW(CheckTrialFrameFit(fit, TrialRegistrationOptions(), "t.trc"));
  // In G as read (no lab transform) the same frame passes as G.
  const TrialFrameFit in_G =
      FitTrialFrame(model, p_G, {}, TrialRegistrationOptions(), "frame 7", 7);
  EXPECT_NO_THROW(CheckTrialInXrayFrame(in_G, TrialRegistrationOptions(), "t.trc", "as read"));
  EXPECT_LT(in_G.rotation_rad, units::DegToRad(2.0));
  EXPECT_LT(in_G.shift_m, 0.02);
}

TEST(TrialRegistration, TwoSwappedLabelsAreNamedAsOutliersAndRefused) {
  const AvatarModel& model = RadioOpaqueAvatar();
  std::vector<Eigen::Vector3d> p_L =
      Transformed(LabFromXray(), MarkersAt(model, model.ReferencePose(), 1e-3, 5u));
  const int a = *model.FindMarker("T4_LL");
  const int b = *model.FindMarker("T10_R");
  std::swap(p_L[a], p_L[b]);
  const TrialFrameFit fit = FitTrialFrame(model, p_L, {}, TrialRegistrationOptions(), "frame 1", 1);
  EXPECT_EQ(fit.registration.outlier_names, (std::vector<std::string>{"T10_R", "T4_LL"}));
  try {
    CheckTrialFrameFit(fit, TrialRegistrationOptions(), "t.trc");
    FAIL() << "swapped labels were accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("T4_LL ("), std::string::npos) << m;
    EXPECT_NE(m.find("T10_R ("), std::string::npos) << m;
    EXPECT_NE(m.find("swapped"), std::string::npos) << m;
  }
  // Excluded, the two leave a registration that passes.
  const TrialFrameFit without =
      FitTrialFrame(model, p_L, {"T4_LL", "T10_R"}, TrialRegistrationOptions(), "frame 1", 1);
  EXPECT_EQ(without.num_markers, 16);
  EXPECT_NO_THROW(CheckTrialFrameFit(without, TrialRegistrationOptions(), "t.trc"));
}

TEST(TrialRegistration, TooFewMarkersAreRefusedNamingTheCount) {
  const AvatarModel& model = RadioOpaqueAvatar();
  std::vector<Eigen::Vector3d> p = MarkersAt(model, model.ReferencePose());
  for (std::size_t i = 4; i < p.size(); ++i) p[i] = Eigen::Vector3d::Constant(std::nan(""));
  const TrialFrameFit fit = FitTrialFrame(model, p, {}, TrialRegistrationOptions(), "frame 1", 1);
  EXPECT_EQ(fit.num_markers, 4);
  try {
    CheckTrialFrameFit(fit, TrialRegistrationOptions(), "t.trc");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("4 avatar markers present"), std::string::npos)
        << e.what();
  }
}

TEST(TrialRegistration, StaticFramesReduceToTheMedianAndTheirSpread) {
  // One marker at x = 0, 1, 2, 3, 100 mm (one outlier frame), one never seen.
  std::vector<std::vector<Eigen::Vector3d>> frames;
  for (const double x_mm : {3.0, 0.0, 100.0, 1.0, 2.0}) {
    frames.push_back(
        {Eigen::Vector3d(units::MmToM(x_mm), 0.5, 1.0), Eigen::Vector3d::Constant(std::nan(""))});
  }
  const StaticTrialMarkers s = ReduceStaticFrames(frames, 2);
  EXPECT_EQ(s.num_frames, 5);
  EXPECT_NEAR(s.p_m[0].x(), units::MmToM(2.0), 1e-15);
  EXPECT_NEAR(s.p_m[0].y(), 0.5, 1e-15);
  // Distances from the median: 1, 2, 98, 1, 0 mm; the 90th percentile of 5
  // (index 4 of the sorted 0, 1, 1, 2, 98) is 98 mm.
  EXPECT_NEAR(s.spread_m[0], units::MmToM(98.0), 1e-12);
  EXPECT_TRUE(std::isnan(s.p_m[1].x()));
  EXPECT_TRUE(std::isnan(s.spread_m[1]));
  // An even count: the median is the mean of the middle two.
  frames.pop_back();
  EXPECT_NEAR(ReduceStaticFrames(frames, 2).p_m[0].x(), units::MmToM(2.0), 1e-15);
}

TEST(MarkerMap, RenamesTheLabsLabelsAndReportsWhatItDoesNotAccountFor) {
  const AvatarModel& model = RadioOpaqueAvatar();
  MarkerMap map;
  map.source = "map.csv";
  map.entries = {{"Pat:T1mid", "T1_mid", 2}, {"Pat:T4LL", "T4_LL", 3}, {"Pat:GONE", "L3_L", 4}};
  const MarkerMapApplication a =
      ApplyMarkerMap(map, model, {"Pat:T1mid", "Pat:T4LL", "T7_mid", "Pat:ELBOW"}, "t.c3d");
  EXPECT_EQ(a.marker_names, (std::vector<std::string>{"T1_mid", "T4_LL", "T7_mid", "Pat:ELBOW"}));
  ASSERT_EQ(a.mapped.size(), 2u);
  EXPECT_EQ(a.mapped[1], (std::pair<std::string, std::string>{"Pat:T4LL", "T4_LL"}));
  EXPECT_EQ(a.map_labels_absent_from_trial, (std::vector<std::string>{"Pat:GONE"}));
  EXPECT_EQ(a.labels_unmapped, (std::vector<std::string>{"Pat:ELBOW"}));
}

TEST(MarkerMap, RefusesAnUnknownMarkerARepeatedLabelOrMarkerAndTwoLabelsFeedingOneMarker) {
  const AvatarModel& model = RadioOpaqueAvatar();
  const auto message = [&](const MarkerMap& map, const std::vector<std::string>& labels) {
    try {
      ApplyMarkerMap(map, model, labels, "t.c3d");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  MarkerMap unknown{"map.csv", {{"A", "T99_mid", 2}}};
  EXPECT_NE(message(unknown, {"A"}).find("map.csv: line 2: avatar_marker 'T99_mid'"),
            std::string::npos)
      << message(unknown, {"A"});
  MarkerMap twice{"map.csv", {{"A", "T1_mid", 2}, {"A", "T1_L", 3}}};
  EXPECT_NE(message(twice, {"A"}).find("line 3: lab label 'A' is mapped twice (also on line 2)"),
            std::string::npos)
      << message(twice, {"A"});
  MarkerMap one_marker{"map.csv", {{"A", "T1_mid", 2}, {"B", "T1_mid", 3}}};
  EXPECT_NE(message(one_marker, {"A"}).find("given to lab labels 'A' and 'B'"), std::string::npos);
  MarkerMap shadow{"map.csv", {{"A", "T1_mid", 2}}};
  EXPECT_NE(message(shadow, {"A", "T1_mid"})
                .find("t.c3d: markers: trial labels 'A' and 'T1_mid' would both feed avatar "
                      "marker 'T1_mid'"),
            std::string::npos)
      << message(shadow, {"A", "T1_mid"});
}

TEST(MarkerTrialView, MapsPresentPositionsAndRenamesKeepingGaps) {
  MarkerTrial trial;
  trial.marker_names = {"a", "b"};
  trial.frame_numbers = {5};
  trial.times_s = {0.04};
  trial.p_m = {{Eigen::Vector3d(1, 2, 3), Eigen::Vector3d::Constant(std::nan(""))}};
  MarkerTrialMemoryStream source(trial);
  const Eigen::Isometry3d X_GL = LabFromXray();
  MarkerTrialView view(source, X_GL, {"A", "B"});
  EXPECT_EQ(view.header().marker_names, (std::vector<std::string>{"A", "B"}));
  MarkerTrialFrame f;
  ASSERT_TRUE(view.Next(&f));
  EXPECT_EQ(f.frame_number, 5);
  EXPECT_LT((f.p_m[0] - X_GL * Eigen::Vector3d(1, 2, 3)).norm(), 1e-15);
  EXPECT_TRUE(std::isnan(f.p_m[1].x()));
  EXPECT_FALSE(view.Next(&f));
  MarkerTrialMemoryStream again(trial);
  EXPECT_THROW(MarkerTrialView(again, X_GL, {"only one"}), std::invalid_argument);
}

}  // namespace
}  // namespace spine
