// spine-batch as a hospital batch job would use it (docs/batch.md).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/csv.h"
#include "core/error.h"
#include "core/file_lock.h"
#include "core/staging.h"
#include "core/units.h"
#include "discovery/effect.h"
#include "io/c3d.h"
#include "io/phantom_json.h"
#include "io/trc.h"
#include "pipeline/batch_runner.h"
#include "pipeline/manifest.h"
#include "pipeline/patient_chain.h"
#include "pipeline/phantom_step.h"
#include "test_support.h"

namespace spine {
namespace {

namespace fs = std::filesystem;
using testing::Slurp;

// A cohort of n phantom patients and its manifest in `dir`.
std::string MakeCohort(const std::string& dir, int n) {
  std::ofstream manifest(dir + "/manifest.csv");
  manifest << "patient_id,patient_dir\n";
  for (int i = 0; i < n; ++i) {
    PhantomOptions o;
    o.seed = 700 + i;
    const Phantom p = MakePhantom(o, testing::Table1(), testing::Morphometry());
    WritePhantom(p, dir + "/cohort/" + p.patient.id, "test");
    manifest << p.patient.id << ",cohort/" << p.patient.id << "\n";
  }
  return dir + "/manifest.csv";
}

void Corrupt(const std::string& patient_json, int how) {
  nlohmann::json doc = nlohmann::json::parse(Slurp(patient_json));
  if (how == 0) doc["vertebrae"]["T9"].erase("superior_endplate_centre");
  if (how == 1) doc["units"]["length"] = "m";
  std::ofstream out(patient_json);
  if (how == 2) {
    out << "{\"format\": \"libspine-patient\", truncated";
  } else {
    out << doc.dump(1);
  }
}

// Runs the spine-batch tool; returns its exit code.
int RunTool(const std::string& args) {
  const std::string cmd = std::string(LIBSPINE_SPINE_BATCH) + " " + args + " 2>/dev/null";
  return WEXITSTATUS(std::system(cmd.c_str()));
}

// Runs the spine-batch tool; returns its exit code and stderr.
std::pair<int, std::string> RunToolWithMessage(const std::string& args, const std::string& dir) {
  const std::string err = dir + "/stderr.txt";
  const std::string cmd = std::string(LIBSPINE_SPINE_BATCH) + " " + args + " 2>" + err;
  const int status = std::system(cmd.c_str());
  return {WEXITSTATUS(status), Slurp(err)};
}

// Starts spine-batch with `args` after `delay_ms`, output discarded.
pid_t SpawnTool(const std::vector<std::string>& args, int delay_ms) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (delay_ms > 0) ::usleep(static_cast<useconds_t>(delay_ms) * 1000);
    const int null_fd = ::open("/dev/null", O_WRONLY);
    ::dup2(null_fd, 1);
    ::dup2(null_fd, 2);
    std::vector<char*> argv = {const_cast<char*>(LIBSPINE_SPINE_BATCH)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(LIBSPINE_SPINE_BATCH, argv.data());
    ::_exit(127);
  }
  return pid;
}

// The exit code of `pid` (128 + signal if killed).
int WaitFor(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

bool IsBookkeeping(const std::string& name) {
  // Lock files and the output marker name a process or a time.
  return name.rfind(".libspine-", 0) == 0 ||
         (name.size() > 5 && name.compare(name.size() - 5, 5, ".lock") == 0);
}

// `doc` without the wall times it records (keys ending in "seconds",
// "wall_time_s", "_per_s" or "frames_per_second"): measured, never equal
// between two runs.
void EraseTimings(nlohmann::json* doc) {
  if (doc->is_array()) {
    for (auto& e : *doc) EraseTimings(&e);
  }
  if (!doc->is_object()) return;
  for (auto it = doc->begin(); it != doc->end();) {
    const std::string& k = it.key();
    auto ends = [&](const std::string& tail) {
      return k.size() >= tail.size() && k.compare(k.size() - tail.size(), tail.size(), tail) == 0;
    };
    if (ends("seconds") || ends("wall_time_s") || ends("_per_s") || ends("frames_per_second")) {
      it = doc->erase(it);
    } else {
      EraseTimings(&*it);
      ++it;
    }
  }
}

// Every output file under `root` and its bytes, without the bookkeeping;
// a JSON file without its "provenance" (it records the run's own command
// line: --out, --shard), so that runs with other flags compare equal, and
// without its wall times.
std::map<std::string, std::string> Tree(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (!e.is_regular_file() || IsBookkeeping(e.path().filename().string())) continue;
    std::string bytes = Slurp(e.path());
    if (e.path().extension() == ".json") {
      nlohmann::json doc = nlohmann::json::parse(bytes, nullptr, false);
      if (doc.is_discarded()) {
        ADD_FAILURE() << e.path() << " is not JSON (" << bytes.size() << " bytes)";
        continue;
      }
      if (doc.is_object()) doc.erase("provenance");
      EraseTimings(&doc);
      bytes = doc.dump(2);
    }
    files[fs::relative(e.path(), root).string()] = bytes;
  }
  return files;
}

TEST(Batch, CorruptedPatientsAreReportedAndTheOthersComplete) {
  const std::string dir = testing::MakeTempDir("batch");
  const std::string manifest = MakeCohort(dir, 10);
  Corrupt(dir + "/cohort/phantom-702/patient.json", 0);
  Corrupt(dir + "/cohort/phantom-705/patient.json", 1);
  Corrupt(dir + "/cohort/phantom-708/patient.json", 2);
  EXPECT_EQ(RunTool(manifest + " --out " + dir + "/out --jobs 2 --steps bend,personalize"), 1);
  const BatchSummary s = ReadBatchSummaryJson(dir + "/out/summary.json");
  EXPECT_EQ(s.Count("done"), 7);
  EXPECT_EQ(s.Count("failed"), 3);
  std::map<std::string, PatientOutcome> by_id;
  for (const auto& p : s.patients) by_id[p.patient_id] = p;
  EXPECT_EQ(by_id["phantom-702"].failed_step, "read");
  EXPECT_NE(by_id["phantom-702"].error.find("vertebrae.T9.superior_endplate_centre: missing"),
            std::string::npos);
  EXPECT_NE(by_id["phantom-705"].error.find("units.length"), std::string::npos);
  EXPECT_NE(by_id["phantom-708"].error.find("not valid JSON"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir + "/out/patients/phantom-703/personalize/result.json"));
  EXPECT_TRUE(fs::exists(dir + "/out/patients/phantom-703/bend-left/result.json"));
  // Every CSV written reads back with the project's reader; summary.csv's
  // error cells (commas, quotes, colons) are the summary's errors exactly.
  EXPECT_GT(testing::ExpectEveryCsvReadsBack(dir + "/out"), 10);
  const CsvTable csv = ReadCsv(dir + "/out/summary.csv");
  ASSERT_EQ(csv.rows.size(), 10u);
  for (size_t i = 0; i < csv.rows.size(); ++i) {
    const std::string id = csv.rows[i][csv.Column("patient_id")];
    EXPECT_EQ(csv.rows[i][csv.Column("error")], by_id[id].error) << id;
  }
  // Group-readable only: no world access anywhere.
  for (const auto& e : fs::recursive_directory_iterator(dir + "/out")) {
    EXPECT_EQ(e.status().permissions() & fs::perms::others_all, fs::perms::none) << e.path();
  }
  fs::remove_all(dir);
}

TEST(Batch, RerunSkipsUnchangedAndRedoesChangedOnly) {
  const std::string dir = testing::MakeTempDir("batch");
  const std::string manifest = MakeCohort(dir, 4);
  EXPECT_EQ(RunTool(manifest + " --out " + dir + "/out"), 0);
  EXPECT_EQ(RunTool(manifest + " --out " + dir + "/out"), 0);
  BatchSummary s = ReadBatchSummaryJson(dir + "/out/summary.json");
  EXPECT_EQ(s.Count("skipped"), 4);
  EXPECT_EQ(s.Count("done"), 0);
  // Change one input: only that patient is redone.
  nlohmann::json doc = nlohmann::json::parse(Slurp(dir + "/cohort/phantom-701/patient.json"));
  doc["bending"]["left"]["amplitude"] = doc["bending"]["left"]["amplitude"].get<double>() + 2.0;
  std::ofstream(dir + "/cohort/phantom-701/patient.json") << doc.dump(2);
  EXPECT_EQ(RunTool(manifest + " --out " + dir + "/out"), 0);
  s = ReadBatchSummaryJson(dir + "/out/summary.json");
  EXPECT_EQ(s.Count("skipped"), 3);
  ASSERT_EQ(s.Count("done"), 1);
  for (const auto& p : s.patients) {
    if (p.status == "done") {
      EXPECT_EQ(p.patient_id, "phantom-701");
    }
  }
  fs::remove_all(dir);
}

TEST(Batch, KilledRunLeavesNoPartialResultAndTheRerunMatchesAnUninterruptedOne) {
  const std::string dir = testing::MakeTempDir("batch");
  const std::string manifest = MakeCohort(dir, 5);
  ASSERT_EQ(RunTool(manifest + " --out " + dir + "/reference --quiet"), 0);

  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);
    ::execl(LIBSPINE_SPINE_BATCH, LIBSPINE_SPINE_BATCH, manifest.c_str(), "--out",
            (dir + "/killed").c_str(), "--quiet", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::setpgid(pid, pid);
  // Wait for two patients to finish, then kill the whole process group
  // (the batch and the patient it is working on) without warning.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  auto finished = [&]() {
    int n = 0;
    if (fs::exists(dir + "/killed/patients")) {
      for (const auto& e : fs::directory_iterator(dir + "/killed/patients"))
        n += fs::exists(e.path() / "status.json");
    }
    return n;
  };
  while (finished() < 2 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(-pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the batch finished before it could be killed";
  // Every visible patient folder is complete (it has its status file).
  for (const auto& e : fs::directory_iterator(dir + "/killed/patients")) {
    if (e.path().filename().string()[0] == '.') continue;  // hidden staging of the killed patient
    EXPECT_TRUE(fs::exists(e.path() / "status.json")) << e.path();
  }
  EXPECT_FALSE(fs::exists(dir + "/killed/summary.json"));
  ASSERT_EQ(RunTool(manifest + " --out " + dir + "/killed --quiet"), 0);
  EXPECT_EQ(Tree(dir + "/killed/patients"), Tree(dir + "/reference/patients"));
  fs::remove_all(dir);
}

TEST(Batch, ShardsAreDisjointAndCoverTheManifestAndMergeJoinsThem) {
  Manifest m;
  for (int i = 0; i < 23; ++i) m.entries.push_back({"p" + std::to_string(i), "/x", {}, i + 2});
  for (int n = 1; n <= 7; ++n) {
    std::map<std::string, int> seen;
    for (int i = 0; i < n; ++i) {
      for (const auto& e : ShardEntries(m, i, n)) ++seen[e.patient_id];
    }
    EXPECT_EQ(seen.size(), m.entries.size()) << n;
    for (const auto& [id, count] : seen) EXPECT_EQ(count, 1) << id << " in " << n << " shards";
  }
  const std::string dir = testing::MakeTempDir("batch");
  const std::string manifest = MakeCohort(dir, 5);
  EXPECT_EQ(RunTool(manifest + " --out " + dir + "/out --shard 1/2 --quiet"), 0);
  EXPECT_EQ(RunTool(manifest + " --out " + dir + "/out --shard 2/2 --quiet"), 0);
  EXPECT_EQ(RunTool("merge --out " + dir + "/merged " + dir + "/out/summary-shard-1-of-2.json " +
                    dir + "/out/summary-shard-2-of-2.json"),
            0);
  const BatchSummary merged = ReadBatchSummaryJson(dir + "/merged/summary.json");
  EXPECT_EQ(merged.patients.size(), 5u);
  EXPECT_EQ(merged.Count("done"), 5);
  fs::remove_all(dir);
}

// What scripts/slurm/spine_batch_array.sbatch does: the shards of one
// manifest at once on one output folder. The second shard starts up to half
// a second after the first, so that across the repetitions its start-up
// falls before, during and after the first shard's patients.
TEST(Batch, TwoShardsAtOnceOnOneFolderGiveTheOutputsOfOneUnshardedRun) {
  constexpr int kRepetitions = 20;
  constexpr int kDelayStep_ms = 25;
  const std::string dir = testing::MakeTempDir("batch");
  const std::string manifest = MakeCohort(dir, 4);
  ASSERT_EQ(RunTool(manifest + " --out " + dir + "/reference --steps bend --quiet"), 0);
  const auto reference = Tree(dir + "/reference");
  ASSERT_EQ(reference.count("patients/phantom-703/bend-left/result.json"), 1u);
  for (int rep = 0; rep < kRepetitions; ++rep) {
    const std::string out = dir + "/out-" + std::to_string(rep);
    const std::vector<std::string> args = {manifest, "--out",   out,      "--steps",
                                           "bend",   "--quiet", "--shard"};
    std::vector<std::string> first = args, second = args;
    first.push_back("1/2");
    second.push_back("2/2");
    const pid_t a = SpawnTool(first, 0);
    const pid_t b = SpawnTool(second, rep * kDelayStep_ms);
    EXPECT_EQ(WaitFor(a), 0) << "repetition " << rep;
    EXPECT_EQ(WaitFor(b), 0) << "repetition " << rep;
    EXPECT_EQ(RunTool("merge --out " + out + " " + out + "/summary-shard-1-of-2.json " + out +
                      "/summary-shard-2-of-2.json"),
              0);
    auto outputs = Tree(out);
    outputs.erase("summary-shard-1-of-2.csv");
    outputs.erase("summary-shard-1-of-2.json");
    outputs.erase("summary-shard-2-of-2.csv");
    outputs.erase("summary-shard-2-of-2.json");
    EXPECT_EQ(outputs, reference) << "repetition " << rep;
    if (outputs != reference) break;
    fs::remove_all(out);
  }
  fs::remove_all(dir);
}

TEST(Batch, ShardIsParsedStrictly) {
  for (const std::string bad : {"1/2/3", "2/2x", "1.5/2", "0/2", "3/2", " 1/2", "1/2 ", "1/", "/2",
                                "a/b", "1/0", "-1/2", "+1/2", "01/2", "1/9999999999", ""}) {
    BatchOptions o;
    EXPECT_THROW(ParseShard(bad, &o), InputError) << "'" << bad << "'";
  }
  BatchOptions o;
  ParseShard("2/8", &o);
  EXPECT_EQ(o.shard_index, 1);
  EXPECT_EQ(o.shard_count, 8);
  const std::string dir = testing::MakeTempDir("batch");
  const std::string manifest = dir + "/manifest.csv";  // read after the flags: may be empty
  std::ofstream(manifest) << "patient_id,patient_dir\n";
  for (const std::string bad : {"1/2/3", "2/2x", "1.5/2", "0/2", "3/2", " 1/2"}) {
    const auto [code, message] =
        RunToolWithMessage(manifest + " --out " + dir + "/out --shard '" + bad + "'", dir);
    EXPECT_EQ(code, 2) << bad;
    EXPECT_NE(message.find("--shard"), std::string::npos) << message;
    EXPECT_NE(message.find("'" + bad + "'"), std::string::npos) << message;
    EXPECT_FALSE(fs::exists(dir + "/out")) << bad;
  }
  fs::remove_all(dir);
}

TEST(Batch, MergeRefusesAnIncompleteOrInconsistentSetOfShards) {
  const std::string dir = testing::MakeTempDir("batch");
  const std::string manifest = MakeCohort(dir, 5);
  const std::string out = dir + "/out";
  for (const char* shard : {"1/3", "2/3", "3/3", "1/2"}) {
    ASSERT_EQ(RunTool(manifest + " --out " + out + " --steps bend --quiet --shard " + shard), 0);
  }
  auto s = [&](int i, int n) {
    return " " + out + "/summary-shard-" + std::to_string(i) + "-of-" + std::to_string(n) + ".json";
  };
  auto [code, message] = RunToolWithMessage("merge --out " + dir + "/m" + s(1, 3) + s(3, 3), dir);
  EXPECT_EQ(code, 2);
  EXPECT_NE(message.find("summary-shard-2-of-3.json"), std::string::npos) << message;
  EXPECT_NE(message.find("--allow-incomplete"), std::string::npos) << message;
  EXPECT_EQ(RunTool("merge --out " + dir + "/m" + s(1, 3) + s(2, 3) + s(2, 3) + s(3, 3)), 2);
  EXPECT_EQ(RunTool("merge --out " + dir + "/m" + s(1, 3) + s(2, 3) + s(3, 3) + s(1, 2)), 2);
  EXPECT_FALSE(fs::exists(dir + "/m"));

  ASSERT_EQ(RunTool("merge --out " + dir + "/m" + s(1, 3) + s(2, 3) + s(3, 3)), 0);
  EXPECT_EQ(ReadBatchSummaryJson(dir + "/m/summary.json").Count("done"), 5);
  ASSERT_EQ(RunTool("merge --out " + dir + "/part --allow-incomplete" + s(1, 3) + s(3, 3)), 0);
  const BatchSummary part = ReadBatchSummaryJson(dir + "/part/summary.json");
  EXPECT_EQ(part.patients.size(), 3u);  // patients 0, 3 and 2
  EXPECT_EQ(part.missing_shards, std::vector<int>{2});
  // An incomplete merge does not pass for a complete one.
  EXPECT_EQ(RunTool("merge --out " + dir + "/again " + dir + "/part/summary.json"), 2);
  fs::remove_all(dir);
}

TEST(Batch, ASecondRunOfTheSameShardOnOneFolderIsRefusedWhileTheFirstRuns) {
  const std::string dir = testing::MakeTempDir("batch");
  const std::string manifest = MakeCohort(dir, 4);
  // The lock held as a running batch holds it.
  fs::create_directories(dir + "/out");
  {
    const FileLock lock = FileLock::Acquire(dir + "/out/.libspine-shard-1-of-1.lock");
    const auto [code, message] = RunToolWithMessage(manifest + " --out " + dir + "/out", dir);
    EXPECT_EQ(code, 2) << message;
    EXPECT_NE(message.find(".libspine-shard-1-of-1.lock"), std::string::npos) << message;
    EXPECT_NE(message.find("pid " + std::to_string(::getpid()) + " on host " + StagingHostName()),
              std::string::npos)
        << message;
    EXPECT_FALSE(fs::exists(dir + "/out/patients"));
  }
  // For real: a second run while the first works on its patients.
  const pid_t first = SpawnTool({manifest, "--out", dir + "/real", "--quiet"}, 0);
  const std::string lock = dir + "/real/.libspine-shard-1-of-1.lock";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (Slurp(lock).find("pid " + std::to_string(first)) == std::string::npos &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const auto [second, message] = RunToolWithMessage(manifest + " --out " + dir + "/real", dir);
  int status = 0;
  const bool first_still_runs = ::waitpid(first, &status, WNOHANG) == 0;
  if (first_still_runs) {
    EXPECT_EQ(second, 2) << message;
    EXPECT_NE(message.find("pid " + std::to_string(first)), std::string::npos) << message;
    EXPECT_EQ(WaitFor(first), 0);
  } else {
    EXPECT_EQ(WEXITSTATUS(status), 0);
  }
  const BatchSummary s = ReadBatchSummaryJson(dir + "/real/summary.json");
  EXPECT_EQ(s.Count("done") + s.Count("skipped"), 4);
  fs::remove_all(dir);
}

TEST(Batch, DeadRunsStagingIsRemovedAnotherHostsIsKept) {
  const std::string dir = testing::MakeTempDir("batch");
  const std::string manifest = MakeCohort(dir, 2);
  ASSERT_EQ(RunTool(manifest + " --out " + dir + "/out --steps bend --quiet"), 0);
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  const std::string patients = dir + "/out/patients/";
  const std::string dead =
      ".phantom-700.partial-" + StagingHostName() + "-" + std::to_string(child);
  const std::string other = ".phantom-700.partial-other_node-" + std::to_string(::getpid());
  fs::create_directories(patients + dead + "/bend-left");
  fs::create_directories(patients + other + "/bend-left");
  ASSERT_EQ(RunTool(manifest + " --out " + dir + "/out --steps bend --quiet"), 0);
  EXPECT_FALSE(fs::exists(patients + dead));
  EXPECT_TRUE(fs::exists(patients + other));
  fs::remove_all(dir);
}

TEST(Batch, OutputFolderRules) {
  const std::string dir = testing::MakeTempDir("batch");
  const std::string manifest = MakeCohort(dir, 2);
  const auto before = Tree(dir);
  // The manifest's folder holds the patients: never, even with --overwrite.
  EXPECT_EQ(RunTool(manifest + " --out " + dir + " --overwrite"), 2);
  EXPECT_EQ(RunTool(manifest + " --out " + dir + "/cohort --overwrite"), 2);
  EXPECT_EQ(RunTool(manifest + " --out " + dir + "/cohort/phantom-700/out --overwrite"), 2);
  EXPECT_EQ(RunTool(manifest + " --out " + manifest + " --overwrite"), 2);
  EXPECT_EQ(Tree(dir), before);
  fs::create_directories(dir + "/foreign");
  std::ofstream(dir + "/foreign/keep.txt") << "keep";
  EXPECT_EQ(RunTool(manifest + " --out " + dir + "/foreign --steps bend"), 2);
  EXPECT_FALSE(fs::exists(dir + "/foreign/patients"));
  // With --overwrite it writes into it, beside what was there.
  EXPECT_EQ(RunTool(manifest + " --out " + dir + "/foreign --steps bend --overwrite"), 0);
  EXPECT_EQ(Slurp(dir + "/foreign/keep.txt"), "keep");
  // Then it is a spine-batch folder: reruns need nothing.
  EXPECT_EQ(RunTool(manifest + " --out " + dir + "/foreign --steps bend"), 0);
  fs::remove_all(dir);
}

// The whole chain on a cohort with trials (docs/batch.md): every step runs
// where the data are, summary.csv holds the numbers, cohort.csv's means are
// the means of the patients' numbers, a patient without trials or without
// a scan has the marker steps skipped with the reason, and no output holds
// an absolute path.
TEST(Batch, WholeChainFillsTheSummaryAndTheCohortTableIsTheMeanOfThePatients) {
  const std::string dir = testing::MakeTempDir("batch");
  PhantomOptions options;
  options.seed = 700;
  OutputPolicy policy;
  policy.tool = "spine-phantom";
  ASSERT_EQ(RunPhantomCohortStep(options, 8, dir + "/cohort", policy).written, 8);
  const std::string manifest = dir + "/cohort/manifest.csv";
  fs::remove_all(dir + "/cohort/phantom-706/trials");
  fs::remove_all(dir + "/cohort/phantom-707/scan");
  const auto [code, message] =
      RunToolWithMessage(manifest + " --out " + dir + "/out --jobs 2", dir);
  ASSERT_EQ(code, 0) << message;
  EXPECT_NE(message.find("cohort table in " + dir + "/out/cohort.md"), std::string::npos)
      << message;
  const CsvTable csv = ReadCsv(dir + "/out/summary.csv");
  ASSERT_EQ(csv.rows.size(), 8u);
  const BatchSummary summary = ReadBatchSummaryJson(dir + "/out/summary.json");
  ASSERT_EQ(summary.patients.size(), 8u);
  auto cell = [&](size_t row, const std::string& column) {
    return csv.rows[row][csv.Column(column)];
  };
  const std::vector<std::string> ik_columns = {"ik_frames_converged", "ik_frames_failed",
                                               "ik_frames_per_s", "ik_left_3d_mm",
                                               "ik_right_axial_deg"};
  std::map<std::string, std::vector<double>> column_values;
  for (size_t r = 0; r < csv.rows.size(); ++r) {
    const std::string id = cell(r, "patient_id");
    EXPECT_EQ(cell(r, "status"), "done") << id << ": " << cell(r, "error");
    for (const std::string& c : PatientChainSummaryColumns()) {
      const bool discover = c.rfind("discover_", 0) == 0;
      const bool ik = c.rfind("ik_", 0) == 0;
      const bool avatar = c.rfind("avatar_", 0) == 0;
      const bool expected = !discover && !(ik && (id == "phantom-706" || id == "phantom-707")) &&
                            !(avatar && id == "phantom-707");
      EXPECT_EQ(!cell(r, c).empty(), expected) << id << " " << c << " = '" << cell(r, c) << "'";
      if (!cell(r, c).empty() && !IsChainLabel(c))
        column_values[c].push_back(std::stod(cell(r, c)));
    }
    if (id == "phantom-706") {
      EXPECT_NE(cell(r, "skipped_steps").find("ik: no trial"), std::string::npos)
          << cell(r, "skipped_steps");
    } else if (id == "phantom-707") {
      EXPECT_NE(cell(r, "skipped_steps").find("avatar: no back-surface scan"), std::string::npos)
          << cell(r, "skipped_steps");
      EXPECT_NE(cell(r, "skipped_steps").find("ik: no avatar"), std::string::npos)
          << cell(r, "skipped_steps");
    } else {
      EXPECT_EQ(cell(r, "skipped_steps"), "") << id;
      EXPECT_EQ(cell(r, "ik_frames_failed"), "0") << id;
      // The avatar follows the vertebrae to within a few mm of the
      // reconstructions (2023 paper: 10.7 mm on patients; phantoms are
      // easier), far closer than the standing-stiffness bend.
      EXPECT_LT(std::stod(cell(r, "ik_left_3d_mm")), 8.0) << id;
      EXPECT_LT(std::stod(cell(r, "ik_left_3d_mm")), std::stod(cell(r, "bend_left_3d_mm"))) << id;
    }
    for (const char* step : {"bend-left", "bend-right", "personalize", "bend-personalised-left",
                             "score-bend-personalised-right"}) {
      EXPECT_TRUE(fs::exists(dir + "/out/patients/" + id + "/" + step)) << id << " " << step;
    }
  }
  // Personalising brings the bends closer to the reconstructions on average.
  auto mean = [](const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x;
    return s / static_cast<double>(v.size());
  };
  EXPECT_LT(mean(column_values["bend_personalised_left_3d_mm"]),
            mean(column_values["bend_left_3d_mm"]));
  EXPECT_LT(mean(column_values["ferguson_cost_after_deg2"]),
            mean(column_values["ferguson_cost_before_deg2"]));

  // cohort.csv: every mean and n recomputed from the patients' numbers
  // (summary.json, full precision), SD too.
  const std::map<std::string, std::string> metric_of_column = {
      {"3D (mm)", "3d_mm"},      {"AP (mm)", "ap_mm"},           {"ML (mm)", "ml_mm"},
      {"IS (mm)", "is_mm"},      {"coronal (°)", "coronal_deg"}, {"sagittal (°)", "sagittal_deg"},
      {"axial (°)", "axial_deg"}};
  const CsvTable cohort = ReadCsv(dir + "/out/cohort.csv");
  int checked = 0;
  for (const auto& row : cohort.rows) {
    const std::string table = row[cohort.Column("table")], name = row[cohort.Column("row")];
    const std::string column = row[cohort.Column("column")];
    std::string key;
    if (metric_of_column.count(column)) {
      key = table + (name == "All" ? "" : "_" + name) + "_" + metric_of_column.at(column);
    } else if (table == "ferguson_cost") {
      key =
          column.rfind("before", 0) == 0 ? "ferguson_cost_before_deg2" : "ferguson_cost_after_deg2";
    } else if (table == "avatar") {
      key = column.rfind("before", 0) == 0 ? "avatar_marker_before_mm" : "avatar_marker_after_mm";
    } else {
      continue;
    }
    std::vector<double> values;
    for (const PatientOutcome& p : summary.patients) {
      if (p.numbers.count(key)) values.push_back(p.numbers.at(key));
    }
    ASSERT_FALSE(values.empty()) << key;
    const double m = mean(values);
    double ss = 0.0;
    for (double v : values) ss += (v - m) * (v - m);
    const double sd =
        values.size() > 1 ? std::sqrt(ss / static_cast<double>(values.size() - 1)) : 0.0;
    EXPECT_EQ(std::stoi(row[cohort.Column("n")]), static_cast<int>(values.size())) << key;
    EXPECT_NEAR(std::stod(row[cohort.Column("mean")]), m, 1e-8 * std::abs(m) + 1e-12) << key;
    EXPECT_NEAR(std::stod(row[cohort.Column("sd")]), sd, 1e-8 * sd + 1e-12) << key;
    ++checked;
  }
  // 6 score tables x 18 rows x 7 columns, 2 + 2 cost and marker cells.
  EXPECT_EQ(checked, 6 * 18 * 7 + 4);
  const std::string md = Slurp(dir + "/out/cohort.md");
  EXPECT_NE(md.find("8 of 8 patients with results"), std::string::npos) << md.substr(0, 300);
  EXPECT_NE(md.find("| All | 6 |"), std::string::npos);  // IK: 6 patients with trials and scan

  // Outputs name no folder of this machine.
  EXPECT_GT(testing::ExpectEveryCsvReadsBack(dir + "/out"), 50);
  for (const auto& e : fs::recursive_directory_iterator(dir + "/out")) {
    if (!e.is_regular_file() || e.path().extension() == ".png") continue;
    EXPECT_EQ(Slurp(e.path()).find(dir), std::string::npos) << e.path();
  }
  fs::remove_all(dir);
}

// A lab's patient: its trial a C3D in a lab frame with the lab's labels,
// trials/marker_map.csv and a static trial (trials/static.c3d) beside it.
// spine-batch renames and registers it as spine-ik would, and follows the
// vertebrae as it does from the trial in G; without the static trial the
// patient fails naming the lab frame, and the batch goes on.
TEST(Batch, LabTrialsWithAMarkerMapAndAStaticTrialGiveThePosesOfTheTrialInG) {
  const std::string dir = testing::MakeTempDir("batch_lab");
  const std::string example = testing::SourceDir() + "/share/examples/phantom01";
  for (const char* id : {"in-g", "in-lab", "lab-unregistered"}) {
    fs::copy(example, dir + "/" + id, fs::copy_options::recursive);
  }
  const MarkerTrial trial = ReadTrc(example + "/trials/lateral_bending.trc");
  Eigen::Isometry3d X_LG = Eigen::Isometry3d::Identity();
  X_LG.linear() =
      Eigen::AngleAxisd(units::DegToRad(-90.0), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_LG.translation() = Eigen::Vector3d(0.4, 2.1, 0.9);
  MarkerTrial lab = trial;
  for (auto& frame : lab.p_m)
    for (auto& p : frame)
      if (p.allFinite()) p = X_LG * p;
  std::string map = "lab_label,avatar_marker\n";
  for (std::string& name : lab.marker_names) {
    map += "Lab:" + name + "," + name + "\n";
    name = "Lab:" + name;
  }
  // The static trial: the lab trial's first (neutral) frame held for 1 s
  // with 1 mm of fresh noise per axis.
  MarkerTrial still = lab;
  still.p_m.assign(100, lab.p_m.front());
  still.frame_numbers.clear();
  still.times_s.clear();
  std::mt19937 rng(31);
  std::normal_distribution<double> noise(0.0, 1e-3);
  for (int f = 0; f < 100; ++f) {
    still.frame_numbers.push_back(f + 1);
    still.times_s.push_back(0.01 * f);
    for (auto& p : still.p_m[f])
      if (p.allFinite()) p += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  }
  still.header["NumFrames"] = still.header["OrigNumFrames"] = "100";
  for (const char* id : {"in-lab", "lab-unregistered"}) {
    const std::string trials = dir + "/" + id + "/trials";
    fs::remove(trials + "/lateral_bending.trc");
    WriteC3d(trials + "/lateral_bending.c3d", lab);
    std::ofstream(trials + "/marker_map.csv") << map;
  }
  WriteC3d(dir + "/in-lab/trials/static.c3d", still);
  {
    std::ofstream m(dir + "/manifest.csv");
    m << "patient_id,patient_dir\n";
    for (const char* id : {"in-g", "in-lab", "lab-unregistered"}) m << id << "," << id << "\n";
  }
  const auto [code, message] = RunToolWithMessage(
      dir + "/manifest.csv --out " + dir + "/out --steps avatar,ik --quiet", dir);
  EXPECT_EQ(code, 1) << message;  // one patient failed
  const CsvTable csv = ReadCsv(dir + "/out/summary.csv");
  ASSERT_EQ(csv.rows.size(), 3u);
  std::map<std::string, std::vector<std::string>> row;
  for (const auto& r : csv.rows) row[r[csv.Column("patient_id")]] = r;
  const auto cell = [&](const std::string& id, const std::string& c) {
    return row[id][csv.Column(c)];
  };
  EXPECT_EQ(cell("in-g", "status"), "done") << cell("in-g", "error");
  EXPECT_EQ(cell("in-lab", "status"), "done") << cell("in-lab", "error");
  EXPECT_EQ(cell("lab-unregistered", "status"), "failed");
  EXPECT_NE(cell("lab-unregistered", "error").find("probably in a lab frame"), std::string::npos)
      << cell("lab-unregistered", "error");
  EXPECT_EQ(cell("in-lab", "ik_frames_converged"), cell("in-g", "ik_frames_converged"));
  // The static trial is not solved as a trial; the registration on its
  // median (1 mm noise over 100 frames on top of frame 1's) leaves the
  // marker RMS as from the trial in G.
  EXPECT_FALSE(fs::exists(dir + "/out/patients/in-lab/ik-static"));
  EXPECT_NEAR(std::stod(cell("in-lab", "ik_marker_rms_mm")),
              std::stod(cell("in-g", "ik_marker_rms_mm")), 0.05);
  const nlohmann::json r =
      nlohmann::json::parse(Slurp(dir + "/out/patients/in-lab/ik-lateral_bending/result.json"));
  EXPECT_EQ(r["trial_frame"]["method"], "static-trial");
  EXPECT_EQ(r["trial_frame"]["registration"]["markers"], 18);
  EXPECT_EQ(r["marker_map"]["mapped"]["Lab:T4_LL"], "T4_LL");
  // The poses in G: within the registration's accuracy of the trial in G.
  const CsvTable a = ReadCsv(dir + "/out/patients/in-g/ik-lateral_bending/poses.csv");
  const CsvTable b = ReadCsv(dir + "/out/patients/in-lab/ik-lateral_bending/poses.csv");
  ASSERT_EQ(a.rows.size(), b.rows.size());
  double mm = 0.0;
  for (std::size_t i = 0; i < a.rows.size(); ++i)
    for (const char* c : {"x_mm", "y_mm", "z_mm"})
      mm = std::max(mm, std::abs(a.Number(static_cast<int>(i), a.Column(c)) -
                                 b.Number(static_cast<int>(i), b.Column(c))));
  EXPECT_LT(mm, 1.0);
  fs::remove_all(dir);
}

// The cohort step after the patients: the whole manifest searched for the
// missing effect, a patient whose folder cannot be read left out by name
// (the run's exit code says a patient failed), the charts drawn. A sharded
// run refuses it: it needs every patient.
TEST(Batch, CohortStepSearchesTheWholeManifestAfterThePatients) {
  const std::string dir = testing::MakeTempDir("batch-cohort");
  const std::string manifest = MakeCohort(dir, 3);
  Corrupt(dir + "/cohort/phantom-702/patient.json", 2);
  const auto [code, err] = RunToolWithMessage(
      manifest + " --out " + dir + "/out --steps bend --cohort-discover --quiet", dir);
  EXPECT_EQ(code, 1) << err;  // phantom-702's bend step failed
  const std::string result = dir + "/out/cohort_discovery/cohort.json";
  ASSERT_TRUE(fs::exists(result)) << err;
  const nlohmann::json r = nlohmann::json::parse(Slurp(result));
  EXPECT_EQ(r["status"], "completed") << r["message"];
  EXPECT_EQ(r["patients"], nlohmann::json({"phantom-700", "phantom-701"}));
  ASSERT_EQ(r["excluded_patients"].size(), 1u);
  EXPECT_NE(r["excluded_patients"][0].get<std::string>().find("phantom-702"), std::string::npos);
  EXPECT_EQ(r["candidates"].size(), CandidateEffects().size());
  EXPECT_TRUE(fs::exists(dir + "/out/cohort_discovery/residuals.png"));
  EXPECT_NE(err.find("cohort search completed"), std::string::npos) << err;
  const auto [sharded, why] = RunToolWithMessage(
      manifest + " --out " + dir + "/out2 --steps bend --cohort-discover --shard 1/2", dir);
  EXPECT_EQ(sharded, 2);
  EXPECT_NE(why.find("spine-discover --cohort"), std::string::npos) << why;
  EXPECT_FALSE(fs::exists(dir + "/out2"));
  fs::remove_all(dir);
}

TEST(Batch, PathEscapingIdsAreRefused) {
  for (const std::string bad :
       {"../escape", "/etc/passwd", "a/b", "..", ".hidden", "a..b", "a b", "x;rm", ""}) {
    EXPECT_FALSE(IsSafePatientId(bad)) << bad;
  }
  for (const std::string good : {"p001", "phantom-5000", "A.B_c-1"})
    EXPECT_TRUE(IsSafePatientId(good)) << good;
  const std::string dir = testing::MakeTempDir("batch");
  std::ofstream(dir + "/manifest.csv") << "patient_id,patient_dir\n../up,somewhere\n";
  EXPECT_EQ(RunTool(dir + "/manifest.csv --out " + dir + "/out"), 2);
  EXPECT_FALSE(fs::exists(dir + "/up"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace spine
