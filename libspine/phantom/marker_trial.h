#pragma once
// A motion-capture trial of the 18 skin markers of a phantom during lateral
// bending (neutral -> left -> neutral -> right -> neutral), driven by the
// phantom's truth bending poses, with soft-tissue artefact, noise and
// missing samples. See docs/phantom.md, "Marker trials".

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "anatomy/marker_trial.h"
#include "phantom/marker_protocol.h"
#include "phantom/phantom_patient.h"

namespace spine {

struct MarkerTrialOptions {
  double rate_Hz = 100.0;
  double duration_s = 4.0;  ///< the trial, T (s)
  /// Full bending cycles in T, each neutral -> left -> neutral -> right ->
  /// neutral (one cycle: left at T/4, right at 3T/4).
  int cycles = 1;
  double noise_sd_m = 1.0e-3;  ///< per axis, every sample
  /// Soft-tissue artefact: per marker a fixed direction times the signed
  /// bending fraction, N(0, sd) per axis at full bending, plus N(0, sd/2)
  /// per axis times its absolute value.
  double sta_sd_m = 2.0e-3;
  /// Scapular sliding (HiddenEffect::kScapularMarkerSliding): T4_LL and
  /// T4_RR slide on the back by this much at full bending.
  double scapular_slide_m = 0.015;
  double missing_fraction = 0.01;  ///< samples missing at random
  double gap_duration_s = 0.25;    ///< one marker missing this long once
  uint64_t seed_salt = 0x7a1a'7a1a'0002ULL;

  bool IsValid(std::string* error) const;
};

struct PhantomMarkerTrial {
  MarkerTrial trial;                     ///< as written to the TRC file (frame G, m; NaN = missing)
  std::vector<double> bending_fraction;  ///< per frame, + = left, -1..1
  /// True vertebra poses per frame, G.
  std::vector<std::array<Eigen::Isometry3d, kNumVertebrae>> X_G_V;
  /// Marker positions following the skin, without artefact or noise.
  std::vector<std::vector<Eigen::Vector3d>> p_skin_m;
  double max_artefact_m = 0.0;  ///< largest soft-tissue artefact + sliding, m
  bool scapular_sliding = false;
  int gap_marker = -1;
  int gap_first_frame = 0;
  int gap_frames = 0;
  int missing_samples = 0;  ///< marker samples missing in total (gap included)
};

/// Pose of a vertebra a fraction f in [0, 1] of the way from X0 to X1
/// (position linear, rotation along the geodesic).
Eigen::Isometry3d InterpolatePose(const Eigen::Isometry3d& X0, const Eigen::Isometry3d& X1,
                                  double f);

/// The lateral-bending trial of `scan`'s markers (deterministic for the
/// phantom's seed and options.seed_salt). Markers follow the skin (linear
/// blend of nearby vertebrae, SkinInfluences) from their X-ray positions.
/// @throws std::invalid_argument for invalid options.
PhantomMarkerTrial MakeLateralBendingTrial(const Phantom& phantom, const PhantomScan& scan,
                                           const MarkerTrialOptions& options = {});

/// Frame of the trial at the peak of the bending toward `side`.
int PeakBendingFrame(const PhantomMarkerTrial& trial, Side side);

/// The markers as located on the radiographs, into `patient`: standing from
/// the scan's X-ray positions (Patient::standing_markers_G_m), each bending
/// side present from the trial's sample at that side's peak, with its skin
/// artefact and noise (BendingMeasurement::markers_G_m; missing samples
/// absent).
void AddRadiographMarkers(const PhantomScan& scan, const PhantomMarkerTrial& trial,
                          Patient* patient);

/// The same for a phantom with its default scan and lateral-bending trial
/// (those spine-phantom writes), into phantom->patient.
void AddRadiographMarkers(const MorphometryTable& morphometry, Phantom* phantom);

}  // namespace spine
