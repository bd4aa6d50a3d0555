// spine-discover PATIENT_DIR --out OUT_DIR [--protocol folds|side-swap] [--snapshot]
// Finds where the model and the patient's bending data disagree, names the
// missing effect if one pays for itself on held-out data, and reports the gap.
#include <CLI/CLI.hpp>

#include <iostream>

#include "core/version.h"
#include "io/patient_json.h"
#include "io/tables.h"
#include "pipeline/steps.h"
#include "tool_common.h"

int main(int argc, char** argv) {
  CLI::App app{
      "Find the missing effect: held-out comparison of the flexible multibody model with candidate "
      "extensions on the patient's bending radiographs (docs/discovery.md)."};
  std::string patient_dir, out_dir, protocol = "folds";
  bool snapshot = false;
  app.add_option("patient", patient_dir, "Patient folder (holding patient.json)")->required();
  app.add_option("--out", out_dir, "Output folder (written whole or not at all)")->required();
  app.add_option("--protocol", protocol,
                 "Held-out protocol: folds (across observables) or side-swap")
      ->check(CLI::IsMember({"folds", "side-swap"}));
  app.add_flag("--snapshot", snapshot, "Also write residuals.png");
  spine::OutputPolicy policy;
  policy.tool = "spine-discover";
  spine::tools::AddOverwriteFlag(app, &policy.overwrite);
  if (const auto exit_code = spine::tools::ParseCommandLine(app, argc, argv)) return *exit_code;
  return spine::tools::RunTool("spine-discover", [&]() {
    const spine::StepInputs inputs = spine::LoadStepInputs(patient_dir);
    spine::DiscoveryOptions options;
    options.protocol = protocol == "side-swap" ? spine::HoldOutProtocol::kSideSwap
                                               : spine::HoldOutProtocol::kObservableFolds;
    const spine::DiscoveryResult result =
        spine::RunDiscoverStep(inputs, options, out_dir, policy, snapshot);
    std::cerr << "spine-discover: " << inputs.patient.id << ": " << result.message << "\n";
    return result.status == spine::DiscoveryStatus::kCompleted ? spine::tools::kExitOk
                                                               : spine::tools::kExitFailure;
  });
}
