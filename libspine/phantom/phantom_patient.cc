#include "phantom/phantom_patient.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "anatomy/vertebral_frame.h"
#include "core/random.h"
#include "core/rotation.h"
#include "core/units.h"
#include "metrics/curve_angles.h"
#include "phantom/example_patient.h"
#include "simulation/lateral_bending.h"

namespace spine {
namespace {

using units::DegToRad;

struct Distribution {
  double mean_deg, sd_deg, min_deg, max_deg;
};
// Table 2 of Petit 2004 (ten patients, RT and RT-LL): standing radiographs
// and bending amplitudes, mean (SD), degrees. Truncation keeps curves
// identifiable.
constexpr Distribution kStanding[3] = {{21, 12, 6, 55}, {43, 9, 20, 70}, {29, 8, 8, 55}};
constexpr Distribution kAmplitude[2] = {{18, 7, 4, 40}, {16, 6, 4, 40}};

double Sample(const Distribution& d, double z) {
  return DegToRad(std::clamp(d.mean_deg + d.sd_deg * z, d.min_deg, d.max_deg));
}

// The truth's segment factors: ln alpha ~ N(ln median, log_sd) per segment
// (LT, RT, LL), redrawn until within [kMinTrueAlpha, kMaxTrueAlpha]. The
// medians follow Petit 2004's classes (LT flexible in 7 of 10 patients, RT
// flexible in 6, LL rigid in 7) and put the cohort's bending Ferguson angles
// on Table 2 (docs/phantom.md, "The truth").
constexpr double kTrueAlphaMedian[kNumSegmentKinds] = {0.4, 0.5, 3.5};
constexpr double kTrueAlphaLogSd[kNumSegmentKinds] = {0.6, 0.7, 0.5};
// Draws of the factors before MakePhantom gives up on a seed (about one draw
// in five is redrawn for T1's motion, docs/phantom.md).
constexpr int kMaxTruthDraws = 50;
// The least a drawn bending amplitude moves beyond the standing tilt toward
// its side, rad (Table 2's smallest amplitude, 4 deg).
constexpr double kMinAmplitudeChange = DegToRad(4.0);

// Redrawn until inside the range (at least 3 draws in 4 are: for LL, whose
// median is nearest a bound, P(alpha <= 5) = 0.76); after kMaxTruthDraws
// the range's nearer end.
double DrawTrueAlpha(int k, SeededRandom* rng) {
  double alpha = kTrueAlphaMedian[k];
  for (int draw = 0; draw < kMaxTruthDraws; ++draw) {
    alpha = kTrueAlphaMedian[k] * std::exp(kTrueAlphaLogSd[k] * rng->Normal());
    if (alpha >= kMinTrueAlpha && alpha <= kMaxTrueAlpha) return alpha;
  }
  return std::clamp(alpha, kMinTrueAlpha, kMaxTrueAlpha);
}

// The units at apex +-1 of every segment `apex_ratio` times as stiff as the
// segment's other units, with the segment's series compliance sum_j 1/f_j
// kept at its n units: f = (n_apex + n_rest ratio) / n at the apex and
// (n_apex / ratio + n_rest) / n elsewhere. A segment made only of apex units
// is left as it is (nothing to concentrate away from).
std::array<double, kNumJoints> ApexConcentration(const CurveSegments& segments, double apex_ratio) {
  std::array<double, kNumJoints> f;
  f.fill(1.0);
  for (const auto& s : segments) {
    if (!s) continue;
    const int n = s->NumUnits(), n_apex = s->NumApexUnits();
    const int n_rest = n - n_apex;
    if (n_apex == 0 || n_rest == 0) continue;
    const double compliance = n_apex / apex_ratio + n_rest;  // relative to one rest unit
    for (int j = s->upper_end; j < s->lower_end; ++j) {
      const bool apex = s->IsApexUnit(j);
      f[j] = compliance / n * (apex ? apex_ratio : 1.0);
    }
  }
  return f;
}

bool Has(const std::vector<HiddenEffect>& effects, HiddenEffect e) {
  return std::find(effects.begin(), effects.end(), e) != effects.end();
}

}  // namespace

std::string HiddenEffectName(HiddenEffect effect) {
  switch (effect) {
    case HiddenEffect::kPreloadStiffening:
      return "preload_stiffening";
    case HiddenEffect::kApexConcentration:
      return "apex_concentration";
    case HiddenEffect::kSagittalStiffness:
      return "sagittal_stiffness";
    case HiddenEffect::kMobilePelvis:
      return "mobile_pelvis";
    case HiddenEffect::kScapularMarkerSliding:
      return "scapular_marker_sliding";
    case HiddenEffect::kNonlinearSpring:
      return "nonlinear_spring";
  }
  return "";
}

std::optional<HiddenEffect> ParseHiddenEffect(const std::string& name) {
  for (int i = 0; i < kNumHiddenEffects; ++i) {
    if (HiddenEffectName(static_cast<HiddenEffect>(i)) == name) return static_cast<HiddenEffect>(i);
  }
  return std::nullopt;
}

PhantomOptions WithoutMeasurementNoise(PhantomOptions options) {
  options.ferguson_noise_sd_rad = options.amplitude_noise_sd_rad = 0.0;
  options.landmark_noise_sd_m = options.radiograph_noise_sd_m = 0.0;
  options.reconstruction_position_sd_m = options.reconstruction_angle_sd_rad = 0.0;
  return options;
}

PhantomOptions IdealPhantomOptions(PhantomOptions options) {
  options = WithoutMeasurementNoise(options);
  options.joint_offset_sd_m = options.level_jitter_log_sd = 0.0;
  return options;
}

PhantomOptions ScaleHiddenEffectSizes(PhantomOptions options, double scale) {
  options.preload_stiffening *= scale;
  options.apex_flexibility = std::pow(options.apex_flexibility, scale);
  options.sagittal_beta = std::pow(options.sagittal_beta, scale);
  options.pelvic_tilt_per_amplitude *= scale;
  options.nonlinear_stiffening_per_rad2 *= scale;
  return options;
}

bool PhantomOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  for (double sd : {ferguson_noise_sd_rad, amplitude_noise_sd_rad, landmark_noise_sd_m,
                    radiograph_noise_sd_m, joint_offset_sd_m, level_jitter_log_sd}) {
    if (!(sd >= 0.0 && std::isfinite(sd)))
      return fail("noise and perturbation SDs must be finite and >= 0");
  }
  if (!(apex_flexibility > 0.0 && apex_flexibility <= 1.0))
    return fail("apex_flexibility must be in (0, 1]");
  if (!(pelvic_tilt_per_amplitude >= 0.0 && pelvic_tilt_per_amplitude < 0.9)) {
    return fail("pelvic_tilt_per_amplitude must be in [0, 0.9)");
  }
  if (alpha) {
    for (double a : *alpha) {
      if (!(a >= 0.1 && a <= 10.0)) return fail("alpha must be within [0.1, 10]");
    }
  }
  for (const auto* factors : {&extra_level_factor, &extra_sagittal_factor}) {
    if (!*factors) continue;
    for (double f : **factors) {
      if (!(f >= 0.05 && f <= 20.0))
        return fail("extra level and sagittal factors must be within [0.05, 20]");
    }
  }
  for (double a : extra_amplitude_rad) {
    if (!(a >= 0.0 && a <= 0.3)) return fail("extra_amplitude_rad must be within [0, 0.3] rad");
  }
  return true;
}

SpineModel BuildTruthModel(const PhantomTruth& truth, const StiffnessTable& stiffness,
                           const MorphometryTable& morphometry) {
  ModelOptions options;
  options.joint_offset_G_m = truth.joint_offset_G_m;
  for (int k = 0; k < kNumSegmentKinds; ++k) {
    options.factors[k].alpha = truth.alpha[k];
    options.factors[k].beta = truth.beta;
  }
  SpineModel model = BuildSpineModel(truth.exact_patient, stiffness, morphometry, options);
  for (int j = 0; j < kNumJoints; ++j) {
    StiffnessCoefficients& c = model.joints[j].coefficients;
    const double f = truth.level_factor[j];
    c = StiffnessCoefficients{c.Kxx * f, c.Kyy * f, c.Kzz * f, c.Kxz * f, c.Kzx * f};
    // Joints outside every segment still get the sagittal truth.
    ModulationFactors factors;
    if (model.joints[j].segment) {
      factors = options.factors[static_cast<int>(*model.joints[j].segment)];
    } else {
      factors.beta = truth.beta;
    }
    // A truth made before the per-joint sagittal factor existed has zeros.
    if (truth.sagittal_factor[j] > 0.0) factors.beta *= truth.sagittal_factor[j];
    model.joints[j].K_F = StiffnessMatrix(c, factors);
  }
  return model;
}

double CalcT1MotionRatio(const SpinePose& standing, const SpinePose& bent,
                         const PelvisLandmarks& pelvis, Side side) {
  const Eigen::Vector2d n = CalcIliacNormalFrontal(pelvis);
  auto t1_tilt = [&](const SpinePose& pose) {
    const Eigen::Vector3d z = pose.X_G_V[0].linear().col(2);
    return SignedFrontalAngle(n, Eigen::Vector2d(z.y(), z.z()));
  };
  const double toward = side == Side::kLeft ? 1.0 : -1.0;
  const double amplitude_change =
      toward * (CalcBendingAmplitude(bent, pelvis) - CalcBendingAmplitude(standing, pelvis));
  if (!(amplitude_change > 0.0)) return std::numeric_limits<double>::infinity();
  return toward * (t1_tilt(bent) - t1_tilt(standing)) / amplitude_change;
}

Phantom MakePhantom(const PhantomOptions& options, const StiffnessTable& stiffness,
                    const MorphometryTable& morphometry) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("PhantomOptions: " + error);
  SeededRandom rng(options.seed);
  PhantomTruth truth;
  truth.seed = options.seed;
  truth.effects = options.effects;

  // 1. The standing spine.
  std::vector<double> ferguson;
  ParametricSpineSpec& spec = truth.spec;
  spec.id = "phantom-" + std::to_string(options.seed);
  spec.kyphosis_rad = DegToRad(std::clamp(rng.Normal(32, 8), 10.0, 55.0));
  spec.lordosis_rad = DegToRad(std::clamp(rng.Normal(45, 8), 25.0, 65.0));
  spec.coronal_balance_m = std::clamp(rng.Normal(0.0, 0.010), -0.025, 0.025);
  spec.size_scale = std::clamp(rng.Normal(0.92, 0.04), 0.82, 1.02);
  const int rt_apex = 7 + rng.Integer(-1, 1);  // T7..T9
  const int ll_apex = 12 + rng.Integer(0, 1);  // L1..L2
  const CurveSegment segments[3] = {{SegmentKind::kLeftThoracic, 0, 2, 4},
                                    {SegmentKind::kRightThoracic, 4, rt_apex, rt_apex + 3},
                                    {SegmentKind::kLeftLumbar, rt_apex + 3, ll_apex + 1, 15}};
  for (int k = 0; k < kNumSegmentKinds; ++k) {
    const double f = Sample(kStanding[k], rng.Normal());
    ferguson.push_back(f);
    const double rotation = (k == 1 ? 0.35 : k == 2 ? 0.3 : 0.2) * f;
    spec.curves.push_back({segments[k], 1.6 * f, rotation, 3.0});
  }
  truth.requested_standing_ferguson_rad = ferguson;
  truth.exact_patient = GenerateSpineWithFerguson(&spec, ferguson, morphometry);
  truth.exact_patient.id = spec.id;

  // 2. Truth structure beyond the nominal model.
  for (int j = 0; j < kNumJoints; ++j) {
    truth.joint_offset_G_m[j] =
        options.joint_offset_sd_m * Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
    truth.level_factor[j] = std::exp(options.level_jitter_log_sd * rng.Normal());
  }
  const std::vector<HiddenEffect>& fx = options.effects;
  if (Has(fx, HiddenEffect::kPreloadStiffening)) {
    for (int j = 0; j < kNumJoints; ++j) {
      truth.level_factor[j] *= 1.0 + options.preload_stiffening * (j + 1.0) / kNumVertebrae;
    }
  }
  if (Has(fx, HiddenEffect::kApexConcentration)) {
    const auto f = ApexConcentration(truth.exact_patient.segments, options.apex_flexibility);
    for (int j = 0; j < kNumJoints; ++j) truth.level_factor[j] *= f[j];
  }
  if (options.extra_level_factor) {
    for (int j = 0; j < kNumJoints; ++j) truth.level_factor[j] *= (*options.extra_level_factor)[j];
  }
  truth.sagittal_factor.fill(1.0);
  if (options.extra_sagittal_factor) truth.sagittal_factor = *options.extra_sagittal_factor;
  truth.beta = Has(fx, HiddenEffect::kSagittalStiffness) ? options.sagittal_beta : 1.0;
  truth.spring_stiffening_per_rad2 =
      Has(fx, HiddenEffect::kNonlinearSpring) ? options.nonlinear_stiffening_per_rad2 : 0.0;
  truth.pelvic_tilt_per_amplitude =
      Has(fx, HiddenEffect::kMobilePelvis) ? options.pelvic_tilt_per_amplitude : 0.0;

  // 3. Bending amplitudes: drawn ones bend at least kMinAmplitudeChange
  //    beyond the standing spine's tilt toward the side.
  SpinePose standing;
  for (Level v = 0; v < kNumVertebrae; ++v) {
    standing.X_G_V[v] = CalcVertebralFrame(truth.exact_patient.vertebrae[v]);
  }
  const double standing_amplitude = CalcBendingAmplitude(standing, truth.exact_patient.pelvis);
  for (int s = 0; s < 2; ++s) {
    if (options.amplitude_rad) {
      truth.amplitude_rad[s] = (*options.amplitude_rad)[s];
      continue;
    }
    const double toward_standing = (s == 0 ? 1.0 : -1.0) * standing_amplitude;
    int draws = 0;
    do {
      if (++draws > kMaxTruthDraws) {
        throw std::runtime_error("phantom seed " + std::to_string(options.seed) +
                                 ": no bending amplitude of Table 2 bends beyond the standing "
                                 "spine's tilt (try another seed)");
      }
      truth.amplitude_rad[s] = Sample(kAmplitude[s], rng.Normal());
    } while (truth.amplitude_rad[s] - toward_standing < kMinAmplitudeChange);
  }

  // 4. Truth alphas (given, or drawn) and the truth bending of each side
  //    (with the hidden effects). A drawn set whose bending moves T1 more than
  //    kMaxT1MotionRatio times the amplitude, or whose truth bending does not
  //    solve, is drawn again.
  const int attempts = options.alpha ? 1 : kMaxTruthDraws;
  std::string last_failure;
  bool accepted = false;
  for (int attempt = 0; attempt < attempts && !accepted; ++attempt) {
    if (options.alpha) {
      truth.alpha = *options.alpha;
    } else {
      for (int k = 0; k < kNumSegmentKinds; ++k) truth.alpha[k] = DrawTrueAlpha(k, &rng);
    }
    const SpineModel model = BuildTruthModel(truth, stiffness, morphometry);
    LateralBendingSimulator simulator(model);
    simulator.SetSpringLaw(SpringLaw{truth.spring_stiffening_per_rad2});
    accepted = true;
    for (int s = 0; s < 2 && accepted; ++s) {
      const Side side = s == 0 ? Side::kLeft : Side::kRight;
      BendingOptions bo;
      bo.side = side;
      // With a mobile pelvis the radiograph's reference line tilts toward the
      // bending by k times the spine's tilt: the film reads (1 - k) of it;
      // a caller's fixed tilt adds to that.
      bo.target_amplitude_rad = truth.amplitude_rad[s] / (1.0 - truth.pelvic_tilt_per_amplitude) +
                                options.extra_amplitude_rad[s];
      const BendingSummary b = simulator.Solve(bo);
      if (!b.IsSolutionUsable()) {
        last_failure = "truth bending did not converge: " + b.message;
        accepted = false;
        break;
      }
      truth.bent_X_G_V[s] = b.pose.X_G_V;
      truth.t1_motion_ratio[s] =
          CalcT1MotionRatio(standing, b.pose, truth.exact_patient.pelvis, side);
      if (!options.alpha && truth.t1_motion_ratio[s] > kMaxT1MotionRatio) {
        last_failure =
            "T1 moved " + std::to_string(truth.t1_motion_ratio[s]) + " times the amplitude";
        accepted = false;
      }
      for (int k = 0; k < kNumSegmentKinds && accepted; ++k) {
        if (!model.segments[k]) continue;
        truth.ferguson_rad[s][k] = CalcFergusonAngle(b.pose, *model.segments[k]);
        truth.sagittal_ferguson_rad[s][k] = CalcSagittalFergusonAngle(b.pose, *model.segments[k]);
      }
    }
  }
  if (!accepted) {
    throw std::runtime_error("phantom seed " + std::to_string(options.seed) + ": " + last_failure +
                             (options.alpha ? "" : " (every draw of the factors)"));
  }

  // 5. The measurements (of the segments the truth bending measured).
  Phantom phantom;
  Patient& patient = phantom.patient;
  patient = truth.exact_patient;
  for (Eigen::Vector3d* p : ReconstructionPoints(&patient)) {
    *p += options.landmark_noise_sd_m * Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
  }
  for (int s = 0; s < 2; ++s) {
    BendingMeasurement m;
    m.amplitude_rad = truth.amplitude_rad[s] + options.amplitude_noise_sd_rad * rng.Normal();
    for (int k = 0; k < kNumSegmentKinds; ++k) {
      if (!truth.ferguson_rad[s][k]) continue;
      m.ferguson_rad[k] = *truth.ferguson_rad[s][k] + options.ferguson_noise_sd_rad * rng.Normal();
      if (options.sagittal_measurements) {
        m.sagittal_ferguson_rad[k] =
            *truth.sagittal_ferguson_rad[s][k] + options.ferguson_noise_sd_rad * rng.Normal();
      }
    }
    for (Level v = 0; v < kNumVertebrae; ++v) {
      VertebraDimensions d = morphometry[v];
      d.body_height_m *= spec.size_scale;
      const VertebraLandmarks lm = LandmarksFromFrame(truth.bent_X_G_V[s][v], d);
      auto noisy = [&](const Eigen::Vector3d& p) {
        return Eigen::Vector2d(p.y() + options.radiograph_noise_sd_m * rng.Normal(),
                               p.z() + options.radiograph_noise_sd_m * rng.Normal());
      };
      m.endplate_midpoints[v] = FrontalEndplateMidpoints{noisy(lm.superior_endplate_centre),
                                                         noisy(lm.inferior_endplate_centre)};
    }
    (s == 0 ? patient.left_bending : patient.right_bending) = m;
  }
  // The bending reconstructions, drawn after every other measurement so the
  // earlier draws (and files) of a seed do not change.
  for (int s = 0; s < 2; ++s) {
    for (Level v = 0; v < kNumVertebrae; ++v) {
      Eigen::Isometry3d X = truth.bent_X_G_V[s][v];
      const Eigen::Vector3d dr(rng.Normal(), rng.Normal(), rng.Normal());
      const Eigen::Vector3d dp(rng.Normal(), rng.Normal(), rng.Normal());
      X.linear() = ExpSO3(options.reconstruction_angle_sd_rad * dr) * X.linear();
      X.translation() += options.reconstruction_position_sd_m * dp;
      phantom.reconstructed_bent_X_G_V[s][v] = X;
      (s == 0 ? patient.left_bending : patient.right_bending)->reconstruction_X_G_V[v] = X;
    }
  }
  phantom.truth = std::move(truth);
  return phantom;
}

}  // namespace spine
