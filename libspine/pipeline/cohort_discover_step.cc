#include "pipeline/cohort_discover_step.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <vector>

#include "core/error.h"
#include "core/output_dir.h"
#include "core/version.h"
#include "discovery/effect.h"
#include "io/cohort_discovery_report.h"
#include "model/spine_model.h"
#include "pipeline/manifest.h"
#include "pipeline/steps.h"
#include "rendering/snapshots.h"

namespace spine {

CohortDiscoveryResult RunCohortDiscoverStep(const std::string& manifest_path,
                                            const CohortDiscoveryOptions& options,
                                            const std::string& out_dir, const OutputPolicy& policy,
                                            bool snapshot) {
  const Manifest manifest = ReadManifest(manifest_path);
  std::vector<std::string> read_failures;
  std::vector<StepInputs> inputs;
  std::vector<std::string> paths = {manifest.path};
  inputs.reserve(manifest.entries.size());
  for (const ManifestEntry& e : manifest.entries) {
    try {
      StepInputs in = LoadStepInputs(e.patient_dir);
      if (!in.patient.left_bending || !in.patient.right_bending) {
        read_failures.push_back("patient " + e.patient_id + " (" + manifest.path + " line " +
                                std::to_string(e.line) + "): lacks a bending side");
        continue;
      }
      paths.insert(paths.end(), in.paths.begin(), in.paths.end());
      inputs.push_back(std::move(in));
    } catch (const InputError& error) {
      read_failures.push_back("patient " + e.patient_id + " (" + manifest.path + " line " +
                              std::to_string(e.line) + "): " + error.what());
    }
  }
  if (inputs.size() < 2) {
    std::string why =
        "a cohort search needs at least 2 readable patients with both bending "
        "sides, found " +
        std::to_string(inputs.size());
    if (!read_failures.empty()) why += "; the first left out: " + read_failures.front();
    throw InputError(manifest.path, "patient_dir", why);
  }
  OutputDirectory out(out_dir, policy.WithInputs(paths));
  std::vector<SpineModel> models;
  models.reserve(inputs.size());
  for (const StepInputs& in : inputs)
    models.push_back(BuildSpineModel(in.patient, in.stiffness, in.morphometry));
  std::vector<CohortMember> members;
  for (size_t p = 0; p < inputs.size(); ++p) {
    const StepInputs& in = inputs[p];
    members.push_back(
        {&models[p], &in.patient, [&in](const Patient& patient, const ModelOptions& mo) {
           return BuildSpineModel(patient, in.stiffness, in.morphometry, mo);
         }});
  }
  CohortDiscoveryResult result = DiscoverCohortEffects(members, options);
  result.excluded.insert(result.excluded.begin(), read_failures.begin(), read_failures.end());
  if (!read_failures.empty()) {
    result.message += "; " + std::to_string(read_failures.size()) +
                      " patients of the manifest left out (excluded_patients)";
  }
  const std::string name = std::filesystem::path(manifest.path).stem().string();
  out.WriteFile("cohort.json", CohortDiscoveryResultToJson(name, result, Version()));
  out.WriteFile("candidates.csv", CohortCandidatesCsv(result));
  out.WriteFile("patients.csv", CohortPatientsCsv(result));
  out.WriteFile("residuals.csv", CohortResidualsCsv(result));
  if (snapshot && result.status == CohortDiscoveryStatus::kCompleted) {
    int with_gap = 0;
    for (const CohortPatientGap& g : result.patients) with_gap += g.failed.empty() ? 1 : 0;
    const std::string scope = ", " + std::to_string(with_gap) + " patients";
    const std::string after =
        result.named < 0 ? "no effect named"
        : result.named_by == "own_searches"
            ? "with " + result.candidates[static_cast<size_t>(result.named)].name +
                  " where each patient's own search names it"
            : "with " + result.candidates[static_cast<size_t>(result.named)].name;
    for (const NamedFile& f : RenderResidualPlots(result.residuals, scope, after))
      out.WriteFile(f.file_name, f.bytes);
    const auto library = CandidateEffects();
    for (const CohortCandidate& c : result.candidates) {
      if (!c.fitted || !c.pooled.valid) continue;
      // The patients whose own search names the candidate, and those whose
      // own estimate sits at the candidate's bound (its interval is then
      // not a confidence interval), marked.
      const Effect* effect = FindCandidate(library, c.name);
      std::vector<std::string> labels = result.patient_ids;
      for (size_t p = 0; p < labels.size(); ++p) {
        if (p < result.own_searches.size() && FirstNamedEffect(result.own_searches[p]) == c.name)
          labels[p] += " (named alone)";
        if (effect && p < c.own.size() && std::isfinite(c.own[p])) {
          const double lo = effect->Lower()[0], hi = effect->Upper()[0];
          // A bound is reached to the solvers' resolution of the parameter.
          const double tol = 1e-6 * std::max(1.0, hi - lo);
          if (c.own[p] <= lo + tol || c.own[p] >= hi - tol) labels[p] += " (at bound)";
        }
      }
      for (const NamedFile& f :
           RenderCohortForestPlot(c.parameter_names.front(), labels, c.own, c.own_sd, c.pooled,
                                  c.null_value[0], c.estimate[0], c.sd[0]))
        out.WriteFile("forest_" + c.name + f.file_name.substr(f.file_name.find('.')), f.bytes);
    }
  }
  out.Commit();
  return result;
}

}  // namespace spine
