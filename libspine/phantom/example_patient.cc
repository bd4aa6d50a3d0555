#include "phantom/example_patient.h"

#include <cmath>
#include <stdexcept>

#include "anatomy/vertebral_frame.h"
#include "core/units.h"
#include "metrics/curve_angles.h"

namespace spine {

Patient GenerateSpineWithFerguson(ParametricSpineSpec* spec,
                                  const std::vector<double>& ferguson_rad,
                                  const MorphometryTable& morphometry) {
  if (ferguson_rad.size() != spec->curves.size()) {
    throw std::invalid_argument("one Ferguson angle per curve expected");
  }
  Patient patient;
  for (int iteration = 0; iteration < 12; ++iteration) {
    patient = GenerateParametricSpine(*spec, morphometry);
    SpinePose pose;
    for (Level v = 0; v < kNumVertebrae; ++v)
      pose.X_G_V[v] = CalcVertebralFrame(patient.vertebrae[v]);
    double worst = 0.0;
    for (size_t k = 0; k < spec->curves.size(); ++k) {
      const double measured = CalcFergusonAngle(pose, spec->curves[k].segment);
      worst = std::max(worst, std::abs(measured - ferguson_rad[k]));
      if (measured > 0.0) spec->curves[k].cobb_rad *= ferguson_rad[k] / measured;
    }
    if (worst < 1e-6) break;
  }
  return patient;
}

Patient MakeExamplePatient(const MorphometryTable& morphometry) {
  using units::DegToRad;
  ParametricSpineSpec spec;
  spec.id = "example01";
  spec.kyphosis_rad = DegToRad(30);
  spec.lordosis_rad = DegToRad(45);
  spec.size_scale = 0.92;           // adolescent
  spec.coronal_balance_m = -0.012;  // T1 12 mm to the right of L5
  spec.curves = {
      {{SegmentKind::kLeftThoracic, 0, 2, 4}, DegToRad(30), DegToRad(4), 2.0},
      {{SegmentKind::kRightThoracic, 4, 7, 10}, DegToRad(60), DegToRad(15), 3.0},
      {{SegmentKind::kLeftLumbar, 10, 13, 15}, DegToRad(40), DegToRad(10), 3.0},
  };
  // Table 2 of Petit 2004, standing Ferguson angles: LT 21, RT 43, LL 29.
  Patient patient =
      GenerateSpineWithFerguson(&spec, {DegToRad(21), DegToRad(43), DegToRad(29)}, morphometry);
  // Table 2 bending radiographs (cohort means): amplitude 18 (left) and 16
  // (right) degrees; Ferguson LT / RT / LL 16 / 48 / 16 (left) and
  // 26 / 34 / 32 (right) degrees.
  BendingMeasurement left;
  left.amplitude_rad = DegToRad(18);
  left.ferguson_rad = {DegToRad(16), DegToRad(48), DegToRad(16)};
  BendingMeasurement right;
  right.amplitude_rad = DegToRad(16);
  right.ferguson_rad = {DegToRad(26), DegToRad(34), DegToRad(32)};
  patient.left_bending = left;
  patient.right_bending = right;
  return patient;
}

}  // namespace spine
