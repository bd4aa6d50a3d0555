// The pose-correction step (x') of the avatar pays off downstream: marker IK
// with the corrected avatar puts the vertebrae closer to the phantom's truth
// than with the rigidly registered skin alone.
#include <gtest/gtest.h>

#include "ik/avatar_builder.h"
#include "ik/avatar_stiffness.h"
#include "ik/ik_trial.h"
#include "phantom/marker_protocol.h"
#include "phantom/marker_trial.h"
#include "phantom/phantom_patient.h"
#include "test_support.h"

namespace spine {
namespace {

TEST(AvatarCorrection, CorrectedAvatarTracksTheTruthBetter) {
  const AvatarStiffnessTable stiffness = LoadAvatarStiffnessTable(DefaultAvatarStiffnessPath());
  PhantomOptions o;
  o.seed = 5101;
  const Phantom phantom = MakePhantom(o, testing::Table1(), testing::Morphometry());
  const PhantomScan scan = MakePhantomScan(phantom, testing::Morphometry());
  PhantomMarkerTrial trial = MakeLateralBendingTrial(phantom, scan);
  // Every third frame keeps the test quick and still spans the motion.
  MarkerTrial sub = trial.trial;
  sub.p_m.clear();
  sub.frame_numbers.clear();
  sub.times_s.clear();
  std::vector<int> kept;
  for (int f = 0; f < trial.trial.num_frames(); f += 3) {
    kept.push_back(f);
    sub.p_m.push_back(trial.trial.p_m[f]);
    sub.frame_numbers.push_back(trial.trial.frame_numbers[f]);
    sub.times_s.push_back(trial.trial.times_s[f]);
  }
  ScanMarkerSet markers;
  for (size_t m = 0; m < scan.layout.size(); ++m) {
    markers.p_G_m[scan.layout[m].name] = scan.p_G_xray_m[m];
    markers.p_S_m[scan.layout[m].name] = scan.p_S_scan_m[m];
  }
  double error[2] = {0, 0};
  double mean_marker[2] = {0, 0};
  for (int corrected = 0; corrected < 2; ++corrected) {
    AvatarBuildOptions options;
    options.bind_corrected_skin = corrected == 1;
    const AvatarBuildResult avatar =
        BuildAvatar(phantom.patient, stiffness, scan.scan_mesh_S, markers, options);
    mean_marker[corrected] = corrected ? avatar.mean_after_m : avatar.mean_before_m;
    const AvatarModel model(phantom.patient, stiffness, avatar.avatar_markers);
    const IkTrialRun run = RunIkTrial(model, sub);
    int n = 0;
    for (size_t i = 0; i < run.result.frames.size(); ++i) {
      if (run.result.frames[i].status != IkFrameStatus::kConverged) continue;
      for (Level v = 0; v < kNumVertebrae; ++v) {
        error[corrected] +=
            (run.result.frames[i].X_G_B[v].translation() - trial.X_G_V[kept[i]][v].translation())
                .norm();
        ++n;
      }
    }
    ASSERT_GT(n, 0);
    error[corrected] /= n;
  }
  // Marker error at the X-ray pose falls substantially with the correction.
  EXPECT_LT(mean_marker[1], 0.6 * mean_marker[0]) << mean_marker[0] << " -> " << mean_marker[1];
  // And the vertebrae tracked through the trial are closer to the truth.
  EXPECT_LT(error[1], error[0]) << "vertebral error " << error[0] * 1e3 << " mm -> "
                                << error[1] * 1e3 << " mm";
  std::printf("marker error %.2f -> %.2f mm; vertebral error %.2f -> %.2f mm\n",
              mean_marker[0] * 1e3, mean_marker[1] * 1e3, error[0] * 1e3, error[1] * 1e3);
}

}  // namespace
}  // namespace spine
