#pragma once
// Synthetic scoliotic patients with a hidden truth (docs/phantom.md).
//
// The truth that generates a patient's "measurements" is richer than the
// models that fit them: perturbed joint centres, per-level stiffness jitter
// within each segment, exact (noise-free) landmarks, optional hidden effects
// (below); the measurements carry clinical noise. Fitting tools read only the
// Patient; the PhantomTruth is written to a separate truth/ folder.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "anatomy/morphometry.h"
#include "anatomy/parametric_spine.h"
#include "anatomy/patient.h"
#include "anatomy/spine_pose.h"
#include "core/units.h"
#include "model/spine_model.h"

namespace spine {

/// The range of the truth's drawn segment factors alpha, inside the fitting
/// bounds (0.1-10) by a factor of two at each end, so a fit can land on
/// either side of the truth without meeting its bound. Petit 2004 measured
/// 1.38-10 for rigid lumbar and 1.74-5.18 for rigid right thoracic segments
/// (its 10 is its own bound); docs/phantom.md, "The truth".
inline constexpr double kMinTrueAlpha = 0.2;
inline constexpr double kMaxTrueAlpha = 5.0;

/// The largest change of T1's frontal tilt per change of the bending
/// amplitude a drawn truth may show (a T1-L5 arc of uniform curvature: its
/// end tangent turns twice its chord). Lateral-bending range of motion is
/// nearly uniform along the thoracic spine (Wilke et al. 2017, PLoS ONE
/// 12:e0177823: 10-12 deg per upper, 8-9 deg per lower thoracic segment, full
/// range), so a bend concentrated above the arc's needs segments beyond
/// their range. docs/phantom.md, "The truth".
inline constexpr double kMaxT1MotionRatio = 2.0;

/// Effects the fitting models leave out, switchable in the truth.
enum class HiddenEffect {
  kPreloadStiffening,      ///< gravity / axial preload: stiffness grows caudally
  kApexConcentration,      ///< stiffness reduction concentrated at apex +-1 (Perdriolle)
  kSagittalStiffness,      ///< beta != 1 in the truth
  kMobilePelvis,           ///< the pelvis tilts with the bending (the radiograph's reference moves)
  kScapularMarkerSliding,  ///< T4 lateral markers ride on the scapula (marker trials)
  kNonlinearSpring,        ///< M = (1 + c |r|^2) K r in the truth
};
inline constexpr int kNumHiddenEffects = 6;
std::string HiddenEffectName(HiddenEffect effect);
std::optional<HiddenEffect> ParseHiddenEffect(const std::string& name);

struct PhantomOptions {
  uint64_t seed = 1;
  std::vector<HiddenEffect> effects;
  /// Measurement noise (SDs); set all to zero for noise-free data.
  double ferguson_noise_sd_rad = 1.8 * units::kPi / 180.0;  ///< Stokes 1993
  double amplitude_noise_sd_rad = 0.5 * units::kPi / 180.0;
  double landmark_noise_sd_m = 0.5e-3;    ///< 3D reconstruction landmarks
  double radiograph_noise_sd_m = 1.0e-3;  ///< endplate midpoints on bending radiographs
  /// 3D reconstruction of the bending radiographs: per-vertebra position and
  /// orientation noise (bending reconstructions are harder than standing
  /// ones: overlapping bones on the lateral view, the 2023 paper section 2.5).
  double reconstruction_position_sd_m = 1.0e-3;
  double reconstruction_angle_sd_rad = 1.0 * units::kPi / 180.0;
  /// Also "measure" sagittal Ferguson angles on the bending (a lateral
  /// bending radiograph, not routine in clinics).
  bool sagittal_measurements = false;
  /// Truth-model departures from the nominal model (not noise: structure).
  double joint_offset_sd_m = 3.0e-3;  ///< joint centres vs the nominal rule
  double level_jitter_log_sd = 0.10;  ///< per-level stiffness within a segment
  /// Sizes of the hidden effects, when switched on (clinically plausible).
  double preload_stiffening = 0.8;  ///< K *= 1 + s * (share of trunk weight above)
  /// K of the (up to four) units touching the vertebrae apex-1..apex+1 over
  /// K of the segment's other units, the segment's series compliance kept.
  /// At 0.45 the apex units hold 75-90% of a five- to seven-unit segment's
  /// compliance (Perdriolle: the apex carries most of a curve's bending).
  double apex_flexibility = 0.45;
  double sagittal_beta = 3.0;
  double pelvic_tilt_per_amplitude = 0.2;
  double nonlinear_stiffening_per_rad2 = 40.0;
  /// If set, these truth alphas (LT, RT, LL) instead of drawing them (then
  /// T1's motion is not bounded).
  std::optional<std::array<double, kNumSegmentKinds>> alpha;
  /// If set, these bending amplitudes (left, right) instead of sampling Table 2.
  std::optional<std::array<double, 2>> amplitude_rad;
  /// Truth structure given by the caller, on top of the hidden effects:
  /// per joint (T1-T2 .. L4-L5) a multiplier of all of its stiffness terms,
  /// and a multiplier of its sagittal term K_yy (the truth's beta; 1 is
  /// none). For effects whose form differs from the phantom's own (a
  /// stiffness profile of another shape, a sagittal stiffness of one
  /// region), generated outside the phantom code (bench_cohort_search
  /// --variant). Each within [0.05, 20].
  std::optional<std::array<double, kNumJoints>> extra_level_factor;
  std::optional<std::array<double, kNumJoints>> extra_sagittal_factor;
  /// Truth structure given by the caller: the truth bends this much further
  /// toward each side (left, right) than its film reads, rad, on top of the
  /// mobile pelvis's share (a film reference tilted by a fixed angle rather
  /// than in proportion to the amplitude). Each within [0, 0.3].
  std::array<double, 2> extra_amplitude_rad{};

  bool IsValid(std::string* error) const;
};

/// `options` with every measurement noise PhantomOptions holds set to zero
/// (Ferguson angles, amplitudes, landmarks, radiograph midpoints, bending
/// reconstructions); the truth's structure (joint offsets, per-level
/// jitter) kept. The markers' noise is set elsewhere
/// (MarkerProtocolOptions, MarkerTrialOptions). For identifiability
/// analyses (docs/discovery.md).
PhantomOptions WithoutMeasurementNoise(PhantomOptions options);

/// WithoutMeasurementNoise, and without the truth's structural departures
/// from the fitting model (joint offsets, per-level stiffness jitter): the
/// truth is the model plus its hidden effects.
PhantomOptions IdealPhantomOptions(PhantomOptions options);

/// `options` with every hidden effect's size scaled by `scale` (the power
/// analysis of docs/discovery.md): additive sizes (preload, pelvic tilt,
/// spring) times scale, stiffness ratios (apex, beta) to the power scale,
/// so 2 squares a factor. The markers' slide is MarkerTrialOptions'.
PhantomOptions ScaleHiddenEffectSizes(PhantomOptions options, double scale);

/// The hidden truth of a phantom patient (never read by fitting tools).
struct PhantomTruth {
  uint64_t seed = 0;
  std::vector<HiddenEffect> effects;
  ParametricSpineSpec spec;  ///< the generating spine
  /// Standing Ferguson angles requested of the generator, per spec curve, rad.
  std::vector<double> requested_standing_ferguson_rad;
  std::array<double, kNumSegmentKinds> alpha{};   ///< truth segment factors (1 if absent)
  std::array<double, kNumJoints> level_factor{};  ///< per-level multiplier of all principal terms
  std::array<Eigen::Vector3d, kNumJoints> joint_offset_G_m;
  double spring_stiffening_per_rad2 = 0.0;
  double beta = 1.0;
  /// Per joint, a multiplier of beta (PhantomOptions::extra_sagittal_factor;
  /// all 1 without it).
  std::array<double, kNumJoints> sagittal_factor{};
  double pelvic_tilt_per_amplitude = 0.0;
  /// T1's frontal tilt change over the amplitude change from standing, per
  /// side (CalcT1MotionRatio).
  std::array<double, 2> t1_motion_ratio{};
  /// Noise-free truth per side [left, right].
  std::array<double, 2> amplitude_rad{};  ///< reached, as the radiograph reads it
  std::array<std::array<std::optional<double>, kNumSegmentKinds>, 2> ferguson_rad;
  std::array<std::array<std::optional<double>, kNumSegmentKinds>, 2> sagittal_ferguson_rad;
  std::array<std::array<Eigen::Isometry3d, kNumVertebrae>, 2> bent_X_G_V;
  Patient exact_patient;  ///< landmarks without noise
};

struct Phantom {
  Patient patient;  ///< what the fitting tools see (noisy measurements)
  /// The bending X-ray reconstructions [left, right]: the truth's bent
  /// vertebra poses with reconstruction noise (PhantomOptions::
  /// reconstruction_position_sd_m, reconstruction_angle_sd_rad). Measured
  /// data, written beside patient.json (docs/formats.md).
  std::array<std::array<Eigen::Isometry3d, kNumVertebrae>, 2> reconstructed_bent_X_G_V;
  PhantomTruth truth;
};

/// One phantom patient, deterministic for options.seed.
/// @throws std::invalid_argument for invalid options; std::runtime_error if
/// the truth bending cannot be solved (then try another seed).
Phantom MakePhantom(const PhantomOptions& options, const StiffnessTable& stiffness,
                    const MorphometryTable& morphometry);

/// T1's frontal tilt change (its cephalad Z axis against the cephalad normal
/// to the iliac-crest line) from `standing` to `bent`, over the bending
/// amplitude's change (CalcBendingAmplitude), both toward `side`;
/// dimensionless. Infinity when the amplitude does not grow toward `side`.
double CalcT1MotionRatio(const SpinePose& standing, const SpinePose& bent,
                         const PelvisLandmarks& pelvis, Side side);

/// The truth's spine model (richer than the fitting model).
SpineModel BuildTruthModel(const PhantomTruth& truth, const StiffnessTable& stiffness,
                           const MorphometryTable& morphometry);

}  // namespace spine
