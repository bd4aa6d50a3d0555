// Phantom validation of the avatar and the marker IK (ctest -L validation):
// lateral-bending marker trials (soft-tissue artefact, noise, missing
// markers) of phantom patients, solved by spine-avatar's pipeline and the
// regularised marker IK, scored per vertebra against the hidden truth in the
// layout of Table 3 of the 2023 paper, beside its values, on both phantom
// settings (standard and clinical, phantom/difficulty.h). Fails when the
// mean 3D vertebral error exceeds 1 cm.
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
#include "phantom/difficulty.h"
#include "phantom/marker_protocol.h"
#include "phantom/marker_trial.h"
#include "phantom/phantom_patient.h"
#include "test_support.h"

namespace spine {
namespace {

using Stat = testing::RunningStat;

constexpr int kPatients = 3;
constexpr uint64_t kFirstSeed = 5100;
// The required bound on the mean 3D vertebral error.
constexpr double kMaxMean3dError_m = 0.01;

struct Table3Run {
  std::string table;
  int frames = 0, converged = 0;
  double mean_3d_m = 0.0;
};

Table3Run RunTable3(PhantomDifficulty difficulty) {
  const AvatarStiffnessTable stiffness = LoadAvatarStiffnessTable(DefaultAvatarStiffnessPath());
  // [vertebra][quantity]: 3D, AP, ML, IS (m); coronal, sagittal, axial (rad).
  std::array<std::array<Stat, 7>, kNumVertebrae + 1> stats;
  int frames = 0, converged = 0;
  Stat avatar_before, avatar_after;  // per patient, m
  for (int i = 0; i < kPatients; ++i) {
    PhantomOptions o;
    o.seed = kFirstSeed + i;
    const PhantomSettings settings = MakePhantomSettings(difficulty, o);
    const Phantom phantom =
        MakePhantom(settings.patient, testing::Table1(), testing::Morphometry());
    const PhantomScan scan = MakePhantomScan(phantom, testing::Morphometry(), settings.protocol);
    const PhantomMarkerTrial trial = MakeLateralBendingTrial(phantom, scan, settings.trial);
    ScanMarkerSet markers;
    for (size_t m = 0; m < scan.layout.size(); ++m) {
      markers.p_G_m[scan.layout[m].name] = scan.p_G_xray_m[m];
      markers.p_S_m[scan.layout[m].name] = scan.p_S_scan_m[m];
    }
    const AvatarBuildResult avatar =
        BuildAvatar(phantom.patient, stiffness, scan.scan_mesh_S, markers);
    EXPECT_TRUE(avatar.status == AvatarBuildStatus::kOk ||
                avatar.status == AvatarBuildStatus::kCorrectionFailed)
        << avatar.message;
    avatar_before.Add(avatar.mean_before_m);
    avatar_after.Add(avatar.mean_after_m);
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
  char cell[160];
  t << "Phantom lateral-bending trials, " << PhantomDifficultyName(difficulty) << " setting, "
    << kPatients << " patients (seeds " << kFirstSeed << ".." << kFirstSeed + kPatients - 1 << "), "
    << frames << " frames (" << converged
    << " converged), 18 skin markers. Mean absolute error (SD) against the truth, as Table 3 of "
       "the 2023 paper.\n\n";
  std::snprintf(cell, sizeof cell,
                "Avatar marker error (mean over patients of the mean over markers): before "
                "correction %.2f mm, after %.2f mm (paper: 9.86 and 4.47 mm).\n\n",
                avatar_before.Mean() * 1e3, avatar_after.Mean() * 1e3);
  t << cell
    << "| vertebra | 3D, mm | AP, mm | ML, mm | IS, mm | coronal, deg | sagittal, deg | axial, deg "
       "|\n"
    << "|---|---|---|---|---|---|---|---|\n";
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
  return {t.str(), frames, converged, stats[kNumVertebrae][0].Mean()};
}

TEST(Validation, MarkerIkOnPhantomTrialsReproducesTable3Of2023) {
  for (PhantomDifficulty difficulty :
       {PhantomDifficulty::kStandard, PhantomDifficulty::kClinical}) {
    const Table3Run run = RunTable3(difficulty);
    std::printf("%s\n", run.table.c_str());
    const std::string suffix =
        difficulty == PhantomDifficulty::kStandard ? "" : "_" + PhantomDifficultyName(difficulty);
    std::ofstream(std::string(LIBSPINE_BINARY_DIR) + "/validation_ik_table3" + suffix + ".md")
        << run.table;
    EXPECT_GT(run.converged, 0.95 * run.frames) << PhantomDifficultyName(difficulty);
    EXPECT_LT(run.mean_3d_m, kMaxMean3dError_m) << PhantomDifficultyName(difficulty);
  }
}

}  // namespace
}  // namespace spine
