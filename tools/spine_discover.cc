// spine-discover PATIENT_DIR --out OUT_DIR [--protocol folds|side-swap] [--snapshot]
// Finds where the model and the patient's bending data disagree, names the
// missing effect if one pays for itself on held-out data, and reports the gap.
#include <CLI/CLI.hpp>

#include <iostream>

#include "discovery/discover.h"
#include "io/discovery_report.h"
#include "io/output_dir.h"
#include "io/patient_json.h"
#include "io/tables.h"
#include "rendering/snapshots.h"
#include "tool_common.h"
#include "version.h"

int main(int argc, char** argv) {
  CLI::App app{"Find the missing effect: held-out comparison of the flexible multibody model with candidate "
               "extensions on the patient's bending radiographs (docs/discovery.md)."};
  app.set_version_flag("--version", spine::Version());
  std::string patient_dir, out_dir, protocol = "folds";
  bool snapshot = false;
  app.add_option("patient", patient_dir, "Patient folder (holding patient.json)")->required();
  app.add_option("--out", out_dir, "Output folder (written whole or not at all)")->required();
  app.add_option("--protocol", protocol, "Held-out protocol: folds (across observables) or side-swap")
      ->check(CLI::IsMember({"folds", "side-swap"}));
  app.add_flag("--snapshot", snapshot, "Also write residuals.png");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? spine::tools::kExitOk : spine::tools::kExitBadInput;
  }
  return spine::tools::RunTool("spine-discover", [&]() {
    const spine::Patient patient = spine::ReadPatient(patient_dir);
    const spine::SpineModel model =
        spine::BuildSpineModel(patient, spine::LoadStiffnessTable(spine::DefaultStiffnessTablePath()),
                               spine::LoadMorphometryTable(spine::DefaultMorphometryPath()));
    spine::DiscoveryOptions options;
    options.protocol = protocol == "side-swap" ? spine::HoldOutProtocol::kSideSwap
                                               : spine::HoldOutProtocol::kObservableFolds;
    const spine::DiscoveryResult result = spine::DiscoverMissingEffects(model, patient, options);
    spine::OutputDirectory out(out_dir);
    out.WriteFile("result.json", spine::DiscoveryResultToJson(patient.id, result, spine::Version()));
    out.WriteFile("residuals.csv", spine::DiscoveryResidualsCsv(result));
    if (snapshot && result.status == spine::DiscoveryStatus::kCompleted) {
      for (const auto& png : spine::RenderDiscoveryPlots(result)) out.WriteFile(png.file_name, png.png);
    }
    out.Commit();
    std::cerr << "spine-discover: " << patient.id << ": " << result.message << "\n";
    return result.status == spine::DiscoveryStatus::kCompleted ? spine::tools::kExitOk
                                                               : spine::tools::kExitFailure;
  });
}
