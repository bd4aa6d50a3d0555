// spine-batch as a hospital batch job would use it (docs/batch.md).
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include <nlohmann/json.hpp>

#include "io/phantom_json.h"
#include "pipeline/batch_runner.h"
#include "pipeline/manifest.h"
#include "test_support.h"

namespace spine {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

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

std::map<std::string, std::string> Tree(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (e.is_regular_file()) files[fs::relative(e.path(), root).string()] = Slurp(e.path());
  }
  return files;
}

TEST(Batch, CorruptedPatientsAreReportedAndTheOthersComplete) {
  const std::string dir = testing::MakeTempDir("batch");
  const std::string manifest = MakeCohort(dir, 10);
  Corrupt(dir + "/cohort/phantom-702/patient.json", 0);
  Corrupt(dir + "/cohort/phantom-705/patient.json", 1);
  Corrupt(dir + "/cohort/phantom-708/patient.json", 2);
  EXPECT_EQ(RunTool(manifest + " --out " + dir + "/out --jobs 2"), 1);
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
  const std::string manifest = MakeCohort(dir, 8);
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
