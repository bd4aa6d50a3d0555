#pragma once
// spine-batch: every patient of a manifest through the pipeline steps, each
// in its own process (a crash or a bad file costs only that patient), up to
// `jobs` at once, resumable by content hash, outputs whole or not at all.
// Shards of one manifest may run at once on one output folder, from any
// number of machines: staging names carry host and process id, a lock per
// shard and per patient keeps runs from interleaving. See docs/batch.md.

#include <map>
#include <string>
#include <vector>

#include "pipeline/manifest.h"

namespace spine {

/// Steps spine-batch knows, in pipeline order.
std::vector<std::string> KnownBatchSteps();
/// The steps run when none are given: bend, personalize, avatar, ik, score
/// (each skipped with its reason where a patient lacks its data).
std::vector<std::string> DefaultBatchSteps();

struct BatchOptions {
  std::string out_dir;
  int jobs = 1;
  /// Run in pipeline order (KnownBatchSteps) whatever the order given.
  std::vector<std::string> steps = DefaultBatchSteps();
  int shard_index = 0;  ///< 0-based
  int shard_count = 1;
  std::string stiffness_path;    ///< empty: the default table
  std::string morphometry_path;  ///< empty: the default table
  bool progress = true;          ///< progress lines on stderr
  /// Also write into an out_dir that is not spine-batch's (docs/outputs.md).
  bool overwrite = false;
  /// After the patients, the cohort search over the whole manifest
  /// (RunCohortDiscoverStep, as spine-discover --cohort) into
  /// OUT/cohort_discovery, with its charts. Unsharded runs only: with
  /// shards, a final task runs spine-discover --cohort once every shard is
  /// done (scripts/slurm/spine_cohort_discover.sbatch).
  bool cohort_discover = false;
  bool IsValid(std::string* error) const;
};

struct PatientOutcome {
  std::string patient_id;
  std::string status;  ///< "done", "skipped" (unchanged since a successful run) or "failed"
  std::string failed_step;
  std::string error;
  std::string hash;
  double seconds = 0.0;
  /// Steps skipped for want of data, "step: reason".
  std::vector<std::string> skipped_steps;
  /// Wall time of each step that ran, s.
  std::map<std::string, double> step_seconds;
  /// The chain's numbers and texts (PatientChainResult).
  std::map<std::string, double> numbers;
  std::map<std::string, std::string> labels;
};

struct BatchSummary {
  std::vector<PatientOutcome> patients;
  int shard_index = 0;  ///< 0-based: the summary covers shard shard_index + 1 of shard_count
  int shard_count = 1;
  /// A merge of an incomplete set of shards: the shards missing (1-based).
  std::vector<int> missing_shards;
  /// The cohort step (BatchOptions::cohort_discover): "" if not run, else
  /// "completed", "failed" or another CohortDiscoveryStatusName, and its
  /// message (or the error that stopped it).
  std::string cohort_discovery_status;
  std::string cohort_discovery_message;
  int Count(const std::string& status) const;
  bool AllSucceeded() const {
    return Count("failed") == 0 &&
           (cohort_discovery_status.empty() || cohort_discovery_status == "completed");
  }
};

/// Runs the shard of `manifest` selected by options. Writes
/// OUT/patients/<id>/ per patient and the summary files (see
/// SummaryFileStem). @throws std::invalid_argument for invalid options;
/// InputError if OUT may not be written (docs/outputs.md: it holds
/// anything but a spine-batch output without options.overwrite, or holds,
/// equals or lies inside an input), or if another run of the same shard
/// holds OUT's shard lock (naming the lock file and its holder).
BatchSummary RunBatch(const Manifest& manifest, const BatchOptions& options);

/// "summary" or "summary-shard-<i+1>-of-<n>".
std::string SummaryFileStem(const BatchOptions& options);

std::string BatchSummaryToCsv(const BatchSummary& summary);
std::string BatchSummaryToJson(const BatchSummary& summary);
/// Parses BatchSummaryToJson output; throws InputError naming the file. A
/// summary without a "shard" field takes its shard from a file name
/// summary-shard-I-of-N.json, else is shard 1 of 1.
BatchSummary ReadBatchSummaryJson(const std::string& path);
/// Joins shard summaries (sorted by patient id); throws InputError on a
/// patient present in two shards.
BatchSummary MergeBatchSummaries(const std::vector<BatchSummary>& shards);

struct BatchMergeOptions {
  /// Merge even when some shards of the split are missing (they are listed
  /// in the merged summary's missing_shards).
  bool allow_incomplete = false;
  /// Replace existing summary files in a folder that is not spine-batch's.
  bool overwrite = false;
};

/// Reads the shard summaries at `summary_paths`, checks that they are every
/// shard 1..n of one n, each once (missing ones allowed with
/// allow_incomplete), merges them and writes OUT/summary.csv and
/// OUT/summary.json (each whole or not at all; OUT created if missing).
/// @throws InputError for an unreadable or malformed summary, an
/// incomplete or inconsistent set of shards, or an output that may not be
/// written (docs/outputs.md).
BatchSummary RunBatchMerge(const std::vector<std::string>& summary_paths,
                           const std::string& out_dir, const BatchMergeOptions& options = {});

/// The steps of a comma-separated list ("bend,personalize"), empty items
/// dropped; the names are checked by BatchOptions::IsValid.
std::vector<std::string> ParseStepList(const std::string& text);

/// Sets options->shard_index and shard_count from "i/n": 1 <= i <= n,
/// decimal digits only, nothing before, between or after.
/// @throws InputError (--shard) naming the text otherwise.
void ParseShard(const std::string& text, BatchOptions* options);

}  // namespace spine
