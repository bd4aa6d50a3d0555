#pragma once
// The bundled example patient (share/examples/example01): a right thoracic /
// left lumbar (RT-LL) spine whose standing Ferguson angles and bending
// measurements are the cohort means of Table 2 of Petit et al. 2004.

#include "anatomy/morphometry.h"
#include "anatomy/parametric_spine.h"
#include "anatomy/patient.h"

namespace spine {

/// Builds a parametric spine whose standing Ferguson angles equal the
/// `ferguson_rad` requested per curve (entries of spec.curves, same order),
/// by scaling each curve's Cobb magnitude (a few fixed-point iterations; the
/// map is close to linear). Returns the patient; spec.curves[k].cobb_rad is
/// updated to the magnitudes used.
Patient GenerateSpineWithFerguson(ParametricSpineSpec* spec,
                                  const std::vector<double>& ferguson_rad,
                                  const MorphometryTable& morphometry);

/// The example patient "example01".
Patient MakeExamplePatient(const MorphometryTable& morphometry);

}  // namespace spine
