#pragma once
// One lateral-bending simulation of a patient and the clinical measures on
// the resulting pose: what `spine-bend` reports.

#include <array>
#include <optional>

#include "anatomy/patient.h"
#include "model/spine_model.h"
#include "simulation/lateral_bending.h"

namespace spine {

/// Measures of one curve segment on a pose, rad.
struct SegmentMeasures {
  SegmentKind kind = SegmentKind::kRightThoracic;
  double ferguson_rad = 0.0;                    ///< signed (+ = convex toward its named side)
  double cobb_rad = 0.0;                        ///< signed, same convention
  std::optional<double> measured_ferguson_rad;  ///< from the bending radiograph
};

struct BendingReport {
  Side side = Side::kLeft;
  double target_amplitude_rad = 0.0;
  BendingSummary summary;
  double standing_amplitude_rad = 0.0;  ///< of the reference pose, toward `side`
  std::array<std::optional<SegmentMeasures>, kNumSegmentKinds> standing;
  std::array<std::optional<SegmentMeasures>, kNumSegmentKinds> bent;
};

/// Target amplitude from the patient's bending measurement of `side`.
/// @throws InputError if the patient has no measurement for that side.
double MeasuredAmplitude(const Patient& patient, Side side);

/// Simulates the bending of `side` to `target_amplitude_rad` and measures the
/// standing and bent poses.
BendingReport SimulateBending(const SpineModel& model, LateralBendingSimulator& simulator,
                              const Patient& patient, Side side, double target_amplitude_rad,
                              const BendingOptions& base_options = BendingOptions());

/// Ferguson and Cobb angles of every present segment on `pose`.
std::array<std::optional<SegmentMeasures>, kNumSegmentKinds> MeasureSegments(
    const SpinePose& pose, const CurveSegments& segments);

}  // namespace spine
