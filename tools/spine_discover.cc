// spine-discover PATIENT_DIR --out OUT_DIR [--protocol folds|side-swap] [--snapshot]
// spine-discover --cohort MANIFEST --out OUT_DIR [--folds K] [--candidate NAME]... [--threads T]
//                [--snapshot]
// Finds where the model and the bending data disagree, names the missing
// effect if one pays for itself on held-out data (a patient's observables,
// or patients of the cohort the fit never saw), and reports the gap.
#include <CLI/CLI.hpp>

#include <iostream>

#include "core/error.h"
#include "core/parallel_for.h"
#include "core/version.h"
#include "io/patient_json.h"
#include "io/tables.h"
#include "pipeline/cohort_discover_step.h"
#include "pipeline/steps.h"
#include "tool_common.h"

int main(int argc, char** argv) {
  CLI::App app{
      "Find the missing effect: held-out comparison of the flexible multibody model with candidate "
      "extensions on the bending radiographs of one patient or of a cohort (docs/discovery.md)."};
  std::string patient_dir, manifest, out_dir, protocol = "folds";
  std::vector<std::string> candidates;
  int folds = spine::CohortDiscoveryOptions().folds;
  bool snapshot = false;
  auto* patient_opt =
      app.add_option("patient", patient_dir, "Patient folder (holding patient.json)");
  auto* cohort_opt = app.add_option("--cohort", manifest,
                                    "Search a cohort instead: a spine-batch manifest (CSV with "
                                    "patient_id, patient_dir)");
  patient_opt->excludes(cohort_opt);
  app.add_option("--out", out_dir, "Output folder (written whole or not at all)")->required();
  auto* protocol_opt =
      app.add_option("--protocol", protocol,
                     "Held-out protocol of one patient: folds (across observables) or side-swap")
          ->check(CLI::IsMember({"folds", "side-swap"}));
  protocol_opt->excludes(cohort_opt);
  app.add_option("--folds", folds, "With --cohort: folds over patients of the held-out gain")
      ->check(CLI::Range(2, 1000))
      ->needs(cohort_opt);
  app.add_option("--candidate", candidates,
                 "With --cohort: search only this candidate (repeatable; default: all)")
      ->needs(cohort_opt);
  int threads = spine::AvailableCpus();
  app.add_option("--threads", threads,
                 "With --cohort: patients fitted at once (default: the CPUs this process may "
                 "use)")
      ->check(CLI::Range(1, 1024))
      ->needs(cohort_opt);
  app.add_flag("--snapshot", snapshot,
               "Also write the residual charts (and with --cohort a forest plot per candidate)");
  spine::OutputPolicy policy;
  policy.tool = "spine-discover";
  spine::tools::AddOverwriteFlag(app, &policy.overwrite);
  if (const auto exit_code = spine::tools::ParseCommandLine(app, argc, argv)) return *exit_code;
  if (patient_dir.empty() && manifest.empty()) {
    std::cerr << "spine-discover: give a patient folder or --cohort MANIFEST\n" << app.help();
    return spine::tools::kExitBadInput;
  }
  return spine::tools::RunTool("spine-discover", [&]() {
    if (!manifest.empty()) {
      spine::CohortDiscoveryOptions options;
      options.folds = folds;
      options.candidates = candidates;
      options.fit.threads = threads;
      std::string invalid;
      if (!options.IsValid(&invalid))
        throw spine::InputError("command line", "--candidate", invalid);
      const spine::CohortDiscoveryResult result =
          spine::RunCohortDiscoverStep(manifest, options, out_dir, policy, snapshot);
      std::cerr << "spine-discover: cohort " << manifest << ": " << result.message << "\n";
      return result.status == spine::CohortDiscoveryStatus::kCompleted ? spine::tools::kExitOk
                                                                       : spine::tools::kExitFailure;
    }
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
