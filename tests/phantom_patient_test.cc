#include "phantom/phantom_patient.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "anatomy/vertebral_frame.h"
#include "core/units.h"
#include "io/patient_json.h"
#include "io/phantom_json.h"
#include "metrics/curve_angles.h"
#include "personalisation/flexibility.h"
#include "personalisation/personalisation.h"
#include "phantom/difficulty.h"
#include "phantom/example_patient.h"
#include "test_support.h"

namespace spine {
namespace {

using units::DegToRad;
using units::RadToDeg;

SpinePose PoseOf(const Patient& p) {
  SpinePose pose;
  for (Level v = 0; v < kNumVertebrae; ++v) pose.X_G_V[v] = CalcVertebralFrame(p.vertebrae[v]);
  return pose;
}

TEST(Phantom, LandmarksReproduceTheRequestedFergusonAngles) {
  for (uint64_t seed : {1u, 2u, 3u, 4u}) {
    PhantomOptions o;
    o.seed = seed;
    const Phantom ph = MakePhantom(o, testing::Table1(), testing::Morphometry());
    // Measured back from the landmarks as written to the file (mm, rounded).
    const std::string dir = testing::MakeTempDir("phantom");
    std::ofstream(dir + "/patient.json") << PatientToJson(ph.truth.exact_patient);
    const Patient reread = ReadPatient(dir);
    std::filesystem::remove_all(dir);
    const SpinePose pose = PoseOf(reread);
    ASSERT_EQ(ph.truth.requested_standing_ferguson_rad.size(), ph.truth.spec.curves.size());
    for (size_t k = 0; k < ph.truth.spec.curves.size(); ++k) {
      const CurveSegment& s = ph.truth.spec.curves[k].segment;
      EXPECT_NEAR(RadToDeg(CalcFergusonAngle(pose, s)),
                  RadToDeg(ph.truth.requested_standing_ferguson_rad[k]), 1.0)
          << "seed " << seed << " " << SegmentName(s.kind);
    }
  }
}

// A single curve on a straight spine, uniform curvature, no rotation or
// sagittal profile: Cobb equals the requested magnitude within 1 degree.
TEST(Phantom, ParametricCurveHasTheRequestedCobbAngle) {
  for (double cobb_deg : {20.0, 45.0, 70.0}) {
    ParametricSpineSpec spec;
    spec.curves = {{{SegmentKind::kRightThoracic, 4, 7, 10}, DegToRad(cobb_deg), 0.0, 1.0}};
    const Patient p = GenerateParametricSpine(spec, testing::Morphometry());
    const double cobb = CalcCobbAngle(PoseOf(p), *p.segments[1]);
    EXPECT_NEAR(RadToDeg(cobb), cobb_deg, 1.0) << cobb_deg;
  }
  // And the Ferguson-targeting generator hits its target within 1 degree.
  ParametricSpineSpec spec;
  spec.kyphosis_rad = DegToRad(30);
  spec.lordosis_rad = DegToRad(45);
  spec.curves = {{{SegmentKind::kRightThoracic, 4, 7, 10}, DegToRad(50), DegToRad(12), 3.0},
                 {{SegmentKind::kLeftLumbar, 10, 13, 15}, DegToRad(40), DegToRad(8), 3.0}};
  const Patient p =
      GenerateSpineWithFerguson(&spec, {DegToRad(38), DegToRad(27)}, testing::Morphometry());
  EXPECT_NEAR(RadToDeg(CalcFergusonAngle(PoseOf(p), *p.segments[1])), 38.0, 1.0);
  EXPECT_NEAR(RadToDeg(CalcFergusonAngle(PoseOf(p), *p.segments[2])), 27.0, 1.0);
}

TEST(Phantom, SameSeedSameBytesDifferentSeedsDiffer) {
  PhantomOptions o;
  o.seed = 77;
  o.effects = {HiddenEffect::kApexConcentration};
  const Phantom a = MakePhantom(o, testing::Table1(), testing::Morphometry());
  const Phantom b = MakePhantom(o, testing::Table1(), testing::Morphometry());
  EXPECT_EQ(PatientToJson(a.patient), PatientToJson(b.patient));
  EXPECT_EQ(PhantomTruthToJson(a.truth, "t"), PhantomTruthToJson(b.truth, "t"));
  o.seed = 78;
  const Phantom c = MakePhantom(o, testing::Table1(), testing::Morphometry());
  EXPECT_NE(PatientToJson(a.patient), PatientToJson(c.patient));
}

// The caller's truth structure (PhantomOptions::extra_level_factor,
// extra_sagittal_factor) acts as the built-in effects do: the preload's
// profile 1 + s (j + 1) / 17 given per joint, and beta = 3 given as a
// sagittal factor on every joint, bend the truth exactly as the hidden
// effects do; a sagittal factor on the thoracic joints only bends it
// otherwise; a factor outside [0.05, 20] is refused.
TEST(Phantom, TheCallersPerJointFactorsActAsTheBuiltInEffects) {
  PhantomOptions builtin;
  builtin.seed = 91;
  builtin.effects = {HiddenEffect::kPreloadStiffening, HiddenEffect::kSagittalStiffness};
  PhantomOptions given;
  given.seed = 91;
  std::array<double, kNumJoints> preload{}, beta{};
  for (int j = 0; j < kNumJoints; ++j) {
    preload[j] = 1.0 + builtin.preload_stiffening * (j + 1.0) / kNumVertebrae;
    beta[j] = builtin.sagittal_beta;
  }
  given.extra_level_factor = preload;
  given.extra_sagittal_factor = beta;
  const Phantom a = MakePhantom(builtin, testing::Table1(), testing::Morphometry());
  const Phantom b = MakePhantom(given, testing::Table1(), testing::Morphometry());
  // The largest distance between two truths' bent vertebrae, m.
  const auto largest_apart = [](const Phantom& x, const Phantom& y) {
    double largest = 0.0;
    for (int s = 0; s < 2; ++s) {
      for (Level v = 0; v < kNumVertebrae; ++v) {
        largest = std::max(largest, (x.truth.bent_X_G_V[s][v].translation() -
                                     y.truth.bent_X_G_V[s][v].translation())
                                        .norm());
      }
    }
    return largest;
  };
  EXPECT_LT(largest_apart(a, b), 1e-9);

  // beta on T1-T2 .. T12-L1 only (a regional sagittal stiffness; joint j
  // lies between vertebrae j and j + 1).
  PhantomOptions regional;
  regional.seed = 91;
  regional.extra_level_factor = preload;
  std::array<double, kNumJoints> thoracic{};
  for (int j = 0; j < kNumJoints; ++j) thoracic[j] = j < 12 ? builtin.sagittal_beta : 1.0;
  regional.extra_sagittal_factor = thoracic;
  const Phantom c = MakePhantom(regional, testing::Table1(), testing::Morphometry());
  EXPECT_GT(largest_apart(a, c), 1e-4);
  EXPECT_DOUBLE_EQ(c.truth.sagittal_factor[0], builtin.sagittal_beta);
  EXPECT_DOUBLE_EQ(c.truth.sagittal_factor[kNumJoints - 1], 1.0);

  PhantomOptions bad = given;
  (*bad.extra_sagittal_factor)[3] = 30.0;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("within [0.05, 20]"), std::string::npos) << why;
}

// The caller's fixed extra amplitude (PhantomOptions::extra_amplitude_rad)
// bends the truth as the built-in pelvic tilt does when it equals that
// tilt's extra A k / (1 - k) for the same film amplitudes A; out of
// [0, 0.3] rad it is refused.
TEST(Phantom, TheCallersExtraAmplitudeActsAsTheBuiltInTilt) {
  PhantomOptions builtin;
  builtin.seed = 92;
  builtin.amplitude_rad = std::array<double, 2>{0.35, 0.30};
  builtin.effects = {HiddenEffect::kMobilePelvis};
  PhantomOptions given;
  given.seed = 92;
  given.amplitude_rad = builtin.amplitude_rad;
  const double k = builtin.pelvic_tilt_per_amplitude;
  for (int s = 0; s < 2; ++s)
    given.extra_amplitude_rad[s] = (*builtin.amplitude_rad)[s] * k / (1 - k);
  const Phantom a = MakePhantom(builtin, testing::Table1(), testing::Morphometry());
  const Phantom b = MakePhantom(given, testing::Table1(), testing::Morphometry());
  double largest = 0.0;  // m
  for (int s = 0; s < 2; ++s) {
    for (Level v = 0; v < kNumVertebrae; ++v) {
      largest = std::max(
          largest,
          (a.truth.bent_X_G_V[s][v].translation() - b.truth.bent_X_G_V[s][v].translation()).norm());
    }
  }
  EXPECT_LT(largest, 1e-9);
  // And it is a real change: without it the truths differ by millimetres.
  PhantomOptions plain = given;
  plain.extra_amplitude_rad = {};
  const Phantom c = MakePhantom(plain, testing::Table1(), testing::Morphometry());
  EXPECT_GT(
      (a.truth.bent_X_G_V[0][0].translation() - c.truth.bent_X_G_V[0][0].translation()).norm(),
      1e-3);
  PhantomOptions bad = given;
  bad.extra_amplitude_rad[1] = -0.1;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("extra_amplitude_rad"), std::string::npos) << why;
}

TEST(Phantom, MeasurementsCarryNoiseAndTheTruthIsRicher) {
  PhantomOptions o;
  o.seed = 9;
  const Phantom ph = MakePhantom(o, testing::Table1(), testing::Morphometry());
  // Noisy landmarks differ from the exact ones by about 0.5 mm.
  const double d = (ph.patient.vertebrae[5].superior_endplate_centre -
                    ph.truth.exact_patient.vertebrae[5].superior_endplate_centre)
                       .norm();
  EXPECT_GT(d, 1e-5);
  EXPECT_LT(d, 5e-3);
  // Ferguson measurements differ from the truth by the 1.8 degree noise.
  double sum2 = 0;
  int n = 0;
  for (int s = 0; s < 2; ++s) {
    const auto& m = s == 0 ? ph.patient.left_bending : ph.patient.right_bending;
    for (int k = 0; k < kNumSegmentKinds; ++k) {
      sum2 += std::pow(RadToDeg(*m->ferguson_rad[k] - *ph.truth.ferguson_rad[s][k]), 2);
      ++n;
    }
  }
  EXPECT_GT(std::sqrt(sum2 / n), 0.1);
  EXPECT_LT(std::sqrt(sum2 / n), 6.0);
  // Perturbed joints and per-level factors are not nominal.
  double offset = 0, jitter = 0;
  for (int j = 0; j < kNumJoints; ++j) {
    offset += ph.truth.joint_offset_G_m[j].norm();
    jitter += std::abs(std::log(ph.truth.level_factor[j]));
  }
  EXPECT_GT(offset / kNumJoints, 1e-3);
  EXPECT_GT(jitter / kNumJoints, 0.02);
}

// 200 patients: standing Ferguson angles and bending amplitudes follow
// Table 2 of Petit 2004 within sampling error (two-sample bound: the paper's
// n = 10 and this cohort's n = 200), and so do the bending Ferguson angles
// that the truth's drawn factors produce, except the left-lumbar angle in
// left bending, which the truth model family cannot reach (docs/phantom.md):
// it is bounded separately. Every true factor lies inside its documented
// range, none at a fitting bound, and T1's motion (recomputed here from the
// poses) stays within kMaxT1MotionRatio of the amplitude's.
TEST(Phantom, CohortOf200FollowsTable2WithPlausibleTruth) {
  using Stat = testing::RunningStat;
  Stat standing[3], bending[2][3], amplitude[2], t1_ratio;
  double min_alpha = 1e9, max_alpha = 0.0, max_t1_ratio = 0.0;
  int flexible[3] = {}, rigid[3] = {};
  for (int i = 0; i < 200; ++i) {
    PhantomOptions o;
    o.seed = 3000 + i;
    const Phantom ph = MakePhantom(o, testing::Table1(), testing::Morphometry());
    const SpinePose pose = PoseOf(ph.truth.exact_patient);
    for (int k = 0; k < 3; ++k) {
      standing[k].Add(RadToDeg(CalcFergusonAngle(PoseOf(ph.patient), *ph.patient.segments[k])));
      min_alpha = std::min(min_alpha, ph.truth.alpha[k]);
      max_alpha = std::max(max_alpha, ph.truth.alpha[k]);
      flexible[k] += ph.truth.alpha[k] < kFlexibleBelow;
      rigid[k] += ph.truth.alpha[k] > kRigidAbove;
    }
    const Eigen::Vector2d n = CalcIliacNormalFrontal(ph.truth.exact_patient.pelvis);
    for (int s = 0; s < 2; ++s) {
      const auto& m = s == 0 ? ph.patient.left_bending : ph.patient.right_bending;
      amplitude[s].Add(RadToDeg(m->amplitude_rad));
      for (int k = 0; k < 3; ++k) bending[s][k].Add(RadToDeg(*m->ferguson_rad[k]));
      // T1's tilt against the iliac normal, and the T1-L5 line's, from the
      // truth's standing and bent vertebra frames.
      const double toward = s == 0 ? 1.0 : -1.0;
      auto tilt = [&](const Eigen::Vector3d& v) {
        return std::atan2(v.y() * n.y() - v.z() * n.x(), v.y() * n.x() + v.z() * n.y());
      };
      const auto& bent = ph.truth.bent_X_G_V[s];
      const double t1 = tilt(bent[0].linear().col(2)) - tilt(pose.X_G_V[0].linear().col(2));
      const double chord =
          tilt(bent[0].translation() - bent[kNumVertebrae - 1].translation()) -
          tilt(pose.X_G_V[0].translation() - pose.X_G_V[kNumVertebrae - 1].translation());
      const double ratio = t1 / chord;
      EXPECT_GT(toward * chord, 0.0) << "seed " << o.seed;
      EXPECT_NEAR(ratio, ph.truth.t1_motion_ratio[s], 1e-9) << "seed " << o.seed;
      t1_ratio.Add(ratio);
      max_t1_ratio = std::max(max_t1_ratio, ratio);
    }
  }
  std::printf(
      "alpha %.3f..%.3f; T1 motion ratio %.2f (%.2f), max %.2f; flexible %d %d %d, "
      "rigid %d %d %d of 200\n",
      min_alpha, max_alpha, t1_ratio.Mean(), t1_ratio.Sd(), max_t1_ratio, flexible[0], flexible[1],
      flexible[2], rigid[0], rigid[1], rigid[2]);
  EXPECT_GE(min_alpha, kMinTrueAlpha);
  EXPECT_LE(max_alpha, kMaxTrueAlpha);
  EXPECT_GT(min_alpha, PersonalisationOptions().min_factor);
  EXPECT_LT(max_alpha, PersonalisationOptions().max_factor);
  EXPECT_LE(max_t1_ratio, kMaxT1MotionRatio);
  // The paper's classes (Petit 2004, Table 3): LT flexible in 7 of 10, RT
  // flexible in 6, LL rigid in 7: each share within 0.3 of the paper's.
  EXPECT_NEAR(flexible[0] / 200.0, 0.7, 0.3);
  EXPECT_NEAR(flexible[1] / 200.0, 0.6, 0.3);
  EXPECT_NEAR(rigid[2] / 200.0, 0.7, 0.3);
  auto expect_like_paper = [](const Stat& st, double mean, double sd, const char* what) {
    const double se = std::sqrt(sd * sd / 10.0 + st.Sd() * st.Sd() / st.count());
    EXPECT_NEAR(st.Mean(), mean, 2.0 * se) << what << ": " << st.Mean() << " (" << st.Sd() << ")";
    // SDs: within a factor 1.6 (the paper's n = 10 gives a wide interval).
    EXPECT_GT(st.Sd(), sd / 1.6) << what;
    EXPECT_LT(st.Sd(), sd * 1.6) << what;
  };
  expect_like_paper(standing[0], 21, 12, "standing LT");
  expect_like_paper(standing[1], 43, 9, "standing RT");
  expect_like_paper(standing[2], 29, 8, "standing LL");
  expect_like_paper(amplitude[0], 18, 7, "amplitude left");
  expect_like_paper(amplitude[1], 16, 6, "amplitude right");
  expect_like_paper(bending[0][0], 16, 9, "left bending LT");
  expect_like_paper(bending[0][1], 48, 6 * 1.3, "left bending RT");
  expect_like_paper(bending[1][0], 26, 11, "right bending LT");
  expect_like_paper(bending[1][1], 34, 8, "right bending RT");
  expect_like_paper(bending[1][2], 32, 10, "right bending LL");
  // The known gap: left-lumbar left bending stays above the paper's 16.
  EXPECT_GT(bending[0][2].Mean(), 16.0);
  EXPECT_LT(bending[0][2].Mean(), 26.0);
}

}  // namespace
}  // namespace spine

namespace spine {
namespace {

// The two difficulty settings: standard is the generators' defaults;
// clinical raises every error it names (docs/phantom.md, "Difficulty") and
// stays valid; the seed and the hidden effects are the caller's.
TEST(PhantomDifficulty, StandardIsTheDefaultsClinicalRaisesTheErrorsItNames) {
  PhantomOptions patient;
  patient.seed = 77;
  patient.effects = {HiddenEffect::kMobilePelvis};
  const PhantomSettings standard = MakePhantomSettings(PhantomDifficulty::kStandard, patient);
  const PhantomSettings clinical = MakePhantomSettings(PhantomDifficulty::kClinical, patient);
  EXPECT_EQ(standard.patient.landmark_noise_sd_m, PhantomOptions().landmark_noise_sd_m);
  EXPECT_EQ(standard.trial.sta_sd_m, MarkerTrialOptions().sta_sd_m);
  EXPECT_EQ(standard.protocol.scan_noise_sd_m, MarkerProtocolOptions().scan_noise_sd_m);
  for (const PhantomSettings* s : {&standard, &clinical}) {
    EXPECT_EQ(s->patient.seed, 77u);
    EXPECT_EQ(s->patient.effects.size(), 1u);
    std::string error;
    EXPECT_TRUE(s->patient.IsValid(&error)) << error;
    EXPECT_TRUE(s->protocol.IsValid(&error)) << error;
    EXPECT_TRUE(s->trial.IsValid(&error)) << error;
  }
  EXPECT_GT(clinical.trial.sta_sd_m, standard.trial.sta_sd_m);
  EXPECT_GT(clinical.patient.landmark_noise_sd_m, standard.patient.landmark_noise_sd_m);
  EXPECT_GT(clinical.patient.reconstruction_position_sd_m,
            standard.patient.reconstruction_position_sd_m);
  EXPECT_GT(clinical.patient.reconstruction_angle_sd_rad,
            standard.patient.reconstruction_angle_sd_rad);
  EXPECT_GT(clinical.patient.radiograph_noise_sd_m, standard.patient.radiograph_noise_sd_m);
  EXPECT_GT(clinical.protocol.xray_noise_sd_m, standard.protocol.xray_noise_sd_m);
  EXPECT_GT(clinical.protocol.scan_noise_sd_m, standard.protocol.scan_noise_sd_m);
  EXPECT_GT(clinical.protocol.lean_sd_rad, standard.protocol.lean_sd_rad);
  EXPECT_EQ(ParsePhantomDifficulty("clinical"), PhantomDifficulty::kClinical);
  EXPECT_EQ(PhantomDifficultyName(PhantomDifficulty::kStandard), "standard");
  EXPECT_FALSE(ParsePhantomDifficulty("hard"));
}

}  // namespace
}  // namespace spine
