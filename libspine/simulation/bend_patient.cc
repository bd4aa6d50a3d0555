#include "simulation/bend_patient.h"

#include "core/error.h"
#include "metrics/curve_angles.h"

namespace spine {

double MeasuredAmplitude(const Patient& patient, Side side) {
  const auto& m = patient.bending(side);
  if (!m)
    throw InputError("patient", "bending." + SideName(side),
                     "missing: no measurement for this side");
  return m->amplitude_rad;
}

std::array<std::optional<SegmentMeasures>, kNumSegmentKinds> MeasureSegments(
    const SpinePose& pose, const CurveSegments& segments) {
  std::array<std::optional<SegmentMeasures>, kNumSegmentKinds> out;
  for (int k = 0; k < kNumSegmentKinds; ++k) {
    if (!segments[k]) continue;
    SegmentMeasures m;
    m.kind = segments[k]->kind;
    m.ferguson_rad = CalcFergusonAngle(pose, *segments[k]);
    m.cobb_rad = CalcCobbAngle(pose, *segments[k]);
    out[k] = m;
  }
  return out;
}

BendingReport SimulateBending(const SpineModel& model, LateralBendingSimulator& simulator,
                              const Patient& patient, Side side, double target_amplitude_rad,
                              const BendingOptions& base_options) {
  BendingReport report;
  report.side = side;
  report.target_amplitude_rad = target_amplitude_rad;
  BendingOptions options = base_options;
  options.side = side;
  options.target_amplitude_rad = target_amplitude_rad;
  report.summary = simulator.Solve(options);
  SpinePose standing;
  standing.X_G_V = model.X_G_V;
  report.standing_amplitude_rad = SideSign(side) * CalcBendingAmplitude(standing, model.pelvis);
  report.standing = MeasureSegments(standing, model.segments);
  report.bent = MeasureSegments(report.summary.pose, model.segments);
  if (const auto& measured = patient.bending(side)) {
    for (int k = 0; k < kNumSegmentKinds; ++k) {
      if (report.bent[k]) report.bent[k]->measured_ferguson_rad = measured->ferguson_rad[k];
    }
  }
  return report;
}

}  // namespace spine
