// spine-phantom patient --seed S [--effect NAME ...] --out DIR
// spine-phantom cohort --n N --seed S --out DIR
// spine-phantom example --out DIR
// Writes synthetic patients in the documented patient format, each with a
// separate truth/ folder that no fitting tool reads.
#include <CLI/CLI.hpp>

#include <filesystem>
#include <iostream>
#include <sstream>

#include "core/error.h"
#include "core/output_dir.h"
#include "core/units.h"
#include "core/version.h"
#include "io/patient_json.h"
#include "io/phantom_json.h"
#include "io/phantom_scan_json.h"
#include "io/tables.h"
#include "mesh/mesh_io.h"
#include "mesh/vertebra_template.h"
#include "phantom/example_patient.h"
#include "phantom/marker_protocol.h"
#include "phantom/marker_trial.h"
#include "phantom/phantom_patient.h"
#include "tool_common.h"

namespace {

// Adds the surface scan, the radio-opaque markers and a lateral-bending
// marker trial to a phantom's folder (docs/phantom.md).
std::function<void(const std::string&)> WithScan(const spine::Phantom& phantom,
                                                 const spine::MorphometryTable& morphometry) {
  return [&phantom, &morphometry](const std::string& dir) {
    const spine::PhantomScan scan = spine::MakePhantomScan(phantom, morphometry);
    const spine::PhantomMarkerTrial trial = spine::MakeLateralBendingTrial(phantom, scan);
    spine::WritePhantomScan(scan, trial, phantom.patient.id, dir, spine::Version());
  };
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Synthetic scoliotic patients with a hidden truth, in the libspine patient format."};
  app.set_version_flag("--version", spine::Version());
  app.require_subcommand(1);
  std::string out_dir;
  uint64_t seed = 1;
  int count = 10;
  std::vector<std::string> effects;
  CLI::App* patient = app.add_subcommand("patient", "One phantom patient");
  patient->add_option("--seed", seed, "Random seed (same seed, same bytes)");
  patient->add_option("--effect", effects, "Hidden effect(s) in the truth")
      ->check(CLI::IsMember({"preload_stiffening", "apex_concentration", "sagittal_stiffness",
                             "mobile_pelvis", "scapular_marker_sliding", "nonlinear_spring"}));
  std::string id;
  patient->add_option("--id", id, "Patient id (default phantom-SEED)");
  patient->add_option("--out", out_dir, "Patient folder to write")->required();
  CLI::App* cohort = app.add_subcommand("cohort", "N patients following Table 2 of Petit 2004");
  cohort->add_option("--n", count, "Number of patients")->check(CLI::Range(1, 100000));
  cohort->add_option("--seed", seed, "Seed of the first patient (patient i uses seed + i)");
  cohort->add_option("--out", out_dir, "Cohort folder to write")->required();
  CLI::App* templates = app.add_subcommand(
      "templates",
      "Template meshes of T1..L5 (each in its vertebral frame) and of the example pelvis, mm");
  double spacing_mm = 2.0;
  templates->add_option("--out", out_dir, "Folder to write (T1.stl .. L5.stl, pelvis.stl)")
      ->required();
  templates->add_option("--spacing", spacing_mm, "Sampling step of the implicit surface, mm")
      ->check(CLI::Range(0.5, 5.0));
  CLI::App* example =
      app.add_subcommand("example", "The deterministic Table 2 means patient (no truth)");
  example->add_option("--out", out_dir, "Patient folder to write")->required();
  if (const auto exit_code = spine::tools::ParseCommandLine(app, argc, argv)) return *exit_code;
  return spine::tools::RunTool("spine-phantom", [&]() {
    const spine::StiffnessTable stiffness =
        spine::LoadStiffnessTable(spine::DefaultStiffnessTablePath());
    const spine::MorphometryTable morphometry =
        spine::LoadMorphometryTable(spine::DefaultMorphometryPath());
    if (templates->parsed()) {
      spine::OutputDirectory out(out_dir);
      spine::TemplateMeshOptions mesh_options;
      mesh_options.grid_spacing_m = spine::units::MmToM(spacing_mm);
      for (spine::Level v = 0; v < spine::kNumVertebrae; ++v) {
        const spine::TriangleMesh mesh =
            spine::GenerateVertebraTemplate(v, morphometry[v], mesh_options);
        spine::WriteMesh(mesh, out.PathOf(spine::LevelName(v) + ".stl"),
                         spine::MeshFileFormat::kStlBinary, 1e-3);
      }
      spine::PelvisTemplateOptions pelvis_options;
      pelvis_options.grid_spacing_m = 2.0 * mesh_options.grid_spacing_m;
      const spine::TriangleMesh pelvis = spine::GeneratePelvisTemplate(
          spine::MakeExamplePatient(morphometry).pelvis, pelvis_options);
      spine::WriteMesh(pelvis, out.PathOf("pelvis.stl"), spine::MeshFileFormat::kStlBinary, 1e-3);
      out.Commit();
      return spine::tools::kExitOk;
    }
    if (example->parsed()) {
      spine::OutputDirectory out(out_dir);
      out.WriteFile("patient.json", spine::PatientToJson(spine::MakeExamplePatient(morphometry)));
      out.Commit();
      return spine::tools::kExitOk;
    }
    spine::PhantomOptions options;
    for (const std::string& name : effects)
      options.effects.push_back(*spine::ParseHiddenEffect(name));
    if (patient->parsed()) {
      options.seed = seed;
      spine::Phantom phantom = spine::MakePhantom(options, stiffness, morphometry);
      if (!id.empty()) phantom.patient.id = phantom.truth.exact_patient.id = id;
      spine::WritePhantom(phantom, out_dir, spine::Version(), WithScan(phantom, morphometry));
      return spine::tools::kExitOk;
    }
    // Cohort: every patient in its own folder, a manifest, failures reported.
    spine::OutputDirectory out(out_dir);
    std::ostringstream manifest;
    manifest << "patient_id,patient_dir,seed\n";
    int failed = 0;
    for (int i = 0; i < count; ++i) {
      options.seed = seed + static_cast<uint64_t>(i);
      try {
        const spine::Phantom phantom = spine::MakePhantom(options, stiffness, morphometry);
        spine::WritePhantom(phantom, out.PathOf(phantom.patient.id), spine::Version(),
                            WithScan(phantom, morphometry));
        manifest << phantom.patient.id << ',' << phantom.patient.id << ',' << options.seed << '\n';
      } catch (const std::runtime_error& e) {
        ++failed;
        std::cerr << "spine-phantom: seed " << options.seed << " skipped: " << e.what() << "\n";
      }
    }
    out.WriteFile("manifest.csv", manifest.str());
    out.Commit();
    std::cerr << "spine-phantom: " << (count - failed) << " patients written, " << failed
              << " failed\n";
    return failed == 0 ? spine::tools::kExitOk : spine::tools::kExitFailure;
  });
}
