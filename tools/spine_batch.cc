// spine-batch MANIFEST --out DIR [--jobs N] [--steps bend,personalize,...] [--shard i/n]
// spine-batch merge --out DIR [--allow-incomplete] SUMMARY.json [SUMMARY.json ...]
// Runs a cohort through the pipeline: one process per patient, resumable,
// outputs whole or not at all, group-readable only.
#include <sys/stat.h>

#include <CLI/CLI.hpp>

#include <iostream>

#include "core/error.h"
#include "core/version.h"
#include "pipeline/batch_runner.h"
#include "tool_common.h"

namespace {

std::string Join(const std::vector<std::string>& items) {
  std::string s;
  for (const std::string& i : items) s += (s.empty() ? "" : ",") + i;
  return s;
}

int Merge(int argc, char** argv) {
  CLI::App app{"Join the summaries of spine-batch shards into one."};
  std::string out_dir;
  std::vector<std::string> inputs;
  spine::BatchMergeOptions options;
  app.add_option("--out", out_dir, "Folder for summary.csv and summary.json")->required();
  app.add_option("summaries", inputs, "Shard summary JSON files: every shard 1..n of n, once")
      ->required();
  app.add_flag("--allow-incomplete", options.allow_incomplete,
               "Merge even when shards are missing (listed in summary.json's missing_shards)");
  spine::tools::AddOverwriteFlag(app, &options.overwrite);
  if (const auto exit_code = spine::tools::ParseCommandLine(app, argc, argv)) return *exit_code;
  return spine::tools::RunTool("spine-batch merge", [&]() {
    const spine::BatchSummary merged = spine::RunBatchMerge(inputs, out_dir, options);
    std::cerr << "spine-batch merge: " << merged.patients.size() << " patients, "
              << merged.Count("failed") << " failed; cohort table in " << out_dir << "/cohort.md\n";
    return merged.AllSucceeded() ? spine::tools::kExitOk : spine::tools::kExitFailure;
  });
}

}  // namespace

int main(int argc, char** argv) {
  ::umask(027);  // patient data: outputs are group-readable only, never world-readable
  if (argc > 1 && std::string(argv[1]) == "merge") return Merge(argc - 1, argv + 1);
  CLI::App app{
      "Run every patient of a manifest through the libspine pipeline (see docs/batch.md). "
      "Also: spine-batch merge --out DIR SUMMARY.json..."};
  spine::BatchOptions options;
  std::string manifest_path, steps = Join(options.steps), shard;
  app.add_option("manifest", manifest_path, "Manifest CSV (patient_id,patient_dir[,trials])")
      ->required();
  app.add_option("--out", options.out_dir, "Output folder")->required();
  app.add_option("--jobs", options.jobs, "Patients processed at once")->check(CLI::Range(1, 256));
  app.add_option("--steps", steps,
                 "Comma-separated steps, run in pipeline order (available: " +
                     Join(spine::KnownBatchSteps()) + "; default " + steps +
                     "; render = every step also writes its pictures). A step a patient has no "
                     "data for is skipped with the reason in summary.csv");
  app.add_option("--shard", shard,
                 "Process shard i of n (1-based, e.g. 2/8): patients k with k mod n = i-1");
  app.add_flag("--cohort-discover", options.cohort_discover,
               "After the patients, search the whole cohort for the missing effect "
               "(spine-discover --cohort) into OUT/cohort_discovery; unsharded runs only");
  app.add_flag(
      "--quiet", [&](int64_t) { options.progress = false; }, "No progress lines");
  spine::tools::AddOverwriteFlag(app, &options.overwrite);
  if (const auto exit_code = spine::tools::ParseCommandLine(app, argc, argv)) return *exit_code;
  return spine::tools::RunTool("spine-batch", [&]() {
    options.steps = spine::ParseStepList(steps);
    if (!shard.empty()) spine::ParseShard(shard, &options);
    std::string error;
    if (!options.IsValid(&error)) throw spine::InputError("options", "", error);
    const spine::BatchSummary summary =
        spine::RunBatch(spine::ReadManifest(manifest_path), options);
    std::cerr << "spine-batch: " << summary.Count("done") << " done, " << summary.Count("skipped")
              << " skipped (unchanged), " << summary.Count("failed") << " failed; summary in "
              << options.out_dir << "/" << spine::SummaryFileStem(options) << ".csv";
    if (options.shard_count == 1)
      std::cerr << ", cohort table in " << options.out_dir << "/cohort.md";
    std::cerr << "\n";
    if (!summary.cohort_discovery_status.empty()) {
      std::cerr << "spine-batch: cohort search " << summary.cohort_discovery_status << " ("
                << options.out_dir << "/cohort_discovery): " << summary.cohort_discovery_message
                << "\n";
    }
    return summary.AllSucceeded() ? spine::tools::kExitOk : spine::tools::kExitFailure;
  });
}
