#include "discovery/discover.h"

#include <cmath>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include "io/discovery_report.h"
#include "phantom/marker_trial.h"
#include "phantom/phantom_patient.h"
#include "test_support.h"

namespace spine {
namespace {

// A phantom of `seed` with `effects` hidden, with its radiograph markers.
Phantom DiscoveryPhantom(uint64_t seed, std::vector<HiddenEffect> effects) {
  PhantomOptions o;
  o.seed = seed;
  o.effects = std::move(effects);
  Phantom ph = MakePhantom(o, testing::Table1(), testing::Morphometry());
  AddRadiographMarkers(testing::Morphometry(), &ph);
  return ph;
}

ModelBuilder Builder() {
  return [](const Patient& p, const ModelOptions& mo) {
    return BuildSpineModel(p, testing::Table1(), testing::Morphometry(), mo);
  };
}

// Every derivative the discovery fits give Ipopt, with all candidates on.
TEST(Discovery, VariantModelJacobianMatchesFiniteDifferences) {
  PhantomOptions o;
  o.seed = 5;
  Phantom ph = MakePhantom(o, testing::Table1(), testing::Morphometry());
  AddRadiographMarkers(testing::Morphometry(), &ph);  // marker rows and the scapular slide too
  const SpineModel model = BuildSpineModel(ph.patient, testing::Table1(), testing::Morphometry());
  const auto library = CandidateEffects();
  std::vector<const Effect*> effects;
  for (const auto& e : library) {
    if (e->Applicable(ph.patient)) effects.push_back(e.get());
  }
  ObservationNoise noise;
  noise.amplitude_sd_rad = 0.01;  // amplitude offsets free, so their columns are checked too
  VariantModel variant(model, ph.patient, effects, noise);
  Eigen::VectorXd theta = variant.Initial();
  // 3 ln(alpha), 2 amplitude offsets (rad), then the effects.
  const double values[] = {0.3, -0.2, 0.5, 0.01, -0.015, 0.4, -0.3, 0.3, 0.1, 20.0, 0.04, -0.03};
  ASSERT_EQ(theta.size(), 12);
  for (int i = 0; i < theta.size(); ++i) theta[i] = values[i];
  for (Side side : {Side::kLeft, Side::kRight}) {
    Eigen::VectorXd r;
    Eigen::MatrixXd J;
    ASSERT_TRUE(variant.Evaluate(side, theta, &r, &J));
    for (int p = 0; p < theta.size(); ++p) {
      const double h = 1e-5 * std::max(1.0, std::abs(theta[p]));
      Eigen::VectorXd a = theta, b = theta, ra, rb;
      a[p] += h;
      b[p] -= h;
      ASSERT_TRUE(variant.Evaluate(side, a, &ra, nullptr));
      ASSERT_TRUE(variant.Evaluate(side, b, &rb, nullptr));
      const Eigen::VectorXd fd = (ra - rb) / (2 * h);
      // Central differences through warm-started solves converged to 1e-8
      // N*m: noise up to 1e-4 of the column (measured); a wrong derivative
      // is off by O(1) of it.
      EXPECT_LT((fd - J.col(p)).cwiseAbs().maxCoeff(),
                1e-3 * std::max(1.0, J.col(p).cwiseAbs().maxCoeff()))
          << variant.ParameterNames()[p];
    }
  }
}

// The apex candidate moves compliance within a segment and never changes
// its total: for every ratio rho the apex units are rho times as stiff as
// the others and each segment's series compliance sum_j 1/f_j stays n.
TEST(Discovery, ApexProfileKeepsEachSegmentsSeriesCompliance) {
  PhantomOptions o;
  o.seed = 200;
  const Phantom ph = MakePhantom(o, testing::Table1(), testing::Morphometry());
  const SpineModel model = BuildSpineModel(ph.patient, testing::Table1(), testing::Morphometry());
  const auto library = CandidateEffects();
  const Effect* apex = FindCandidate(library, "apex_concentration");
  ASSERT_NE(apex, nullptr);
  for (double rho : {0.2, 0.45, 1.0, 2.0}) {
    VariantInputs in = VariantInputs::Identity(1);
    apex->Apply(model, Eigen::VectorXd::Constant(1, std::log(rho)), 0, &in);
    int checked = 0;
    for (const auto& s : model.segments) {
      if (!s) continue;
      double compliance = 0.0, f_apex = 0.0, f_rest = 0.0;
      for (int j = s->upper_end; j < s->lower_end; ++j) {
        compliance += 1.0 / in.level_factor[j];
        (std::abs(j + 0.5 - s->apex) <= 1.5 ? f_apex : f_rest) = in.level_factor[j];
      }
      EXPECT_NEAR(compliance, s->lower_end - s->upper_end, 1e-12) << "rho " << rho;
      if (f_rest > 0.0) {
        EXPECT_NEAR(f_apex / f_rest, rho, 1e-12) << "rho " << rho;
        ++checked;
      }
    }
    EXPECT_GE(checked, 2);
  }
}

// The phantom's truth and the candidate files implement each stiffness
// effect independently. On an ideal phantom (no noise, no perturbed joints,
// no per-level jitter: the truth is the model plus the effect) the
// candidate's in-sample fit from alpha = 1 and the effect absent must reach
// the truth: chi^2 zero, the hidden size and the truth's alphas recovered.
// So the small held-out gains of these effects (docs/discovery.md,
// "Identifiability") are the data's, not a wrong candidate's or a fit
// trapped on the way (the apex profile of the previous version had a pole
// at a = n_apex / n that stopped fits at a = 0.8 on seed 200).
TEST(Discovery, StiffnessCandidatesRecoverTheirHiddenSizeOnIdealPhantoms) {
  struct Case {
    HiddenEffect effect;
    double truth_parameter;  // in the candidate's parametrisation
  };
  PhantomOptions o;
  o.seed = 200;
  o = IdealPhantomOptions(o);
  const Case cases[] = {{HiddenEffect::kPreloadStiffening, o.preload_stiffening},
                        {HiddenEffect::kApexConcentration, std::log(o.apex_flexibility)},
                        {HiddenEffect::kSagittalStiffness, std::log(o.sagittal_beta)},
                        {HiddenEffect::kNonlinearSpring, o.nonlinear_stiffening_per_rad2}};
  const auto library = CandidateEffects();
  for (const Case& c : cases) {
    const std::string name = HiddenEffectName(c.effect);
    const Effect* candidate = FindCandidate(library, name);
    ASSERT_NE(candidate, nullptr) << name;
    PhantomOptions po = o;
    po.effects = {c.effect};
    const Phantom ph = MakePhantom(po, testing::Table1(), testing::Morphometry());
    const SpineModel model = BuildSpineModel(ph.patient, testing::Table1(), testing::Morphometry());
    const VariantFit baseline = FitVariantModel(model, {&ph.patient}, {});
    const VariantFit fit = FitVariantModel(model, {&ph.patient}, {candidate});
    ASSERT_TRUE(baseline.succeeded) << name << ": " << baseline.message;
    ASSERT_TRUE(fit.succeeded) << name << ": " << fit.message;
    // The effect is there (the baseline cannot reach zero) but the
    // candidate removes all of it; 1e-6 is far below one observation's
    // chi^2 of 1 and above the fit's tolerance.
    EXPECT_GT(baseline.chi2, 0.3) << name;
    EXPECT_LT(fit.chi2, 1e-6) << name;
    const double fitted = fit.theta[fit.theta.size() - 1];
    EXPECT_NEAR(fitted, c.truth_parameter, 1e-3 * std::max(1.0, std::abs(c.truth_parameter)))
        << name;
    int k = 0;
    for (int s = 0; s < kNumSegmentKinds; ++s) {
      if (!model.segments[s]) continue;
      EXPECT_NEAR(fit.theta[k++], std::log(ph.truth.alpha[s]), 1e-3) << name << " segment " << s;
    }
  }
}

// A tilting pelvis, hidden in the truth, is named and the held-out gap
// shrinks by more than half.
TEST(Discovery, MobilePelvisIsNamedAndTheGapShrinks) {
  for (uint64_t seed : {200u, 201u}) {
    const Phantom ph = DiscoveryPhantom(seed, {HiddenEffect::kMobilePelvis});
    const DiscoveryResult r = DiscoverMissingEffects(ph.patient, Builder());
    ASSERT_EQ(r.status, DiscoveryStatus::kCompleted) << r.message;
    ASSERT_FALSE(r.named_effects.empty()) << r.message;
    EXPECT_EQ(r.named_effects.front().name, "mobile_pelvis") << r.message;
    EXPECT_LT(r.gap_after.chi2, 0.5 * r.gap_before.chi2) << r.message;
    EXPECT_LT(r.gap_after.midpoint_rms_mm, 0.5 * r.gap_before.midpoint_rms_mm) << r.message;
    // The fitted tilt share is near the truth's 0.2.
    EXPECT_NEAR(r.named_effects.front().parameters[0], 0.2, 0.05) << r.message;
    // The second round charges the second-round penalties (the null of a
    // global stiffness change is heavier once the pelvis is fitted).
    ASSERT_GE(r.rounds.size(), 2u) << r.message;
    int checked = 0;
    for (const auto& effect : CandidateEffects()) {
      for (const CandidateScore& c : r.rounds[1]) {
        if (c.name != effect->Name() || !c.fitted) continue;
        ASSERT_TRUE(effect->CalibratedSecondRoundPenalty().has_value()) << c.name;
        EXPECT_DOUBLE_EQ(c.penalty, *effect->CalibratedSecondRoundPenalty()) << c.name;
        EXPECT_GE(c.penalty, *effect->CalibratedPenalty()) << c.name;
        ++checked;
      }
    }
    EXPECT_EQ(checked, 5) << "every candidate but the named pelvis";
    // Each candidate says whether one patient's films can identify it: the
    // four stiffness profiles cannot (with the measured median gain), the
    // pelvis and the scapular slide can; result.json carries it.
    const std::set<std::string> profiles = {"preload_stiffening", "apex_concentration",
                                            "sagittal_stiffness", "nonlinear_spring"};
    const nlohmann::json doc = nlohmann::json::parse(DiscoveryResultToJson("p", r, "test"));
    ASSERT_EQ(doc["candidate_scores"][0].size(), r.rounds[0].size());
    for (size_t i = 0; i < r.rounds[0].size(); ++i) {
      const CandidateScore& c = r.rounds[0][i];
      const nlohmann::json& j = doc["candidate_scores"][0][i];
      const bool profile = profiles.count(c.name) > 0;
      EXPECT_EQ(c.not_identifiable.empty(), !profile) << c.name;
      EXPECT_EQ(j["identifiable_from_one_patient"].get<bool>(), !profile) << c.name;
      if (profile) {
        EXPECT_NE(c.not_identifiable.find("absorbs it"), std::string::npos) << c.name;
        EXPECT_EQ(j["why_not_identifiable"].get<std::string>(), c.not_identifiable);
      }
    }
  }
}

// Without a hidden effect nothing is named in at least 9 of 10 patients
// (the required rate, seeds 200-209 of the detection table; seed 201 is the
// one false name there, docs/discovery.md), and the held-out chi^2 is near
// its count. On seeds 201 and 206 the search named sagittal_stiffness and
// mobile_pelvis before the model-geometry and amplitude uncertainty joined
// its chi^2: without them those patients look far from their noise.
TEST(Discovery, NothingIsNamedWithoutAHiddenEffect) {
  int nothing_named = 0;
  for (uint64_t seed = 200; seed < 210; ++seed) {
    const Phantom ph = DiscoveryPhantom(seed, {});
    const DiscoveryResult r = DiscoverMissingEffects(ph.patient, Builder());
    ASSERT_EQ(r.status, DiscoveryStatus::kCompleted) << r.message;
    nothing_named += r.named_effects.empty();
    EXPECT_FALSE(r.unexplained_residual) << seed << ": " << r.message;
    EXPECT_LT(r.gap_before.chi2, 1.5 * r.gap_before.observations) << seed << ": " << r.message;
    if (seed != 201 && seed != 206) continue;
    DiscoveryOptions bare;
    bare.landmark_sd_m = 0.0;
    bare.amplitude_sd_rad = 0.0;
    bare.joint_offset_sd_m = 0.0;
    bare.max_effects = 0;
    const DiscoveryResult b = DiscoverMissingEffects(ph.patient, Builder(), bare);
    // Measurement noise alone cannot explain the gap: chi^2 beyond the
    // 99.9% quantile of chi^2 with n degrees of freedom (Wilson-Hilferty:
    // n (1 - 2/(9n) + 3.09 sqrt(2/(9n)))^3).
    const double n = b.gap_before.observations;
    const double q999 = n * std::pow(1.0 - 2.0 / (9.0 * n) + 3.09 * std::sqrt(2.0 / (9.0 * n)), 3);
    EXPECT_GT(b.gap_before.chi2, q999) << b.message;
  }
  EXPECT_GE(nothing_named, 9);
}

// T4's lateral markers sliding on the scapulae, hidden in the truth's
// marker trial, are named from the bending radiographs' markers, and the
// residual of those two markers falls by more than half.
TEST(Discovery, ScapularSlidingIsNamedFromTheBendingMarkers) {
  const Phantom ph = DiscoveryPhantom(200, {HiddenEffect::kScapularMarkerSliding});
  const DiscoveryResult r = DiscoverMissingEffects(ph.patient, Builder());
  ASSERT_EQ(r.status, DiscoveryStatus::kCompleted) << r.message;
  ASSERT_FALSE(r.named_effects.empty()) << r.message;
  EXPECT_EQ(r.named_effects.front().name, "scapular_marker_sliding") << r.message;
  double before = 0, after = 0;
  for (const ObservableResidual& res : r.residuals) {
    if (res.label.kind == "marker" && ScapulaBorneMarkerSide(res.label.name.substr(0, 5)) != 0) {
      before += res.before * res.before;
      after += res.after * res.after;
    }
  }
  EXPECT_GT(before, 0.0);
  EXPECT_LT(after, 0.25 * before) << "T4 lateral marker RMS " << std::sqrt(before) << " -> "
                                  << std::sqrt(after);
  // The phantom slides 15 mm at full bending along (0, -0.5, -0.866) in T4's
  // frame for the left marker: per radian of that patient's amplitude.
  const Eigen::VectorXd& p = r.named_effects.front().parameters;
  const double amplitude = ph.patient.left_bending->amplitude_rad;
  EXPECT_NEAR(p[0] * amplitude, -0.5 * 0.015, 0.004);
  EXPECT_NEAR(p[1] * amplitude, -0.866 * 0.015, 0.004);
}

// Each candidate's penalty is its own calibrated one (Effect::
// CalibratedPenalty): the scapular slide, whose gain on no-effect phantoms
// stays below 4.3, needs 6.8, not 25 per parameter. A slide of 0.7 times the
// phantom's default (10.5 mm at full bending, seed 203) hides partly in the
// soft-tissue artefact: it is named with the calibrated penalty and missed
// with the per-parameter rule (docs/discovery.md).
TEST(Discovery, EachCandidateMeetsItsOwnCalibratedPenalty) {
  PhantomOptions o;
  o.seed = 203;
  o.effects = {HiddenEffect::kScapularMarkerSliding};
  Phantom ph = MakePhantom(o, testing::Table1(), testing::Morphometry());
  const PhantomScan scan = MakePhantomScan(ph, testing::Morphometry());
  MarkerTrialOptions smaller_slide;
  smaller_slide.scapular_slide_m = 0.7 * MarkerTrialOptions().scapular_slide_m;
  AddRadiographMarkers(scan, MakeLateralBendingTrial(ph, scan, smaller_slide), &ph.patient);
  DiscoveryOptions options;
  options.max_effects = 1;
  const DiscoveryResult r = DiscoverMissingEffects(ph.patient, Builder(), options);
  ASSERT_EQ(r.status, DiscoveryStatus::kCompleted) << r.message;
  ASSERT_EQ(r.named_effects.size(), 1u) << r.message;
  EXPECT_EQ(r.named_effects.front().name, "scapular_marker_sliding") << r.message;
  ASSERT_FALSE(r.rounds.empty());
  int checked = 0;
  for (const auto& effect : CandidateEffects()) {
    for (const CandidateScore& c : r.rounds.front()) {
      if (c.name != effect->Name() || !c.fitted) continue;
      ASSERT_TRUE(effect->CalibratedPenalty().has_value()) << c.name;
      EXPECT_DOUBLE_EQ(c.penalty, *effect->CalibratedPenalty()) << c.name;
      EXPECT_NEAR(c.score, c.gain / c.dispersion - c.penalty, 1e-12) << c.name;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 6);
  double gain = 0.0;
  for (const CandidateScore& c : r.rounds.front()) {
    if (c.name == "scapular_marker_sliding") gain = c.gain;
  }
  EXPECT_GT(gain, 6.8);
  EXPECT_LT(gain, 50.0);

  DiscoveryOptions uniform = options;
  uniform.calibrated_penalties = false;
  const DiscoveryResult u = DiscoverMissingEffects(ph.patient, Builder(), uniform);
  for (const NamedEffect& e : u.named_effects)
    EXPECT_NE(e.name, "scapular_marker_sliding") << u.message;
  for (const CandidateScore& c : u.rounds.front()) {
    if (c.name == "scapular_marker_sliding") {
      EXPECT_DOUBLE_EQ(c.penalty, 50.0);
    }
  }
}

// With the true effect left out of the library, no other candidate is
// named in its place, and the unexplained residual is reported where the
// remaining held-out gap exceeds its threshold (on seeds 200-202 of the
// generator: one of three, docs/discovery.md).
TEST(Discovery, AnEffectOutsideTheLibraryIsReportedNotRenamed) {
  int reported = 0;
  for (uint64_t seed : {200u, 201u, 202u}) {
    const Phantom ph = DiscoveryPhantom(seed, {HiddenEffect::kMobilePelvis});
    DiscoveryOptions options;
    options.excluded_candidates = {"mobile_pelvis"};
    const DiscoveryResult r = DiscoverMissingEffects(ph.patient, Builder(), options);
    ASSERT_EQ(r.status, DiscoveryStatus::kCompleted) << r.message;
    EXPECT_TRUE(r.named_effects.empty()) << seed << ": " << r.message;
    const double per_observation = r.gap_after.chi2 / r.gap_after.observations;
    EXPECT_EQ(r.unexplained_residual, per_observation > options.unexplained_chi2_per_observation)
        << seed << ": " << per_observation;
    reported += r.unexplained_residual;
  }
  EXPECT_GE(reported, 1);
}

TEST(Discovery, OneSidedDataIsReported) {
  Patient p = testing::StraightSpine();
  BendingMeasurement m;
  m.amplitude_rad = 0.2;
  p.left_bending = m;
  EXPECT_EQ(DiscoverMissingEffects(p, Builder()).status, DiscoveryStatus::kNotEnoughData);
}

}  // namespace
}  // namespace spine
