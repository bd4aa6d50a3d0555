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

/// Writes `contents` to `path` through a temporary file and a rename.
void WriteFileAtomically(const std::string& path, const std::string& contents);

}  // namespace spine
