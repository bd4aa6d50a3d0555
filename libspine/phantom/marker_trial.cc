#include "phantom/marker_trial.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/random.h"
#include "core/rotation.h"
#include "core/units.h"

namespace spine {
namespace {
constexpr double kTwoPi = 2.0 * units::kPi;
}  // namespace

bool MarkerTrialOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = "MarkerTrialOptions: " + m;
    return false;
  };
  if (!(rate_Hz > 0.0) || !std::isfinite(rate_Hz)) return fail("rate_Hz must be positive");
  if (!(duration_s > 0.0) || !std::isfinite(duration_s) || duration_s * rate_Hz > 1e6) {
    return fail("duration_s must be positive (at most 1e6 frames)");
  }
  for (double x : {noise_sd_m, sta_sd_m, scapular_slide_m, gap_duration_s}) {
    if (!(x >= 0.0) || !std::isfinite(x))
      return fail("noise, artefact, slide and gap must be >= 0");
  }
  if (cycles < 1) return fail("cycles must be at least 1, got " + std::to_string(cycles));
  if (gap_duration_s >= duration_s) return fail("gap_duration_s must be shorter than the trial");
  if (!(missing_fraction >= 0.0 && missing_fraction < 0.5))
    return fail("missing_fraction must be in [0, 0.5)");
  return true;
}

Eigen::Isometry3d InterpolatePose(const Eigen::Isometry3d& X0, const Eigen::Isometry3d& X1,
                                  double f) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const Eigen::Matrix3d R0 = X0.linear();
  X.linear() = R0 * ExpSO3(f * LogSO3(R0.transpose() * X1.linear()));
  X.translation() = (1.0 - f) * X0.translation() + f * X1.translation();
  return X;
}

PhantomMarkerTrial MakeLateralBendingTrial(const Phantom& phantom, const PhantomScan& scan,
                                           const MarkerTrialOptions& o) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument(error);
  SeededRandom rng(phantom.truth.seed ^ o.seed_salt);
  PhantomMarkerTrial out;
  const int num_markers = static_cast<int>(scan.layout.size());
  const int num_frames = static_cast<int>(std::lround(o.duration_s * o.rate_Hz)) + 1;
  const auto& effects = phantom.truth.effects;
  out.scapular_sliding = std::find(effects.begin(), effects.end(),
                                   HiddenEffect::kScapularMarkerSliding) != effects.end();

  // Per-marker artefact directions and skin influences.
  std::vector<Eigen::Vector3d> sta_signed, sta_abs;
  std::vector<std::vector<SkinInfluence>> influences;
  for (int i = 0; i < num_markers; ++i) {
    sta_signed.emplace_back(rng.Normal(0.0, o.sta_sd_m), rng.Normal(0.0, o.sta_sd_m),
                            rng.Normal(0.0, o.sta_sd_m));
    sta_abs.emplace_back(rng.Normal(0.0, 0.5 * o.sta_sd_m), rng.Normal(0.0, 0.5 * o.sta_sd_m),
                         rng.Normal(0.0, 0.5 * o.sta_sd_m));
    influences.push_back(SkinInfluences(scan.skin, scan.p_G_exact_m[i]));
  }
  // The gap: one marker, a random start.
  const int gap_frames = static_cast<int>(std::lround(o.gap_duration_s * o.rate_Hz));
  out.gap_marker = gap_frames > 0 ? rng.Integer(0, num_markers - 1) : -1;
  out.gap_first_frame = gap_frames > 0 ? rng.Integer(1, num_frames - gap_frames - 1) : 0;
  out.gap_frames = gap_frames;

  MarkerTrial& t = out.trial;
  t.data_rate_Hz = o.rate_Hz;
  t.camera_rate_Hz = o.rate_Hz;
  t.file_units = "mm";
  for (const MarkerSpec& m : scan.layout) t.marker_names.push_back(m.name);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int f = 0; f < num_frames; ++f) {
    const double time = f / o.rate_Hz;
    const double b = std::sin(kTwoPi * o.cycles * time / o.duration_s);  // + left, - right
    const int side = b >= 0.0 ? 0 : 1;
    std::array<Eigen::Isometry3d, kNumVertebrae> X;
    for (Level v = 0; v < kNumVertebrae; ++v) {
      X[v] = InterpolatePose(scan.skin.X_G_V[v], phantom.truth.bent_X_G_V[side][v], std::abs(b));
    }
    std::vector<Eigen::Vector3d> skin(num_markers), measured(num_markers);
    for (int i = 0; i < num_markers; ++i) {
      skin[i] = SkinPointInPose(scan.skin, influences[i], scan.p_G_exact_m[i], X);
      Eigen::Vector3d artefact = b * sta_signed[i] + std::abs(b) * sta_abs[i];
      if (out.scapular_sliding && scan.layout[i].on_scapula) {
        // The scapula glides over the ribs: with a bending to one side the
        // marker slides caudally and medially on that side's scapula,
        // cranially and laterally on the other (in T4's frame).
        const double s = scan.layout[i].lateral_m > 0.0 ? 1.0 : -1.0;
        const Eigen::Vector3d dir_V = Eigen::Vector3d(0.0, -0.5 * s, -0.866).normalized();
        artefact += o.scapular_slide_m * b * s * (X[3].linear() * dir_V);
      }
      out.max_artefact_m = std::max(out.max_artefact_m, artefact.norm());
      measured[i] = skin[i] + artefact +
                    o.noise_sd_m * Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
      const bool in_gap = i == out.gap_marker && f >= out.gap_first_frame &&
                          f < out.gap_first_frame + out.gap_frames;
      const bool dropped = rng.Uniform() < o.missing_fraction;
      if (in_gap || dropped) {
        measured[i] = Eigen::Vector3d::Constant(nan);
        ++out.missing_samples;
      }
    }
    t.frame_numbers.push_back(f + 1);
    t.times_s.push_back(time);
    t.p_m.push_back(measured);
    out.p_skin_m.push_back(skin);
    out.X_G_V.push_back(X);
    out.bending_fraction.push_back(b);
  }
  return out;
}

int PeakBendingFrame(const PhantomMarkerTrial& trial, Side side) {
  const double sign = SideSign(side);
  int peak = 0;
  for (int f = 0; f < static_cast<int>(trial.bending_fraction.size()); ++f) {
    if (sign * trial.bending_fraction[f] > sign * trial.bending_fraction[peak]) peak = f;
  }
  return peak;
}

void AddRadiographMarkers(const PhantomScan& scan, const PhantomMarkerTrial& trial,
                          Patient* patient) {
  patient->standing_markers_G_m.clear();
  for (size_t i = 0; i < scan.layout.size(); ++i)
    patient->standing_markers_G_m[scan.layout[i].name] = scan.p_G_xray_m[i];
  for (Side side : {Side::kLeft, Side::kRight}) {
    std::optional<BendingMeasurement>& m =
        side == Side::kLeft ? patient->left_bending : patient->right_bending;
    if (!m) continue;
    m->markers_G_m.clear();
    const int peak = PeakBendingFrame(trial, side);
    for (int i = 0; i < trial.trial.num_markers(); ++i) {
      const Eigen::Vector3d& p = trial.trial.p_m[peak][i];
      if (p.allFinite()) m->markers_G_m[trial.trial.marker_names[i]] = p;
    }
  }
}

void AddRadiographMarkers(const MorphometryTable& morphometry, Phantom* phantom) {
  const PhantomScan scan = MakePhantomScan(*phantom, morphometry);
  const PhantomMarkerTrial trial = MakeLateralBendingTrial(*phantom, scan);
  AddRadiographMarkers(scan, trial, &phantom->patient);
}

}  // namespace spine
