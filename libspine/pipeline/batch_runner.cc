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
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "io/internal/json_reader.h"
#include "io/internal/result_envelope.h"

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/output_dir.h"
#include "core/version.h"
#include "io/patient_json.h"
#include "io/tables.h"
#include "pipeline/content_hash.h"
#include "pipeline/steps.h"

namespace spine {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr const char* kStatusFile = "status.json";

std::string PatientOutputDir(const BatchOptions& o, const std::string& id) {
  return (fs::path(o.out_dir) / "patients" / id).string();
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
  for (const char* side : {"left", "right"}) {
    for (const char* file : {"_reconstruction.csv", "_xray_markers.csv"}) {
      h.AddFile((fs::path(e.patient_dir) / "bending" / (std::string(side) + file)).string());
    }
  }
  for (const auto& trial : e.trials) h.AddFile(trial);
  h.AddFile(stiffness);
  h.AddFile(morphometry);
  return h.Hex();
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
    return o;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// Runs every step of one patient into its output folder (in a child
// process). Returns the outcome; never throws.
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
    OutputDirectory out(PatientOutputDir(o, e.patient_id));
    std::string step = "read";
    // The "render" step asks every other step for its pictures.
    const bool render = std::find(o.steps.begin(), o.steps.end(), "render") != o.steps.end();
    try {
      StepInputs inputs = LoadStepInputs(e.patient_dir, stiffness_path);
      inputs.morphometry = LoadMorphometryTable(morphometry_path);
      for (const std::string& s : o.steps) {
        step = s;
        if (s == "bend") {
          for (Side side : {Side::kLeft, Side::kRight}) {
            if (!inputs.patient.bending(side)) continue;
            const BendingReport r = RunBendStep(inputs, side, std::nullopt,
                                                out.PathOf("bend-" + SideName(side)), render);
            log << "bend " << SideName(side) << ": " << r.summary.message << "\n";
            if (!r.summary.IsSolutionUsable())
              throw std::runtime_error("bending did not converge: " + r.summary.message);
          }
        } else if (s == "personalize") {
          const PersonalisationResult r =
              RunPersonalizeStep(inputs, {}, 0, 0, out.PathOf("personalize"), render);
          log << "personalize: " << r.message << "\n";
          if (r.status == PersonalisationStatus::kNoData) throw std::runtime_error(r.message);
        } else if (s == "discover") {
          const DiscoveryResult r = RunDiscoverStep(inputs, {}, out.PathOf("discover"), render);
          log << "discover: " << r.message << "\n";
          if (r.status != DiscoveryStatus::kCompleted) throw std::runtime_error(r.message);
        } else if (s == "render") {
          // Pictures are written by the other steps; alone it changes nothing.
        } else {
          throw std::logic_error("step '" + s + "' is not available in this build");
        }
      }
      outcome.status = "done";
    } catch (const std::exception& ex) {
      outcome.status = "failed";
      outcome.failed_step = step;
      outcome.error = ex.what();
      log << "FAILED in step " << step << ": " << ex.what() << "\n";
    }
    outcome.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    out.WriteFile("log.txt", log.str());
    const json status = {{"patient_id", outcome.patient_id},
                         {"status", outcome.status},
                         {"failed_step", outcome.failed_step},
                         {"error", outcome.error},
                         {"hash", outcome.hash},
                         {"program_version", Version()}};
    out.WriteFile(kStatusFile, status.dump(2) + "\n");
    out.Commit();
  } catch (const std::exception& ex) {
    outcome.status = "failed";
    outcome.failed_step = "write";
    outcome.error = ex.what();
  }
  return outcome;
}

// Staging folders of runs that were killed: invisible, but not kept.
void RemoveStaleStaging(const std::string& dir) {
  std::error_code ec;
  if (!fs::exists(dir)) return;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() > 1 && name[0] == '.' &&
        (name.find(".partial-") != std::string::npos || name.find(".old-") != std::string::npos)) {
      fs::remove_all(entry.path(), ec);
    }
  }
}

}  // namespace

std::vector<std::string> KnownBatchSteps() { return {"bend", "personalize", "discover", "render"}; }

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

BatchSummary RunBatch(const Manifest& manifest, const BatchOptions& o) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument("BatchOptions: " + error);
  const std::string stiffness =
      o.stiffness_path.empty() ? DefaultStiffnessTablePath() : o.stiffness_path;
  const std::string morphometry =
      o.morphometry_path.empty() ? DefaultMorphometryPath() : o.morphometry_path;
  const std::vector<ManifestEntry> entries = ShardEntries(manifest, o.shard_index, o.shard_count);
  const std::string patients_dir = (fs::path(o.out_dir) / "patients").string();
  fs::create_directories(patients_dir);
  RemoveStaleStaging(patients_dir);

  BatchSummary summary;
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
    failed += outcome.status != "done";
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
      ::_exit(r.status == "done" ? 0 : 1);
    }
    running[pid] = i;
  }
  while (!running.empty()) reap();

  const std::string stem = (fs::path(o.out_dir) / SummaryFileStem(o)).string();
  WriteFileAtomically(stem + ".csv", BatchSummaryToCsv(summary));
  WriteFileAtomically(stem + ".json", BatchSummaryToJson(summary));
  return summary;
}

std::string BatchSummaryToCsv(const BatchSummary& s) {
  auto quote = [](std::string v) {
    std::replace(v.begin(), v.end(), '\n', ' ');
    std::string out = "\"";
    for (char c : v) out += c == '"' ? std::string("\"\"") : std::string(1, c);
    return out + "\"";
  };
  std::ostringstream out;
  out << "patient_id,status,failed_step,error,hash\n";
  for (const auto& p : s.patients) {
    out << p.patient_id << ',' << p.status << ',' << p.failed_step << ',' << quote(p.error) << ','
        << p.hash << '\n';
  }
  return out.str();
}

std::string BatchSummaryToJson(const BatchSummary& s) {
  json patients = json::array();
  for (const auto& p : s.patients) {
    patients.push_back({{"patient_id", p.patient_id},
                        {"status", p.status},
                        {"failed_step", p.failed_step},
                        {"error", p.error},
                        {"hash", p.hash}});
  }
  json doc = ResultEnvelope("libspine-batch-summary", 1, Version());
  doc["counts"] = {
      {"done", s.Count("done")}, {"skipped", s.Count("skipped")}, {"failed", s.Count("failed")}};
  doc["patients"] = patients;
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
    s.patients.push_back({text("patient_id"), text("status"), text("failed_step"), text("error"),
                          text("hash"), 0.0});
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

BatchSummary RunBatchMerge(const std::vector<std::string>& summary_paths,
                           const std::string& out_dir) {
  std::vector<BatchSummary> shards;
  for (const auto& path : summary_paths) shards.push_back(ReadBatchSummaryJson(path));
  const BatchSummary merged = MergeBatchSummaries(shards);
  fs::create_directories(out_dir);
  WriteFileAtomically(out_dir + "/summary.csv", BatchSummaryToCsv(merged));
  WriteFileAtomically(out_dir + "/summary.json", BatchSummaryToJson(merged));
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
  const auto slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument(text);
    options->shard_index = std::stoi(text.substr(0, slash)) - 1;
    options->shard_count = std::stoi(text.substr(slash + 1));
  } catch (const std::exception&) {
    throw InputError("--shard", "", "expected i/n, got '" + text + "'");
  }
}

}  // namespace spine
