// spine-phantom example --out DIR
// Writes synthetic patients in the documented patient format.
#include <CLI/CLI.hpp>

#include <iostream>

#include "io/output_dir.h"
#include "io/patient_json.h"
#include "io/tables.h"
#include "phantom/example_patient.h"
#include "tool_common.h"
#include "version.h"

int main(int argc, char** argv) {
  CLI::App app{"Synthetic scoliotic patients in the libspine patient format."};
  app.set_version_flag("--version", spine::Version());
  app.require_subcommand(1);
  std::string out_dir;
  CLI::App* example = app.add_subcommand("example", "The bundled example patient (Table 2 means, RT-LL)");
  example->add_option("--out", out_dir, "Patient folder to write")->required();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? spine::tools::kExitOk : spine::tools::kExitBadInput;
  }
  return spine::tools::RunTool("spine-phantom", [&]() {
    const spine::Patient patient =
        spine::MakeExamplePatient(spine::LoadMorphometryTable(spine::DefaultMorphometryPath()));
    spine::OutputDirectory out(out_dir);
    out.WriteFile("patient.json", spine::PatientToJson(patient));
    out.Commit();
    return spine::tools::kExitOk;
  });
}
