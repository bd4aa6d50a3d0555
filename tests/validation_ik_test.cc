// Phantom validation of the avatar and the marker IK (ctest -L validation):
// lateral-bending marker trials (soft-tissue artefact, noise, missing
// markers) of phantom patients, solved by spine-avatar's pipeline and the
// regularised marker IK, scored per vertebra against the hidden truth in the
// layout of Table 3 of the 2023 paper, beside its values. Fails when the mean
// 3D vertebral error exceeds 1 cm.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/units.h"
#include "ik/avatar_builder.h"
#include "ik/avatar_stiffness.h"
#include "ik/ik_trial.h"
#include "metrics/isb_angles.h"
#include "phantom/marker_protocol.h"
#include "phantom/marker_trial.h"
#include "phantom/phantom_patient.h"
#include "test_support.h"

namespace spine {
namespace {

using Stat = testing::RunningStat;

constexpr int kPatients = 3;
constexpr uint64_t kFirstSeed = 5100;
// The acceptance bound on the mean 3D vertebral error.
constexpr double kMaxMean3dError_m = 0.01;

TEST(Validation, MarkerIkOnPhantomTrialsReproducesTable3Of2023) {
  const AvatarStiffnessTable stiffness = LoadAvatarStiffnessTable(DefaultAvatarStiffnessPath());
  // [vertebra][quantity]: 3D, AP, ML, IS (m); coronal, sagittal, axial (rad).
  std::array<std::array<Stat, 7>, kNumVertebrae + 1> stats;
  int frames = 0, converged = 0;
  for (int i = 0; i < kPatients; ++i) {
    PhantomOptions o;
    o.seed = kFirstSeed + i;
    const Phantom phantom = MakePhantom(o, testing::Table1(), testing::Morphometry());
    const PhantomScan scan = MakePhantomScan(phantom, testing::Morphometry());
    const PhantomMarkerTrial trial = MakeLateralBendingTrial(phantom, scan);
    ScanMarkerSet markers;
    for (size_t m = 0; m < scan.layout.size(); ++m) {
      markers.p_G_m[scan.layout[m].name] = scan.p_G_xray_m[m];
      markers.p_S_m[scan.layout[m].name] = scan.p_S_scan_m[m];
    }
    const AvatarBuildResult avatar =
        BuildAvatar(phantom.patient, stiffness, scan.scan_mesh_S, markers);
    ASSERT_TRUE(avatar.status == AvatarBuildStatus::kOk ||
                avatar.status == AvatarBuildStatus::kCorrectionFailed)
        << avatar.message;
    const AvatarModel model(phantom.patient, stiffness, avatar.avatar_markers);
    const IkTrialRun run = RunIkTrial(model, trial.trial);
    for (size_t f = 0; f < run.result.frames.size(); ++f) {
      ++frames;
      const IkFrameResult& r = run.result.frames[f];
      if (r.status != IkFrameStatus::kConverged) continue;
      ++converged;
      for (Level v = 0; v < kNumVertebrae; ++v) {
        const Eigen::Isometry3d& pred = r.X_G_B[v];
        const Eigen::Isometry3d& truth = trial.X_G_V[f][v];
        const Eigen::Vector3d d = pred.translation() - truth.translation();
        const IsbAngles a = CalcIsbRelativeAngles(pred.linear(), truth.linear());
        const double values[7] = {d.norm(),
                                  std::abs(d.x()),
                                  std::abs(d.y()),
                                  std::abs(d.z()),
                                  std::abs(a.coronal_rad),
                                  std::abs(a.sagittal_rad),
                                  std::abs(a.axial_rad)};
        for (int q = 0; q < 7; ++q) {
          stats[v][q].Add(values[q]);
          stats[kNumVertebrae][q].Add(values[q]);
        }
      }
    }
  }
  std::ostringstream t;
  t << "Phantom lateral-bending trials, " << kPatients << " patients (seeds " << kFirstSeed << ".."
    << kFirstSeed + kPatients - 1 << "), " << frames << " frames (" << converged
    << " converged), 18 skin markers with soft-tissue artefact, 1 mm noise and gaps. Mean absolute "
       "error (SD) "
       "against the truth, as Table 3 of the 2023 paper.\n\n"
    << "| vertebra | 3D, mm | AP, mm | ML, mm | IS, mm | coronal, deg | sagittal, deg | axial, deg "
       "|\n"
    << "|---|---|---|---|---|---|---|---|\n";
  char cell[64];
  for (int v = 0; v <= kNumVertebrae; ++v) {
    t << "| " << (v == kNumVertebrae ? std::string("All") : LevelName(v)) << " |";
    for (int q = 0; q < 7; ++q) {
      const double scale = q < 4 ? 1e3 : units::RadToDeg(1.0);
      std::snprintf(cell, sizeof cell, " %.2f (%.2f) |", stats[v][q].Mean() * scale,
                    stats[v][q].Sd() * scale);
      t << cell;
    }
    t << "\n";
  }
  t << "| Paper, Table 3, All | 10.7 (4.2) | 4.39 (3.13) | 8.49 (5.13) | 1.84 (1.45) | 4.57 (4.53) "
       "| 2.57 (2.77) | "
       "5.60 (4.38) |\n";
  std::printf("%s", t.str().c_str());
  std::ofstream(std::string(LIBSPINE_BINARY_DIR) + "/validation_ik_table3.md") << t.str();
  EXPECT_GT(converged, 0.95 * frames);
  EXPECT_LT(stats[kNumVertebrae][0].Mean(), kMaxMean3dError_m);
}

}  // namespace
}  // namespace spine
