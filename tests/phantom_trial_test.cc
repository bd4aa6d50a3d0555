// Marker trials of the phantom (phantom/marker_trial.h) and the files of
// its scan (io/phantom_scan_json.h).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/csv.h"
#include "io/phantom_json.h"
#include "io/phantom_scan_json.h"
#include "io/trc.h"
#include "mesh/mesh_io.h"
#include "phantom/marker_trial.h"
#include "test_support.h"

namespace spine {
namespace {

Phantom MakeTestPhantom(bool sliding) {
  PhantomOptions o;
  o.seed = 11;
  if (sliding) o.effects.push_back(HiddenEffect::kScapularMarkerSliding);
  return MakePhantom(o, testing::Table1(), testing::Morphometry());
}

const Phantom& TestPhantom() {
  static const Phantom phantom = MakeTestPhantom(false);
  return phantom;
}

const PhantomScan& TestScan() {
  static const PhantomScan scan = MakePhantomScan(TestPhantom(), testing::Morphometry());
  return scan;
}

std::string ReadBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

const char* const kFiles[] = {"scan/back_surface_S.ply",         "scan/markers.json",
                              "trials/lateral_bending.trc",      "truth/skin_G.ply",
                              "truth/scan_truth.json",           "truth/lateral_bending_poses.csv",
                              "truth/lateral_bending_truth.json"};

TEST(PhantomTrial, TrcReadsBackWithMissingSamplesAndBoundedMotion) {
  const PhantomMarkerTrial trial = MakeLateralBendingTrial(TestPhantom(), TestScan());
  const std::string dir = testing::MakeTempDir("phantom_trial");
  WritePhantom(TestPhantom(), dir + "/p", "test");
  WritePhantomScan(TestScan(), trial, TestPhantom().patient.id, dir + "/p", "test");
  for (const char* f : kFiles) EXPECT_TRUE(std::filesystem::exists(dir + "/p/" + f)) << f;
  EXPECT_TRUE(std::filesystem::exists(dir + "/p/patient.json"));

  const MarkerTrial read = ReadTrc(dir + "/p/trials/lateral_bending.trc");
  EXPECT_EQ(read.num_markers(), 18);
  EXPECT_EQ(read.num_frames(), 401);  // 4 s at 100 Hz, both ends
  EXPECT_DOUBLE_EQ(read.data_rate_Hz, 100.0);
  EXPECT_EQ(read.file_units, "mm");
  EXPECT_NEAR(read.times_s.back(), 4.0, 1e-9);
  ASSERT_TRUE(read.FindMarker("T4_LL").has_value());

  int missing = 0;
  for (int f = 0; f < read.num_frames(); ++f) {
    for (int i = 0; i < read.num_markers(); ++i) {
      const Eigen::Vector3d& p = read.p_m[f][i];
      if (!p.allFinite()) {
        ++missing;
        continue;
      }
      // Written with 9 significant digits in mm.
      EXPECT_LT((p - trial.trial.p_m[f][i]).norm(), 1e-6);
      // Bounded: within 0.2 m of its X-ray position, and a step of at most
      // 10 mm per frame (1 mm noise, bending speed a few cm/s).
      EXPECT_LT((p - TestScan().p_G_exact_m[i]).norm(), 0.2);
      if (f > 0 && read.p_m[f - 1][i].allFinite()) {
        EXPECT_LT((p - read.p_m[f - 1][i]).norm(), 0.01);
      }
    }
  }
  EXPECT_EQ(missing, trial.missing_samples);
  EXPECT_GE(missing, trial.gap_frames + 20);  // gap + about 1% of 7218 samples
  EXPECT_LT(missing, trial.gap_frames + 150);
  for (int f = trial.gap_first_frame; f < trial.gap_first_frame + trial.gap_frames; ++f) {
    EXPECT_FALSE(read.p_m[f][trial.gap_marker].allFinite());
  }
  // Markers really move with the bending: T1 travels several cm laterally.
  const int t1 = *read.FindMarker("T1_mid");
  double y_min = 1e9, y_max = -1e9;
  for (const auto& frame : trial.p_skin_m) {
    y_min = std::min(y_min, frame[t1].y());
    y_max = std::max(y_max, frame[t1].y());
  }
  EXPECT_GT(y_max - y_min, 0.05);
  EXPECT_LT(trial.max_artefact_m, 0.015);  // a few mm without the sliding effect

  const CsvTable poses = ReadCsv(dir + "/p/truth/lateral_bending_poses.csv");
  EXPECT_EQ(poses.rows.size(), 401u * 17u);
  EXPECT_EQ(poses.header.size(), 9u);
  // The scan mesh reads back in mm.
  const TriangleMesh scan_mesh = ReadMesh(dir + "/p/scan/back_surface_S.ply", 1e-3);
  EXPECT_EQ(scan_mesh.NumFaces(), TestScan().scan_mesh_S.NumFaces());
  std::filesystem::remove_all(dir);
}

TEST(PhantomTrial, TrialFollowsTruthPosesAtTheExtremes) {
  const PhantomMarkerTrial trial = MakeLateralBendingTrial(TestPhantom(), TestScan());
  // Frame 100 (1 s) is the full left bending, 300 the full right one, 0 neutral.
  for (Level v = 0; v < kNumVertebrae; ++v) {
    EXPECT_LT((trial.X_G_V[100][v].matrix() - TestPhantom().truth.bent_X_G_V[0][v].matrix()).norm(),
              1e-9);
    EXPECT_LT((trial.X_G_V[300][v].matrix() - TestPhantom().truth.bent_X_G_V[1][v].matrix()).norm(),
              1e-9);
    EXPECT_LT((trial.X_G_V[0][v].matrix() - TestScan().skin.X_G_V[v].matrix()).norm(), 1e-9);
  }
  for (int i = 0; i < 18; ++i)
    EXPECT_LT((trial.p_skin_m[0][i] - TestScan().p_G_exact_m[i]).norm(), 1e-12);
}

// Three cycles in 6 s: full left bending at 0.5, 2.5 and 4.5 s, full right
// at 1.5, 3.5 and 5.5 s, neutral between.
TEST(PhantomTrial, SeveralCyclesRepeatTheExtremes) {
  MarkerTrialOptions o;
  o.duration_s = 6.0;
  o.cycles = 3;
  const PhantomMarkerTrial trial = MakeLateralBendingTrial(TestPhantom(), TestScan(), o);
  ASSERT_EQ(trial.bending_fraction.size(), 601u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(trial.bending_fraction[50 + 200 * k], 1.0, 1e-12);
    EXPECT_NEAR(trial.bending_fraction[150 + 200 * k], -1.0, 1e-12);
    EXPECT_NEAR(trial.bending_fraction[200 * k], 0.0, 1e-12);
    for (Level v = 0; v < kNumVertebrae; ++v) {
      EXPECT_LT(
          (trial.X_G_V[50 + 200 * k][v].matrix() - TestPhantom().truth.bent_X_G_V[0][v].matrix())
              .norm(),
          1e-9);
    }
  }
  o.cycles = 0;
  EXPECT_THROW(MakeLateralBendingTrial(TestPhantom(), TestScan(), o), std::invalid_argument);
}

TEST(PhantomTrial, ScapularSlidingMovesOnlyTheT4LateralMarkers) {
  const Phantom sliding = MakeTestPhantom(true);
  const PhantomScan scan = MakePhantomScan(sliding, testing::Morphometry());
  const PhantomMarkerTrial with = MakeLateralBendingTrial(sliding, scan);
  MarkerTrialOptions quiet;
  quiet.scapular_slide_m = 0.0;
  const PhantomMarkerTrial without = MakeLateralBendingTrial(sliding, scan, quiet);
  EXPECT_TRUE(with.scapular_sliding);
  for (int i = 0; i < 18; ++i) {
    const double d = (with.trial.p_m[100][i] - without.trial.p_m[100][i]).norm();
    if (!std::isfinite(d)) continue;
    if (scan.layout[i].on_scapula) {
      EXPECT_NEAR(d, 0.015, 1e-3) << scan.layout[i].name;
    } else {
      EXPECT_LT(d, 1e-12) << scan.layout[i].name;
    }
  }
}

TEST(PhantomTrial, SameSeedSameBytesDifferentSeedsDiffer) {
  const std::string dir = testing::MakeTempDir("phantom_trial_bytes");
  const PhantomMarkerTrial a = MakeLateralBendingTrial(TestPhantom(), TestScan());
  const PhantomMarkerTrial b = MakeLateralBendingTrial(TestPhantom(), TestScan());
  const PhantomScan scan_b = MakePhantomScan(TestPhantom(), testing::Morphometry());
  WritePhantomScan(TestScan(), a, "x", dir + "/a", "test");
  WritePhantomScan(scan_b, b, "x", dir + "/b", "test");
  for (const char* f : kFiles) {
    EXPECT_EQ(ReadBytes(dir + "/a/" + f), ReadBytes(dir + "/b/" + f)) << f;
  }
  MarkerProtocolOptions po;
  po.seed_salt = 99;
  MarkerTrialOptions to;
  to.seed_salt = 98;
  const PhantomScan scan_c = MakePhantomScan(TestPhantom(), testing::Morphometry(), po);
  WritePhantomScan(scan_c, MakeLateralBendingTrial(TestPhantom(), scan_c, to), "x", dir + "/c",
                   "test");
  for (const char* f :
       {"scan/back_surface_S.ply", "scan/markers.json", "trials/lateral_bending.trc"}) {
    EXPECT_NE(ReadBytes(dir + "/a/" + f), ReadBytes(dir + "/c/" + f)) << f;
  }
  std::filesystem::remove_all(dir);
}

TEST(PhantomTrial, InvalidOptionsAreRefused) {
  MarkerTrialOptions o;
  o.rate_Hz = 0.0;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_THROW(MakeLateralBendingTrial(TestPhantom(), TestScan(), o), std::invalid_argument);
}

}  // namespace
}  // namespace spine
