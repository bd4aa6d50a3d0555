// spine-bend PATIENT_DIR --side left|right --out OUT_DIR
// Simulates supine lateral bending of a patient to its measured amplitude.
#include <CLI/CLI.hpp>

#include <iostream>
#include <optional>

#include "core/units.h"
#include "core/version.h"
#include "io/patient_json.h"
#include "io/tables.h"
#include "pipeline/steps.h"
#include "tool_common.h"

int main(int argc, char** argv) {
  CLI::App app{
      "Simulate supine lateral bending of a patient's flexible multibody spine "
      "(Petit et al. 2004) to the measured bending amplitude."};
  std::string patient_dir, side_name, out_dir;
  std::optional<double> amplitude_deg;
  std::string stiffness_path = spine::DefaultStiffnessTablePath();
  app.add_option("patient", patient_dir, "Patient folder (holding patient.json)")->required();
  app.add_option("--side", side_name, "Bending side")
      ->required()
      ->check(CLI::IsMember({"left", "right"}));
  app.add_option("--out", out_dir, "Output folder (written whole or not at all)")->required();
  app.add_option("--amplitude", amplitude_deg,
                 "Bending amplitude to reach, degrees (default: the patient's measured one)");
  app.add_option("--stiffness", stiffness_path, "Stiffness table CSV (default: Table 1, 2004)");
  std::string model_path;
  app.add_option("--model", model_path,
                 "Bend the personalised model: a spine-personalize output folder or its "
                 "result.json (default: Table 1's stiffness)");
  bool snapshot = false;
  app.add_flag("--snapshot", snapshot, "Also write PNG pictures into the output folder (headless)");
  spine::OutputPolicy policy;
  policy.tool = "spine-bend";
  spine::tools::AddOverwriteFlag(app, &policy.overwrite);
  if (const auto exit_code = spine::tools::ParseCommandLine(app, argc, argv)) return *exit_code;
  return spine::tools::RunTool("spine-bend", [&]() {
    spine::StepInputs inputs = spine::LoadStepInputs(patient_dir, stiffness_path);
    if (!model_path.empty()) spine::AddPersonalisedModel(model_path, &inputs);
    const spine::Side side = side_name == "left" ? spine::Side::kLeft : spine::Side::kRight;
    std::optional<double> target;
    if (amplitude_deg) target = spine::units::DegToRad(*amplitude_deg);
    const spine::BendingReport report =
        spine::RunBendStep(inputs, side, target, out_dir, policy, snapshot);
    std::cerr << "spine-bend: " << inputs.patient.id << " " << side_name << ": "
              << report.summary.message << "\n";
    return report.summary.IsSolutionUsable() ? spine::tools::kExitOk : spine::tools::kExitFailure;
  });
}
