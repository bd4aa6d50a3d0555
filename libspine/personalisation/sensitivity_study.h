#pragma once
// The sensitivity study of Petit 2004, section 2.3: the joint centres are
// perturbed at random (10 mm SD) N times and the personalisation is rerun;
// the spread of the Ferguson angles (before and after personalisation) and
// of the alphas is reported.

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "anatomy/morphometry.h"
#include "anatomy/patient.h"
#include "model/stiffness_matrix.h"
#include "personalisation/personalisation.h"

namespace spine {

struct SensitivityOptions {
  int runs = 30;
  double joint_offset_sd_m = 0.010;  ///< per axis, as in the paper
  uint64_t seed = 2004;
  PersonalisationOptions personalisation;
  bool IsValid(std::string* error) const;
};

/// Spread of one quantity over the runs.
struct Spread {
  double mean = 0.0;
  double sd = 0.0;
  double max_deviation = 0.0;  ///< max |value - mean|
  int count = 0;
};

struct SensitivityResult {
  int runs = 0;
  int failed_runs = 0;
  /// [side][segment]: Ferguson angle before (all factors 1) and after, rad.
  std::array<std::array<std::optional<Spread>, kNumSegmentKinds>, 2> ferguson_before_rad;
  std::array<std::array<std::optional<Spread>, kNumSegmentKinds>, 2> ferguson_after_rad;
  std::array<std::optional<Spread>, kNumSegmentKinds> alpha;
  /// Pooled SD of all Ferguson angles before / after (the paper: 0.13 / 0.33 deg).
  double pooled_sd_before_rad = 0.0;
  double pooled_sd_after_rad = 0.0;
};

SensitivityResult RunSensitivityStudy(const Patient& patient, const StiffnessTable& stiffness,
                                      const MorphometryTable& morphometry,
                                      const SensitivityOptions& options);

}  // namespace spine
