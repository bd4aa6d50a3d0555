// spine-batch MANIFEST --out DIR [--jobs N] [--steps bend,personalize] [--shard i/n]
// spine-batch merge --out DIR SUMMARY.json [SUMMARY.json ...]
// Runs a cohort through the pipeline: one process per patient, resumable,
// outputs whole or not at all, group-readable only.
#include <sys/stat.h>

#include <CLI/CLI.hpp>

#include <filesystem>
#include <iostream>
#include <sstream>

#include "core/error.h"
#include "core/version.h"
#include "pipeline/batch_runner.h"
#include "tool_common.h"

namespace {

int Merge(int argc, char** argv) {
  CLI::App app{"Join the summaries of spine-batch shards into one."};
  std::string out_dir;
  std::vector<std::string> inputs;
  app.add_option("--out", out_dir, "Folder for summary.csv and summary.json")->required();
  app.add_option("summaries", inputs, "Shard summary JSON files")->required();
  if (const auto exit_code = spine::tools::ParseCommandLine(app, argc, argv)) return *exit_code;
  return spine::tools::RunTool("spine-batch merge", [&]() {
    std::vector<spine::BatchSummary> shards;
    for (const auto& path : inputs) shards.push_back(spine::ReadBatchSummaryJson(path));
    const spine::BatchSummary merged = spine::MergeBatchSummaries(shards);
    std::filesystem::create_directories(out_dir);
    spine::WriteFileAtomically(out_dir + "/summary.csv", spine::BatchSummaryToCsv(merged));
    spine::WriteFileAtomically(out_dir + "/summary.json", spine::BatchSummaryToJson(merged));
    std::cerr << "spine-batch merge: " << merged.patients.size() << " patients, "
              << merged.Count("failed") << " failed\n";
    return merged.AllSucceeded() ? spine::tools::kExitOk : spine::tools::kExitFailure;
  });
}

}  // namespace

int main(int argc, char** argv) {
  // Patient data: outputs are group-readable only, never world-readable.
  ::umask(027);
  if (argc > 1 && std::string(argv[1]) == "merge") return Merge(argc - 1, argv + 1);
  CLI::App app{
      "Run every patient of a manifest through the libspine pipeline (see docs/batch.md). "
      "Also: spine-batch merge --out DIR SUMMARY.json..."};
  app.set_version_flag("--version", spine::Version());
  std::string manifest_path, steps = "bend,personalize", shard;
  spine::BatchOptions options;
  app.add_option("manifest", manifest_path, "Manifest CSV (patient_id,patient_dir[,trials])")
      ->required();
  app.add_option("--out", options.out_dir, "Output folder")->required();
  app.add_option("--jobs", options.jobs, "Patients processed at once")->check(CLI::Range(1, 256));
  app.add_option(
      "--steps", steps,
      "Comma-separated steps, in order (available: bend, personalize, discover; render = "
      "every step also writes its pictures)");
  app.add_option("--shard", shard,
                 "Process shard i of n (1-based, e.g. 2/8): patients k with k mod n = i-1");
  app.add_flag(
      "--quiet", [&](int64_t) { options.progress = false; }, "No progress lines");
  if (const auto exit_code = spine::tools::ParseCommandLine(app, argc, argv)) return *exit_code;
  return spine::tools::RunTool("spine-batch", [&]() {
    options.steps.clear();
    std::stringstream list(steps);
    for (std::string s; std::getline(list, s, ',');) {
      if (!s.empty()) options.steps.push_back(s);
    }
    if (!shard.empty()) {
      const auto slash = shard.find('/');
      try {
        if (slash == std::string::npos) throw std::invalid_argument(shard);
        options.shard_index = std::stoi(shard.substr(0, slash)) - 1;
        options.shard_count = std::stoi(shard.substr(slash + 1));
      } catch (const std::exception&) {
        throw spine::InputError("--shard", "", "expected i/n, got '" + shard + "'");
      }
    }
    std::string error;
    if (!options.IsValid(&error)) throw spine::InputError("options", "", error);
    const spine::Manifest manifest = spine::ReadManifest(manifest_path);
    const spine::BatchSummary summary = spine::RunBatch(manifest, options);
    std::cerr << "spine-batch: " << summary.Count("done") << " done, " << summary.Count("skipped")
              << " skipped (unchanged), " << summary.Count("failed") << " failed; summary in "
              << options.out_dir << "/" << spine::SummaryFileStem(options) << ".csv\n";
    return summary.AllSucceeded() ? spine::tools::kExitOk : spine::tools::kExitFailure;
  });
}
