#pragma once
// spine-batch: every patient of a manifest through the pipeline steps, each
// in its own process (a crash or a bad file costs only that patient), up to
// `jobs` at once, resumable by content hash, outputs whole or not at all.
// See docs/batch.md.

#include <string>

#include <vector>

#include "pipeline/manifest.h"

namespace spine {

/// Steps spine-batch knows, in pipeline order.
std::vector<std::string> KnownBatchSteps();

struct BatchOptions {
  std::string out_dir;
  int jobs = 1;
  std::vector<std::string> steps = {"bend", "personalize"};
  int shard_index = 0;  ///< 0-based
  int shard_count = 1;
  std::string stiffness_path;    ///< empty: the default table
  std::string morphometry_path;  ///< empty: the default table
  bool progress = true;          ///< progress lines on stderr
  bool IsValid(std::string* error) const;
};

struct PatientOutcome {
  std::string patient_id;
  std::string status;  ///< "done", "skipped" (unchanged since a successful run) or "failed"
  std::string failed_step;
  std::string error;
  std::string hash;
  double seconds = 0.0;
};

struct BatchSummary {
  std::vector<PatientOutcome> patients;
  int Count(const std::string& status) const;
  bool AllSucceeded() const { return Count("failed") == 0; }
};

/// Runs the shard of `manifest` selected by options. Writes
/// OUT/patients/<id>/ per patient and the summary files (see
/// SummaryFileStem). @throws std::invalid_argument for invalid options.
BatchSummary RunBatch(const Manifest& manifest, const BatchOptions& options);

/// "summary" or "summary-shard-<i+1>-of-<n>".
std::string SummaryFileStem(const BatchOptions& options);

std::string BatchSummaryToCsv(const BatchSummary& summary);
std::string BatchSummaryToJson(const BatchSummary& summary);
/// Parses BatchSummaryToJson output; throws InputError naming the file.
BatchSummary ReadBatchSummaryJson(const std::string& path);
/// Joins shard summaries (sorted by patient id); throws InputError on a
/// patient present in two shards.
BatchSummary MergeBatchSummaries(const std::vector<BatchSummary>& shards);

/// Reads the shard summaries at `summary_paths`, merges them and writes
/// OUT/summary.csv and OUT/summary.json (each whole or not at all).
/// @throws InputError for an unreadable or malformed summary.
BatchSummary RunBatchMerge(const std::vector<std::string>& summary_paths,
                           const std::string& out_dir);

/// The steps of a comma-separated list ("bend,personalize"), empty items
/// dropped; the names are checked by BatchOptions::IsValid.
std::vector<std::string> ParseStepList(const std::string& text);

/// Sets options->shard_index and shard_count from "i/n" (1-based i).
/// @throws InputError (field --shard) if `text` is not of that form.
void ParseShard(const std::string& text, BatchOptions* options);

}  // namespace spine
