#pragma once
// Shared fixtures of the tests: tables, example and synthetic patients.
#include <string>

#include "anatomy/morphometry.h"
#include "anatomy/parametric_spine.h"
#include "anatomy/patient.h"
#include "model/stiffness_matrix.h"

namespace spine::testing {

const StiffnessTable& Table1();
const MorphometryTable& Morphometry();
std::string SourceDir();
/// share/examples/example01 (the bundled example patient folder).
std::string ExamplePatientDir();
/// A straight, symmetric spine (no curves, no sagittal profile).
Patient StraightSpine();
/// A fresh temporary folder, removed by the caller.
std::string MakeTempDir(const std::string& stem);

}  // namespace spine::testing
