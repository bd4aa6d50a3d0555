// Builds the example patient's model from the installed data and bends it.
#include <cstdio>

#include "core/units.h"
#include "io/patient_json.h"
#include "io/tables.h"
#include "simulation/lateral_bending.h"

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  const spine::Patient patient = spine::ReadPatient(argv[1]);
  const spine::SpineModel model =
      spine::BuildSpineModel(patient, spine::LoadStiffnessTable(spine::DefaultStiffnessTablePath()),
                             spine::LoadMorphometryTable(spine::DefaultMorphometryPath()));
  spine::LateralBendingSimulator simulator(model);
  spine::BendingOptions options;
  options.target_amplitude_rad = spine::units::DegToRad(10.0);
  const spine::BendingSummary s = simulator.Solve(options);
  std::printf("%s\n", s.message.c_str());
  return s.IsSolutionUsable() ? 0 : 1;
}
