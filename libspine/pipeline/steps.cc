#include "pipeline/steps.h"

#include <cmath>
#include <filesystem>

#include "core/error.h"
#include "core/output_dir.h"
#include "core/units.h"
#include "core/version.h"
#include "discovery/all_observables_fit.h"
#include "io/bending_report_json.h"
#include "io/discovery_report.h"
#include "io/patient_json.h"
#include "io/personalisation_report.h"
#include "io/sensitivity_report.h"
#include "io/tables.h"
#include "personalisation/sensitivity_study.h"
#include "rendering/snapshots.h"

namespace spine {

namespace fs = std::filesystem;

StepInputs LoadStepInputs(const std::string& patient_dir, const std::string& stiffness_path,
                          const std::string& morphometry_path) {
  StepInputs inputs;
  const std::string stiffness =
      stiffness_path.empty() ? DefaultStiffnessTablePath() : stiffness_path;
  const std::string morphometry =
      morphometry_path.empty() ? DefaultMorphometryPath() : morphometry_path;
  inputs.patient = ReadPatient(patient_dir);
  inputs.stiffness = LoadStiffnessTable(stiffness);
  inputs.morphometry = LoadMorphometryTable(morphometry);
  inputs.paths = {patient_dir, stiffness, morphometry};
  return inputs;
}

void AddPersonalisedModel(const std::string& path, StepInputs* inputs) {
  PersonalisedModel m = ReadPersonalisedModel(path);
  if (m.patient_id != inputs->patient.id) {
    throw InputError(
        m.file, "patient_id",
        "a personalisation of patient '" + m.patient_id + "', not of '" + inputs->patient.id + "'");
  }
  inputs->paths.push_back(m.file);
  inputs->personalised = std::move(m);
}

BendingReport RunBendStep(const StepInputs& in, Side side, std::optional<double> amplitude_rad,
                          const std::string& out_dir, const OutputPolicy& policy, bool snapshot) {
  if (amplitude_rad && !(std::abs(*amplitude_rad) <= kMaxBendingAmplitude_rad)) {
    throw InputError(
        "--amplitude", units::FormatDegrees(*amplitude_rad) + " degrees",
        "must be within +-" + units::FormatDegrees(kMaxBendingAmplitude_rad) + " degrees");
  }
  OutputDirectory out(out_dir, policy.WithInputs(in.paths));
  const double target = amplitude_rad ? *amplitude_rad : MeasuredAmplitude(in.patient, side);
  ModelOptions model_options;
  BendModelSource source;
  if (in.personalised) {
    model_options.factors = in.personalised->factors;
    source.kind = "personalised";
    source.protocol = in.personalised->protocol;
    source.factors = in.personalised->factors;
    source.personalisation = fs::absolute(in.personalised->file)
                                 .lexically_normal()
                                 .lexically_relative(fs::absolute(out_dir).lexically_normal())
                                 .string();
  }
  const SpineModel model = BuildSpineModel(in.patient, in.stiffness, in.morphometry, model_options);
  LateralBendingSimulator simulator(model);
  const BendingReport report = SimulateBending(model, simulator, in.patient, side, target);
  out.WriteFile("result.json", BendingReportToJson(model, report, Version(), source));
  out.WriteFile("poses.csv", BendingPosesToCsv(model, report));
  if (snapshot) {
    for (const NamedFile& png :
         RenderBendSnapshots(BendSnapshotSceneOf(model, report, in.patient.id), in.morphometry))
      out.WriteFile(png.file_name, png.bytes);
  }
  out.Commit();
  return report;
}

PersonalisationResult RunPersonalizeStep(const StepInputs& in,
                                         const PersonalisationOptions& options,
                                         int sensitivity_runs, uint64_t sensitivity_seed,
                                         const std::string& out_dir, const OutputPolicy& policy,
                                         bool snapshot) {
  OutputDirectory out(out_dir, policy.WithInputs(in.paths));
  const SpineModel model = BuildSpineModel(in.patient, in.stiffness, in.morphometry);
  PersonalisationOptions with_geometry = options;
  // The model's geometry error joins the uncertainty: models rebuilt from
  // perturbed reconstructions with the same tables.
  if (!with_geometry.rebuild_model) {
    with_geometry.rebuild_model = [&in](const Patient& p, const ModelOptions& mo) {
      return BuildSpineModel(p, in.stiffness, in.morphometry, mo);
    };
  }
  const PersonalisationResult result =
      options.protocol == PersonalisationProtocol::kAllObservables
          ? PersonaliseFromAllObservables(in.patient, with_geometry.rebuild_model, with_geometry)
          : PersonaliseStiffness(model, in.patient, with_geometry);
  out.WriteFile("result.json", PersonalisationResultToJson(model, result, Version()));
  out.WriteFile("segments.csv", PersonalisationSegmentsCsv(result));
  out.WriteFile("ferguson.csv", PersonalisationFergusonCsv(result));
  if (sensitivity_runs > 0) {
    SensitivityOptions so;
    so.runs = sensitivity_runs;
    so.seed = sensitivity_seed;
    so.personalisation = options;
    const SensitivityResult sensitivity =
        RunSensitivityStudy(in.patient, in.stiffness, in.morphometry, so);
    out.WriteFile("sensitivity.json", SensitivityResultToJson(sensitivity, so));
  }
  if (snapshot) {
    for (const NamedFile& png : RenderPersonalisationPlots(result))
      out.WriteFile(png.file_name, png.bytes);
  }
  out.Commit();
  return result;
}

DiscoveryResult RunDiscoverStep(const StepInputs& in, const DiscoveryOptions& options,
                                const std::string& out_dir, const OutputPolicy& policy,
                                bool snapshot) {
  OutputDirectory out(out_dir, policy.WithInputs(in.paths));
  const DiscoveryResult result = DiscoverMissingEffects(
      in.patient,
      [&](const Patient& p, const ModelOptions& mo) {
        return BuildSpineModel(p, in.stiffness, in.morphometry, mo);
      },
      options);
  out.WriteFile("result.json", DiscoveryResultToJson(in.patient.id, result, Version()));
  out.WriteFile("residuals.csv", DiscoveryResidualsCsv(result));
  if (snapshot && result.status == DiscoveryStatus::kCompleted) {
    for (const NamedFile& png : RenderDiscoveryPlots(result))
      out.WriteFile(png.file_name, png.bytes);
  }
  out.Commit();
  return result;
}

}  // namespace spine
