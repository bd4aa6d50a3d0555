#include "pipeline/batch_runner.h"

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "io/internal/json_reader.h"
#include "io/internal/result_envelope.h"

#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/file_lock.h"
#include "core/output_dir.h"
#include "core/provenance.h"
#include "core/staging.h"
#include "core/version.h"
#include "io/patient_json.h"
#include "io/tables.h"
#include "pipeline/cohort_discover_step.h"
#include "pipeline/cohort_report.h"
#include "pipeline/content_hash.h"
#include "pipeline/patient_chain.h"

namespace spine {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr const char* kStatusFile = "status.json";
/// The tool named in the output folder's marker (the merge is part of it).
constexpr const char* kBatchTool = "spine-batch";
/// Exit code of a patient's process that found the patient already done by
/// another run (with the same content hash) once it held the patient's lock.
constexpr int kExitSkipped = 3;

std::string PatientsDir(const BatchOptions& o) {
  return (fs::path(o.out_dir) / "patients").string();
}

std::string PatientOutputDir(const BatchOptions& o, const std::string& id) {
  return (fs::path(PatientsDir(o)) / id).string();
}

// Held by the process working on the patient (patient ids never start with
// '.', so this never names a patient folder).
std::string PatientLockPath(const BatchOptions& o, const std::string& id) {
  return (fs::path(PatientsDir(o)) / ("." + id + ".lock")).string();
}

std::string ShardLockPath(const BatchOptions& o) {
  return (fs::path(o.out_dir) /
          (std::string(kBookkeepingPrefix) + "shard-" + std::to_string(o.shard_index + 1) + "-of-" +
           std::to_string(o.shard_count) + ".lock"))
      .string();
}

// What a patient's steps read.
std::vector<std::string> PatientInputs(const ManifestEntry& e, const std::string& stiffness,
                                       const std::string& morphometry) {
  std::vector<std::string> inputs = {e.patient_dir, stiffness, morphometry};
  const std::vector<std::string> trials = FindPatientTrials(e.patient_dir, e.trials);
  inputs.insert(inputs.end(), trials.begin(), trials.end());
  const std::vector<std::string> frame_files = PatientTrialFrameFiles(e.patient_dir);
  inputs.insert(inputs.end(), frame_files.begin(), frame_files.end());
  return inputs;
}

// `steps` in pipeline order, each once.
std::vector<std::string> InPipelineOrder(const std::vector<std::string>& steps) {
  std::vector<std::string> ordered;
  for (const std::string& s : KnownBatchSteps()) {
    if (std::find(steps.begin(), steps.end(), s) != steps.end()) ordered.push_back(s);
  }
  return ordered;
}

std::string JoinSteps(const std::vector<std::string>& steps) {
  std::string s;
  for (const auto& step : steps) s += (s.empty() ? "" : ",") + step;
  return s;
}

std::string HashOf(const ManifestEntry& e, const BatchOptions& o, const std::string& stiffness,
                   const std::string& morphometry) {
  ContentHash h;
  h.Add(Version());
  h.Add(JoinSteps(o.steps));
  h.AddFile((fs::path(e.patient_dir) / "patient.json").string());
  // Read by ReadPatient beside patient.json when present (docs/formats.md).
  h.AddFile((fs::path(e.patient_dir) / "scan" / "markers.json").string());
  h.AddFile((fs::path(e.patient_dir) / "scan" / "back_surface_S.ply").string());
  for (const char* side : {"left", "right"}) {
    for (const char* file : {"_reconstruction.csv", "_xray_markers.csv"}) {
      h.AddFile((fs::path(e.patient_dir) / "bending" / (std::string(side) + file)).string());
    }
  }
  for (const auto& trial : FindPatientTrials(e.patient_dir, e.trials)) {
    h.Add(fs::path(trial).filename().string());
    h.AddFile(trial);
  }
  for (const auto& file : PatientTrialFrameFiles(e.patient_dir)) {
    h.Add(fs::path(file).filename().string());
    h.AddFile(file);
  }
  h.AddFile(stiffness);
  h.AddFile(morphometry);
  return h.Hex();
}

// A summary cell: 6 significant digits (the numbers' own precision is far
// less), integers as integers.
std::string FormatSummaryNumber(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}

// The chain's details of an outcome as status.json and summary.json hold
// them (`at`: the object's place in the file, for messages).
json OutcomeDetailsToJson(const PatientOutcome& o) {
  json numbers = json::object(), labels = json::object(), steps = json::object();
  for (const auto& [k, v] : o.numbers) numbers[k] = v;
  for (const auto& [k, v] : o.labels) labels[k] = v;
  for (const auto& [k, v] : o.step_seconds) steps[k] = v;
  return {{"skipped_steps", o.skipped_steps},
          {"step_seconds", steps},
          {"numbers", numbers},
          {"labels", labels}};
}

void ReadOutcomeDetails(const json& doc, const JsonReader& rd, const std::string& at,
                        PatientOutcome* o) {
  const std::string prefix = at.empty() ? "" : at + ".";
  if (doc.contains("skipped_steps")) {
    const json& a = rd.Array(doc["skipped_steps"], prefix + "skipped_steps");
    for (size_t i = 0; i < a.size(); ++i)
      o->skipped_steps.push_back(
          rd.String(a[i], prefix + "skipped_steps[" + std::to_string(i) + "]"));
  }
  auto numbers = [&](const char* key, std::map<std::string, double>* out) {
    if (!doc.contains(key)) return;
    const json& obj = rd.Object(doc[key], prefix + key);
    for (auto it = obj.begin(); it != obj.end(); ++it)
      (*out)[it.key()] = rd.Number(it.value(), prefix + key + "." + it.key());
  };
  numbers("numbers", &o->numbers);
  numbers("step_seconds", &o->step_seconds);
  if (doc.contains("labels")) {
    const json& obj = rd.Object(doc["labels"], prefix + "labels");
    for (auto it = obj.begin(); it != obj.end(); ++it)
      o->labels[it.key()] = rd.String(it.value(), prefix + "labels." + it.key());
  }
}

// The outcome recorded by a previous run, if any (none if unreadable).
std::optional<PatientOutcome> ReadStatus(const std::string& dir) {
  const std::string file = (fs::path(dir) / kStatusFile).string();
  try {
    const json doc = ParseJsonFile(file);
    const JsonReader rd(file);
    auto text = [&](const char* key) { return rd.String(rd.Child(doc, key, ""), key); };
    PatientOutcome o;
    o.patient_id = text("patient_id");
    o.status = text("status");
    if (doc.contains("failed_step")) o.failed_step = text("failed_step");
    if (doc.contains("error")) o.error = text("error");
    o.hash = text("hash");
    if (doc.contains("seconds")) o.seconds = rd.Number(doc["seconds"], "seconds");
    ReadOutcomeDetails(doc, rd, "", &o);
    return o;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// Runs every step of one patient into its output folder (in a child
// process), holding the patient's lock. Returns the outcome ("skipped" when
// another run finished the patient meanwhile); never throws.
PatientOutcome ProcessPatient(const ManifestEntry& e, const BatchOptions& o,
                              const std::string& hash, const std::string& stiffness_path,
                              const std::string& morphometry_path) {
  const auto t0 = Clock::now();
  PatientOutcome outcome;
  outcome.patient_id = e.patient_id;
  outcome.hash = hash;
  std::ostringstream log;
  log << "patient " << e.patient_id << ": steps " << JoinSteps(o.steps) << ", libspine "
      << Version() << "\n";
  try {
    const FileLock lock = FileLock::Acquire(PatientLockPath(o, e.patient_id));
    const auto previous = ReadStatus(PatientOutputDir(o, e.patient_id));
    if (previous && previous->status == "done" && previous->hash == hash) {
      outcome = *previous;
      outcome.status = "skipped";
      return outcome;
    }
    // The patient folder lies in the batch's own output folder (checked at
    // the start): a previous one is replaced. The step folders are nested
    // in its staging, which is never re-created if it vanishes.
    OutputPolicy policy;
    policy.tool = kBatchTool;
    policy.overwrite = true;
    policy.inputs = PatientInputs(e, stiffness_path, morphometry_path);
    policy.marker = false;
    policy.create_parents = false;
    OutputDirectory out(PatientOutputDir(o, e.patient_id), policy);
    const OutputPolicy step_policy = policy.Nested();
    std::string step = "read";
    try {
      PatientChainOptions chain;
      chain.steps = InPipelineOrder(o.steps);
      chain.stiffness_path = stiffness_path;
      chain.morphometry_path = morphometry_path;
      chain.trials = FindPatientTrials(e.patient_dir, e.trials);
      chain.trial_frame = FindPatientTrialFrame(e.patient_dir);
      // The "render" step asks every other step for its pictures.
      chain.snapshot = std::find(o.steps.begin(), o.steps.end(), "render") != o.steps.end();
      const PatientChainResult r =
          RunPatientChain(e.patient_dir, chain, out, step_policy, log, &step);
      for (const ChainStepRecord& rec : r.steps) {
        if (rec.skipped) {
          outcome.skipped_steps.push_back(rec.step + ": " + rec.reason);
          log << rec.step << ": skipped: " << rec.reason << "\n";
        } else {
          outcome.step_seconds[rec.step] = rec.seconds;
        }
      }
      outcome.numbers = r.numbers;
      outcome.labels = r.labels;
      outcome.status = "done";
    } catch (const std::exception& ex) {
      outcome.status = "failed";
      outcome.failed_step = step;
      outcome.error = ex.what();
      log << "FAILED in step " << step << ": " << ex.what() << "\n";
    }
    outcome.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    out.WriteFile("log.txt", log.str());
    const json status = {{"format", "libspine-batch-patient-status"},
                         {"patient_id", outcome.patient_id},
                         {"status", outcome.status},
                         {"failed_step", outcome.failed_step},
                         {"error", outcome.error},
                         {"hash", outcome.hash},
                         {"seconds", outcome.seconds},
                         {"program_version", Version()}};
    json full = status;
    full.update(OutcomeDetailsToJson(outcome));
    out.WriteFile(kStatusFile, full.dump(2) + "\n");
    out.Commit();
  } catch (const std::exception& ex) {
    outcome.status = "failed";
    outcome.failed_step = "write";
    outcome.error = ex.what();
  }
  return outcome;
}

// The batch's hold on its output folder: the shard's lock, held for the
// whole run, then the marker. A refused run writes nothing: the folder and
// the lock file exist already.
std::unique_ptr<FileLock> OpenBatchFolder(const BatchOptions& o, const OutputPolicy& policy) {
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) throw InputError(o.out_dir, policy.flag, "cannot create the folder: " + ec.message());
  std::string holder;
  std::unique_ptr<FileLock> lock = FileLock::TryAcquire(ShardLockPath(o), &holder);
  if (!lock) {
    throw InputError(ShardLockPath(o), policy.flag,
                     "another spine-batch run of shard " + std::to_string(o.shard_index + 1) + "/" +
                         std::to_string(o.shard_count) + " on " + o.out_dir + " holds this lock (" +
                         holder +
                         "); it writes the same patients and summary: wait for it to finish, "
                         "or give another --out");
  }
  std::optional<OutputMarker> marker;
  try {
    marker = ReadOutputMarker(o.out_dir);
  } catch (const InputError&) {
    // Accepted by CheckOutputFolder only with --overwrite: replaced below.
  }
  if (!marker || marker->tool != kBatchTool) {
    WriteFileAtomically((fs::path(o.out_dir) / kOutputMarkerFile).string(),
                        OutputMarkerToJson(MakeOutputMarker(kBatchTool)));
  }
  return lock;
}

}  // namespace

std::vector<std::string> KnownBatchSteps() { return PatientChainSteps(); }

std::vector<std::string> DefaultBatchSteps() {
  return {"bend", "personalize", "avatar", "ik", "score"};
}

bool BatchOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (out_dir.empty()) return fail("out_dir is empty");
  if (jobs < 1 || jobs > 256) return fail("jobs must be in 1..256, got " + std::to_string(jobs));
  if (shard_count < 1 || shard_index < 0 || shard_index >= shard_count) {
    return fail("shard must be i/n with 1 <= i <= n, got " + std::to_string(shard_index + 1) + "/" +
                std::to_string(shard_count));
  }
  if (steps.empty()) return fail("no steps");
  if (cohort_discover && shard_count > 1)
    return fail(
        "the cohort step needs the whole manifest: run spine-discover --cohort after the "
        "shards");
  const auto known = KnownBatchSteps();
  for (const auto& s : steps) {
    if (std::find(known.begin(), known.end(), s) == known.end()) {
      return fail("unknown or unavailable step '" + s + "' (available: " + JoinSteps(known) + ")");
    }
  }
  return true;
}

int BatchSummary::Count(const std::string& status) const {
  return static_cast<int>(
      std::count_if(patients.begin(), patients.end(),
                    [&](const PatientOutcome& p) { return p.status == status; }));
}

std::string SummaryFileStem(const BatchOptions& o) {
  if (o.shard_count == 1) return "summary";
  return "summary-shard-" + std::to_string(o.shard_index + 1) + "-of-" +
         std::to_string(o.shard_count);
}

namespace {

// The cohort search over the whole manifest into OUT/cohort_discovery (in
// the batch's own folder, checked at the start: a previous one is
// replaced). Its failure is reported in the summary; the patients' outputs
// stay.
void RunBatchCohortStep(const Manifest& manifest, const BatchOptions& o,
                        const OutputPolicy& batch_policy, BatchSummary* summary) {
  OutputPolicy policy;
  policy.tool = kBatchTool;
  policy.overwrite = true;
  policy.inputs = batch_policy.inputs;
  const std::string out = (fs::path(o.out_dir) / "cohort_discovery").string();
  if (o.progress) std::cerr << "spine-batch: cohort search over " << manifest.path << "\n";
  try {
    // The patients' steps ran o.jobs at once: the cohort's patients are
    // fitted on as many threads.
    CohortDiscoveryOptions options;
    options.fit.threads = std::max(1, o.jobs);
    const CohortDiscoveryResult r =
        RunCohortDiscoverStep(manifest.path, options, out, policy, true);
    summary->cohort_discovery_status = CohortDiscoveryStatusName(r.status);
    summary->cohort_discovery_message = r.message;
  } catch (const std::exception& e) {
    summary->cohort_discovery_status = "failed";
    summary->cohort_discovery_message = e.what();
  }
  if (o.progress) {
    std::cerr << "spine-batch: cohort search " << summary->cohort_discovery_status << ": "
              << summary->cohort_discovery_message << "\n";
  }
}

}  // namespace

BatchSummary RunBatch(const Manifest& manifest, const BatchOptions& o) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument("BatchOptions: " + error);
  const std::string stiffness =
      o.stiffness_path.empty() ? DefaultStiffnessTablePath() : o.stiffness_path;
  const std::string morphometry =
      o.morphometry_path.empty() ? DefaultMorphometryPath() : o.morphometry_path;
  // The output folder never touches what any patient of the manifest reads.
  OutputPolicy policy;
  policy.tool = kBatchTool;
  policy.overwrite = o.overwrite;
  policy.whole_folder = false;
  policy.inputs = {manifest.path, stiffness, morphometry};
  for (const ManifestEntry& e : manifest.entries) {
    policy.inputs.push_back(e.patient_dir);
    policy.inputs.insert(policy.inputs.end(), e.trials.begin(), e.trials.end());
  }
  CheckOutputFolder(o.out_dir, policy);
  // Summaries in the batch's own folder are its own earlier output.
  const std::string stem = (fs::path(o.out_dir) / SummaryFileStem(o)).string();
  if (fs::is_directory(o.out_dir)) {
    for (const char* extension : {".csv", ".json"}) CheckOutputFile(stem + extension, policy, true);
  }
  const std::unique_ptr<FileLock> shard_lock = OpenBatchFolder(o, policy);
  const std::vector<ManifestEntry> entries = ShardEntries(manifest, o.shard_index, o.shard_count);
  const std::string patients_dir = PatientsDir(o);
  std::error_code ec;
  fs::create_directories(patients_dir, ec);
  if (ec) throw InputError(patients_dir, "", "cannot create the folder: " + ec.message());
  CleanDeadStaging(patients_dir);

  BatchSummary summary;
  summary.shard_index = o.shard_index;
  summary.shard_count = o.shard_count;
  summary.patients.resize(entries.size());
  std::vector<size_t> todo;
  std::vector<std::string> hashes(entries.size());
  for (size_t i = 0; i < entries.size(); ++i) {
    hashes[i] = HashOf(entries[i], o, stiffness, morphometry);
    const auto previous = ReadStatus(PatientOutputDir(o, entries[i].patient_id));
    if (previous && previous->status == "done" && previous->hash == hashes[i]) {
      summary.patients[i] = *previous;
      summary.patients[i].status = "skipped";
    } else {
      todo.push_back(i);
    }
  }
  const int total = static_cast<int>(todo.size());
  int finished = 0, failed = 0;
  const auto t0 = Clock::now();
  std::map<pid_t, size_t> running;
  auto report = [&]() {
    if (!o.progress) return;
    const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
    const int remaining = total - finished;
    std::fprintf(stderr, "spine-batch: %d done, %d failed, %d remaining", finished - failed, failed,
                 remaining);
    if (finished > 0 && remaining > 0)
      std::fprintf(stderr, ", ETA %.0f s", elapsed / finished * remaining);
    std::fprintf(stderr, " (%zu unchanged, skipped)\n", entries.size() - todo.size());
  };
  auto reap = [&]() {
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid <= 0) return;
    const size_t i = running.at(pid);
    running.erase(pid);
    PatientOutcome outcome;
    const auto recorded = ReadStatus(PatientOutputDir(o, entries[i].patient_id));
    if (WIFEXITED(status) && recorded && recorded->hash == hashes[i]) {
      outcome = *recorded;
      if (WEXITSTATUS(status) == kExitSkipped) outcome.status = "skipped";
    } else {
      outcome.patient_id = entries[i].patient_id;
      outcome.hash = hashes[i];
      outcome.status = "failed";
      outcome.failed_step = "process";
      outcome.error = WIFSIGNALED(status) ? "the patient's process died of signal " +
                                                std::to_string(WTERMSIG(status))
                                          : "the patient's process wrote no status";
    }
    summary.patients[i] = outcome;
    ++finished;
    failed += outcome.status == "failed";
    report();
  };
  std::fflush(stdout);
  std::fflush(stderr);
  for (size_t i : todo) {
    while (static_cast<int>(running.size()) >= o.jobs) reap();
    const pid_t pid = ::fork();
    if (pid < 0) throw std::runtime_error("fork failed");
    if (pid == 0) {
      const PatientOutcome r = ProcessPatient(entries[i], o, hashes[i], stiffness, morphometry);
      std::fflush(nullptr);
      ::_exit(r.status == "done" ? 0 : r.status == "skipped" ? kExitSkipped : 1);
    }
    running[pid] = i;
  }
  while (!running.empty()) reap();

  // The summaries' provenance: the manifest and tables (each patient's
  // result.json files record what its steps read).
  SetRunInputs({manifest.path, stiffness, morphometry}, o.out_dir);
  WriteFileAtomically(CheckOutputFile(stem + ".csv", policy, true), BatchSummaryToCsv(summary));
  WriteFileAtomically(CheckOutputFile(stem + ".json", policy, true), BatchSummaryToJson(summary));
  // A shard's table would cover part of the cohort: merge writes it.
  if (o.shard_count == 1) WriteCohortReport(summary, o.out_dir, policy, true);
  if (o.cohort_discover) RunBatchCohortStep(manifest, o, policy, &summary);
  return summary;
}

std::string BatchSummaryToCsv(const BatchSummary& s) {
  std::ostringstream out;
  const std::vector<std::string> columns = PatientChainSummaryColumns();
  // Wall times are in summary.json (seconds, step_seconds): the table is
  // the same for the same inputs, the IK's frames/s aside.
  std::vector<std::string> header = {"patient_id", "status", "failed_step",
                                     "error",      "hash",   "skipped_steps"};
  header.insert(header.end(), columns.begin(), columns.end());
  out << CsvRow(header);
  for (const auto& p : s.patients) {
    std::string skipped;
    for (const std::string& why : p.skipped_steps) skipped += (skipped.empty() ? "" : "; ") + why;
    std::vector<std::string> row = {p.patient_id, p.status, p.failed_step,
                                    p.error,      p.hash,   skipped};
    for (const std::string& c : columns) {
      if (IsChainLabel(c)) {
        const auto it = p.labels.find(c);
        row.push_back(it == p.labels.end() ? "" : it->second);
      } else {
        const auto it = p.numbers.find(c);
        row.push_back(it == p.numbers.end() ? "" : FormatSummaryNumber(it->second));
      }
    }
    out << CsvRow(row);
  }
  return out.str();
}

std::string BatchSummaryToJson(const BatchSummary& s) {
  json patients = json::array();
  for (const auto& p : s.patients) {
    json entry = {
        {"patient_id", p.patient_id}, {"status", p.status}, {"failed_step", p.failed_step},
        {"error", p.error},           {"hash", p.hash},     {"seconds", p.seconds}};
    entry.update(OutcomeDetailsToJson(p));
    patients.push_back(entry);
  }
  json doc = ResultEnvelope("libspine-batch-summary", 1, Version());
  doc["counts"] = {
      {"done", s.Count("done")}, {"skipped", s.Count("skipped")}, {"failed", s.Count("failed")}};
  doc["patients"] = patients;
  if (s.missing_shards.empty()) {
    doc["shard"] = {{"index", s.shard_index + 1}, {"count", s.shard_count}};
  } else {
    doc["missing_shards"] = s.missing_shards;
  }
  return doc.dump(2) + "\n";
}

BatchSummary ReadBatchSummaryJson(const std::string& path) {
  const json doc = ParseJsonFile(path);
  const JsonReader rd(path);
  if (rd.Child(doc, "format", "") != "libspine-batch-summary")
    rd.Fail("format", "not a batch summary");
  const json& patients = rd.Array(rd.Child(doc, "patients", ""), "patients");
  BatchSummary s;
  for (size_t i = 0; i < patients.size(); ++i) {
    const std::string at = "patients[" + std::to_string(i) + "]";
    auto text = [&](const char* key) {
      return rd.String(rd.Child(patients[i], key, at), at + "." + key);
    };
    PatientOutcome p;
    p.patient_id = text("patient_id");
    p.status = text("status");
    p.failed_step = text("failed_step");
    p.error = text("error");
    p.hash = text("hash");
    if (patients[i].contains("seconds"))
      p.seconds = rd.Number(patients[i]["seconds"], at + ".seconds");
    ReadOutcomeDetails(patients[i], rd, at, &p);
    s.patients.push_back(std::move(p));
  }
  static const std::regex kShardFileName(R"(summary-shard-([0-9]{1,9})-of-([0-9]{1,9})\.json)");
  std::smatch m;
  const std::string file_name = fs::path(path).filename().string();
  if (doc.contains("shard")) {
    const json& shard = rd.Object(doc["shard"], "shard");
    s.shard_index = rd.Integer(rd.Child(shard, "index", "shard"), "shard.index") - 1;
    s.shard_count = rd.Integer(rd.Child(shard, "count", "shard"), "shard.count");
  } else if (std::regex_match(file_name, m, kShardFileName)) {
    s.shard_index = std::stoi(m[1].str()) - 1;
    s.shard_count = std::stoi(m[2].str());
  }
  if (s.shard_count < 1 || s.shard_index < 0 || s.shard_index >= s.shard_count) {
    rd.Fail("shard", "not a shard i of n with 1 <= i <= n: " + std::to_string(s.shard_index + 1) +
                         " of " + std::to_string(s.shard_count));
  }
  if (doc.contains("missing_shards")) {
    const json& missing = rd.Array(doc["missing_shards"], "missing_shards");
    for (size_t i = 0; i < missing.size(); ++i)
      s.missing_shards.push_back(
          rd.Integer(missing[i], "missing_shards[" + std::to_string(i) + "]"));
  }
  return s;
}

BatchSummary MergeBatchSummaries(const std::vector<BatchSummary>& shards) {
  BatchSummary merged;
  std::set<std::string> seen;
  for (const auto& shard : shards) {
    for (const auto& p : shard.patients) {
      if (!seen.insert(p.patient_id).second) {
        throw InputError("summary", "patients",
                         "patient '" + p.patient_id + "' appears in two shards");
      }
      merged.patients.push_back(p);
    }
  }
  std::sort(
      merged.patients.begin(), merged.patients.end(),
      [](const PatientOutcome& a, const PatientOutcome& b) { return a.patient_id < b.patient_id; });
  return merged;
}

namespace {

/// Shard numbers quoted in a message before "...".
constexpr size_t kShardsInMessage = 10;

std::string ShardList(const std::vector<int>& shards) {
  std::string s;
  for (size_t i = 0; i < shards.size() && i < kShardsInMessage; ++i)
    s += (i ? ", " : "") + std::to_string(shards[i]);
  return shards.size() > kShardsInMessage ? s + ", ..." : s;
}

// The shards missing from `shards` (1-based). @throws InputError for
// summaries of different splits, a shard given twice, an incomplete merge
// among them, or (without allow_incomplete) a missing shard.
std::vector<int> CheckShardSet(const std::vector<std::string>& paths,
                               const std::vector<BatchSummary>& shards, bool allow_incomplete) {
  if (shards.empty()) throw InputError("", "summaries", "none given");
  const int n = shards[0].shard_count;
  std::map<int, std::string> given;
  for (size_t k = 0; k < shards.size(); ++k) {
    const BatchSummary& s = shards[k];
    const std::string which =
        "shard " + std::to_string(s.shard_index + 1) + " of " + std::to_string(s.shard_count);
    if (s.shard_count != n) {
      throw InputError(paths[k], "shard",
                       "is " + which + " but " + paths[0] + " is shard " +
                           std::to_string(shards[0].shard_index + 1) + " of " + std::to_string(n) +
                           ": every summary must come from the same --shard i/n split");
    }
    if (!s.missing_shards.empty() && !allow_incomplete) {
      throw InputError(paths[k], "missing_shards",
                       "is a merge without shards " + ShardList(s.missing_shards) +
                           ": give --allow-incomplete to merge it");
    }
    const auto [it, inserted] = given.emplace(s.shard_index + 1, paths[k]);
    if (!inserted) throw InputError(paths[k], "shard", which + " is also given as " + it->second);
  }
  std::vector<int> missing;
  for (int i = 1; i <= n; ++i) {
    if (!given.count(i)) missing.push_back(i);
  }
  if (!missing.empty() && !allow_incomplete) {
    throw InputError(
        "summary-shard-" + std::to_string(missing[0]) + "-of-" + std::to_string(n) + ".json",
        "shards",
        "not given: a merge needs every shard 1.." + std::to_string(n) + " of " +
            std::to_string(n) + " (missing: " + ShardList(missing) +
            "); give --allow-incomplete to merge only the shards given");
  }
  return missing;
}

}  // namespace

BatchSummary RunBatchMerge(const std::vector<std::string>& summary_paths,
                           const std::string& out_dir, const BatchMergeOptions& options) {
  OutputPolicy policy;
  policy.tool = kBatchTool;
  policy.overwrite = options.overwrite;
  policy.whole_folder = false;
  policy.inputs = summary_paths;
  // Two files into OUT: a missing OUT is created (and marked as
  // spine-batch's); an existing one must be a folder. Summary files in a
  // spine-batch folder are its own earlier output.
  std::error_code ec;
  const bool existed = fs::is_directory(out_dir, ec);
  bool own = false;
  if (!existed) {
    CheckOutputFolder(out_dir, policy);
  } else {
    try {
      const auto marker = ReadOutputMarker(out_dir);
      own = marker && marker->tool == kBatchTool;
    } catch (const InputError&) {
      own = false;
    }
  }
  const fs::path csv = fs::path(out_dir) / "summary.csv",
                 json_path = fs::path(out_dir) / "summary.json";
  if (existed) {
    CheckOutputFile(csv.string(), policy, own);
    CheckOutputFile(json_path.string(), policy, own);
  }
  std::vector<BatchSummary> shards;
  for (const auto& path : summary_paths) shards.push_back(ReadBatchSummaryJson(path));
  const std::vector<int> missing = CheckShardSet(summary_paths, shards, options.allow_incomplete);
  BatchSummary merged = MergeBatchSummaries(shards);
  SetRunInputs(summary_paths, out_dir);
  merged.missing_shards = missing;
  if (!existed) {
    fs::create_directories(out_dir, ec);
    if (ec) throw InputError(out_dir, policy.flag, "cannot create the folder: " + ec.message());
    WriteFileAtomically((fs::path(out_dir) / kOutputMarkerFile).string(),
                        OutputMarkerToJson(MakeOutputMarker(kBatchTool)));
    own = true;
  }
  WriteFileAtomically(CheckOutputFile(csv.string(), policy, own), BatchSummaryToCsv(merged));
  WriteFileAtomically(CheckOutputFile(json_path.string(), policy, own), BatchSummaryToJson(merged));
  WriteCohortReport(merged, out_dir, policy, own);
  return merged;
}

std::vector<std::string> ParseStepList(const std::string& text) {
  std::vector<std::string> steps;
  std::stringstream list(text);
  for (std::string s; std::getline(list, s, ',');) {
    if (!s.empty()) steps.push_back(s);
  }
  return steps;
}

void ParseShard(const std::string& text, BatchOptions* options) {
  // At most 9 digits each: no overflow of an int.
  static const std::regex kShard("([1-9][0-9]{0,8})/([1-9][0-9]{0,8})");
  std::smatch m;
  const bool form = std::regex_match(text, m, kShard);
  if (!form || std::stoi(m[1].str()) > std::stoi(m[2].str())) {
    throw InputError(
        "--shard", "",
        "expected i/n with 1 <= i <= n in decimal digits (e.g. 2/8), got '" + text + "'");
  }
  options->shard_index = std::stoi(m[1].str()) - 1;
  options->shard_count = std::stoi(m[2].str());
}

}  // namespace spine
