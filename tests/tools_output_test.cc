// Where the tools may write (docs/outputs.md), as a user runs them: never
// into, over or around one of their inputs, never a file or device as a
// folder, nothing they did not write unless --overwrite; a refusal is exit
// 2 naming the path and why, and leaves every byte as it was.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/staging.h"
#include "test_support.h"
#include "testing/long_trial.h"

namespace spine {
namespace {

namespace fs = std::filesystem;
using testing::Slurp;
using testing::ToolRun;

// Every entry under `root`: its type, a link's target, a file's bytes.
std::map<std::string, std::string> Tree(const fs::path& root) {
  std::map<std::string, std::string> tree;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    const std::string rel = fs::relative(e.path(), root).string();
    if (e.is_symlink()) {
      tree[rel] = "link to " + fs::read_symlink(e.path()).string();
    } else if (e.is_directory()) {
      tree[rel] = "folder";
    } else if (e.is_regular_file()) {
      tree[rel] = "file " + Slurp(e.path());
    } else {
      tree[rel] = "other";
    }
  }
  return tree;
}

std::string Phantom01() { return testing::SourceDir() + "/share/examples/phantom01"; }

// A process id that no process has: a child that has exited and been reaped.
long DeadPid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return pid;
}

class ToolOutput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("tool-output");
    logs_ = testing::MakeTempDir("tool-output-logs");
    patient_ = dir_ + "/patient";
    fs::copy(Phantom01(), patient_, fs::copy_options::recursive);
    fs::create_directory_symlink(patient_, dir_ + "/patient-link");
    fs::create_directories(dir_ + "/foreign");
    std::ofstream(dir_ + "/foreign/a.txt") << "someone else's";
    std::ofstream(dir_ + "/notes.txt") << "notes";
    ASSERT_EQ(::mkfifo((dir_ + "/fifo").c_str(), 0600), 0);
    std::ofstream(dir_ + "/manifest.csv") << "patient_id,patient_dir\nphantom01,patient\n";
    fs::copy_file(patient_ + "/trials/lateral_bending.trc", dir_ + "/trial.trc");
  }
  void TearDown() override {
    fs::remove_all(dir_);
    fs::remove_all(logs_);
  }

  // `tool args` from folder `cwd` (default dir_), stderr kept.
  ToolRun Run(const std::string& tool, const std::string& args, const std::string& cwd = "") {
    const std::string err = logs_ + "/stderr.txt";
    const std::string cmd = "cd '" + (cwd.empty() ? dir_ : cwd) + "' && " + tool + " " + args +
                            " 2> " + err + " > /dev/null";
    const int status = std::system(cmd.c_str());
    return {WEXITSTATUS(status), Slurp(err)};
  }

  // Refused with exit 2, naming `out` and `why`, every byte under dir_
  // unchanged.
  void ExpectRefused(const std::string& tool, const std::string& args, const std::string& out,
                     const std::string& why, const std::string& cwd = "") {
    const auto before = Tree(dir_);
    const ToolRun run = Run(tool, args + " --out " + out, cwd);
    const std::string what = fs::path(tool).filename().string() + " " + args + " --out " + out;
    EXPECT_EQ(run.exit_code, 2) << what << ": " << run.stderr_text;
    EXPECT_NE(run.stderr_text.find(out + ": --out: "), std::string::npos)
        << what << ": " << run.stderr_text;
    EXPECT_NE(run.stderr_text.find(why), std::string::npos) << what << ": " << run.stderr_text;
    EXPECT_EQ(Tree(dir_), before) << what << ": files changed";
  }

  std::string dir_, logs_, patient_;
};

TEST_F(ToolOutput, BendRefusesItsPatientFolderItsParentAChildAndDotEvenWithOverwrite) {
  for (const std::string overwrite : {"", " --overwrite"}) {
    const std::string bend = "patient --side left" + overwrite;
    ExpectRefused(LIBSPINE_SPINE_BEND, bend, "patient", "is an input of this run");
    ExpectRefused(LIBSPINE_SPINE_BEND, bend, "patient-link", "is an input of this run");
    ExpectRefused(LIBSPINE_SPINE_BEND, "patient-link --side left" + overwrite, "patient/",
                  "is an input of this run");
    ExpectRefused(LIBSPINE_SPINE_BEND, bend, dir_, "holds an input of this run");
    ExpectRefused(LIBSPINE_SPINE_BEND, bend, ".", "holds an input of this run");
    ExpectRefused(LIBSPINE_SPINE_BEND, bend, "patient/scan", "is inside an input of this run");
    ExpectRefused(LIBSPINE_SPINE_BEND, bend, "patient/new", "is inside an input of this run");
    ExpectRefused(LIBSPINE_SPINE_BEND, ". --side left" + overwrite, ".", "is an input of this run",
                  patient_);
  }
}

TEST_F(ToolOutput, BendRefusesAFileAFifoADeviceAForeignFolderAndTheCurrentFolder) {
  for (const std::string overwrite : {"", " --overwrite"}) {
    const std::string bend = "patient --side left" + overwrite;
    ExpectRefused(LIBSPINE_SPINE_BEND, bend, "notes.txt", "is a regular file, not a folder");
    ExpectRefused(LIBSPINE_SPINE_BEND, bend, "fifo", "is a FIFO");
    ExpectRefused(LIBSPINE_SPINE_BEND, bend, "patient/patient.json", "input of this run");
    ExpectRefused(LIBSPINE_SPINE_BEND, "../patient --side left" + overwrite, ".",
                  "the current folder", dir_ + "/foreign");
    if (::geteuid() == 0) {
      ExpectRefused(LIBSPINE_SPINE_BEND, bend, "/dev/null", "is a character device");
      EXPECT_TRUE(fs::is_character_file("/dev/null"));
    }
  }
  ExpectRefused(LIBSPINE_SPINE_BEND, "patient --side left", "foreign",
                "is not empty (a.txt) and holds no output of spine-bend");
  // With --overwrite the foreign folder (not an input) is replaced whole.
  ASSERT_EQ(Run(LIBSPINE_SPINE_BEND, "patient --side left --out foreign --overwrite").exit_code, 0);
  EXPECT_FALSE(fs::exists(dir_ + "/foreign/a.txt"));
  EXPECT_TRUE(fs::exists(dir_ + "/foreign/result.json"));
}

TEST_F(ToolOutput, BendRerunsIntoItsOwnOutputButNotOverFilesItDidNotWrite) {
  ASSERT_EQ(Run(LIBSPINE_SPINE_BEND, "patient --side left --out out").exit_code, 0);
  const nlohmann::json marker = nlohmann::json::parse(Slurp(dir_ + "/out/.libspine-output.json"));
  EXPECT_EQ(marker["format"], "libspine-output");
  EXPECT_EQ(marker["tool"], "spine-bend");
  EXPECT_EQ(marker["files"], nlohmann::json::array({"poses.csv", "result.json"}));
  const std::string result = Slurp(dir_ + "/out/result.json");
  ASSERT_EQ(Run(LIBSPINE_SPINE_BEND, "patient --side left --out out").exit_code, 0);
  EXPECT_EQ(Slurp(dir_ + "/out/result.json"), result);
  fs::create_directories(dir_ + "/empty");
  EXPECT_EQ(Run(LIBSPINE_SPINE_BEND, "patient --side left --out empty").exit_code, 0);
  // Another tool's output, and the tool's own with a user's file added.
  ExpectRefused(LIBSPINE_SPINE_PERSONALIZE, "patient", "out", "holds the output of spine-bend");
  std::ofstream(dir_ + "/out/notes.txt") << "a user's note";
  ExpectRefused(LIBSPINE_SPINE_BEND, "patient --side right", "out",
                "files it did not write (notes.txt)");
  EXPECT_EQ(Run(LIBSPINE_SPINE_BEND, "patient --side right --out out --overwrite").exit_code, 0);
  EXPECT_FALSE(fs::exists(dir_ + "/out/notes.txt"));
}

// The other tools: each input relation without --overwrite, one with it.
TEST_F(ToolOutput, PersonalizeDiscoverAndAvatarRefuseThePatientFolder) {
  ExpectRefused(LIBSPINE_SPINE_PERSONALIZE, "patient", "patient", "is an input");
  ExpectRefused(LIBSPINE_SPINE_PERSONALIZE, "patient --overwrite", "patient/scan", "is inside");
  ExpectRefused(LIBSPINE_SPINE_DISCOVER, "patient", "patient", "is an input");
  ExpectRefused(LIBSPINE_SPINE_DISCOVER, "patient --overwrite", ".", "holds an input");
  ExpectRefused(LIBSPINE_SPINE_AVATAR, "patient", "patient", "is an input");
  ExpectRefused(LIBSPINE_SPINE_AVATAR, "patient/patient.json --overwrite", "patient/scan",
                "is inside");
}

TEST_F(ToolOutput, IkAndScoreRefuseEveryFileAndFolderTheyRead) {
  ASSERT_EQ(Run(LIBSPINE_SPINE_BEND, "patient --side left --out bend").exit_code, 0);
  ASSERT_EQ(Run(LIBSPINE_SPINE_AVATAR, "patient --out avatar").exit_code, 0);
  // The avatar names its patient folder: an input of spine-ik too.
  const std::string ik = "avatar/avatar.json --markers trial.trc";
  ExpectRefused(LIBSPINE_SPINE_IK, ik, "avatar", "holds an input");
  ExpectRefused(LIBSPINE_SPINE_IK, ik, "patient", "is an input");
  ExpectRefused(LIBSPINE_SPINE_IK, ik + " --overwrite", "trial.trc", "is an input");
  ExpectRefused(LIBSPINE_SPINE_SCORE, "bend --reference patient", "bend", "is an input");
  ExpectRefused(LIBSPINE_SPINE_SCORE, "bend --reference patient --overwrite", "patient",
                "is an input");
}

TEST_F(ToolOutput, RenderReplacesAFileOnlyWithOverwriteAndNeverAnInputOrDevice) {
  ASSERT_EQ(Run(LIBSPINE_SPINE_BEND, "patient --side left --out bend").exit_code, 0);
  const std::string render = "bend/result.json --width 64 --height 64";
  ExpectRefused(LIBSPINE_SPINE_RENDER, render, "notes.txt", "exists: give --overwrite");
  ExpectRefused(LIBSPINE_SPINE_RENDER, render + " --overwrite", "bend/result.json",
                "is an input of this run");
  ExpectRefused(LIBSPINE_SPINE_RENDER, render, "bend/poses.csv", "is an input of this run");
  ExpectRefused(LIBSPINE_SPINE_RENDER, render + " --overwrite", "bend", "is a folder");
  ExpectRefused(LIBSPINE_SPINE_RENDER, render + " --overwrite", "fifo", "is a FIFO");
  if (::geteuid() == 0) {
    ExpectRefused(LIBSPINE_SPINE_RENDER, render + " --overwrite", "/dev/null",
                  "is a character device");
    EXPECT_TRUE(fs::is_character_file("/dev/null"));
  }
  ASSERT_EQ(Run(LIBSPINE_SPINE_RENDER, render + " --out notes.txt --overwrite").exit_code, 0);
  EXPECT_EQ(Slurp(dir_ + "/notes.txt").substr(1, 3), "PNG");
}

TEST_F(ToolOutput, BatchAndPhantomRefuseInputsAndForeignFolders) {
  ExpectRefused(LIBSPINE_SPINE_BATCH, "manifest.csv", ".", "holds an input");
  ExpectRefused(LIBSPINE_SPINE_BATCH, "manifest.csv --overwrite", "patient", "is an input");
  ExpectRefused(LIBSPINE_SPINE_BATCH, "manifest.csv", "notes.txt", "is a regular file");
  ExpectRefused(LIBSPINE_SPINE_BATCH, "manifest.csv", "foreign", "is not empty");
  for (const std::string command :
       {"patient --seed 3", "cohort --n 2 --seed 3", "example", "templates --spacing 5"}) {
    ExpectRefused(LIBSPINE_SPINE_PHANTOM, command, "patient",
                  "holds no output of spine-phantom " + command.substr(0, command.find(' ')));
  }
}

TEST_F(ToolOutput, AKilledRunsStagingIsCleanedByTheNextRunAnotherHostsIsKept) {
  ASSERT_EQ(Run(LIBSPINE_SPINE_BEND, "patient --side left --out out").exit_code, 0);
  const std::string host = StagingHostName(), dead = std::to_string(DeadPid());
  const std::string partial = ".out.partial-" + host + "-" + dead,
                    old = ".out.old-" + host + "-" + dead;
  fs::create_directories(dir_ + "/" + partial + "/half");
  std::ofstream(dir_ + "/" + partial + "/half/result.json") << "{";
  fs::create_directories(dir_ + "/" + old);
  std::ofstream(dir_ + "/" + old + "/result.json") << "{}";
  // A live run on another machine sharing the folder, and a name without a
  // host: never removed.
  const std::vector<std::string> kept = {".out.partial-other_node-" + std::to_string(::getpid()),
                                         ".out.partial-" + dead};
  for (const std::string& name : kept) fs::create_directories(dir_ + "/" + name);
  ASSERT_EQ(Run(LIBSPINE_SPINE_BEND, "patient --side right --out out").exit_code, 0);
  EXPECT_FALSE(fs::exists(dir_ + "/" + partial));
  EXPECT_FALSE(fs::exists(dir_ + "/" + old));
  for (const std::string& name : kept) EXPECT_TRUE(fs::exists(dir_ + "/" + name)) << name;
  EXPECT_TRUE(fs::exists(dir_ + "/out/result.json"));
}

// Faults while a tool writes: each leaves nothing half-written visible,
// every input byte as it was, and a rerun that completes.

TEST_F(ToolOutput, AFullDiskWhileWritingLeavesNothingAndTheRerunCompletes) {
  // RLIMIT_FSIZE (ulimit -f, 512-byte blocks in sh) makes every write past
  // 2 KiB fail with EFBIG, as a full disk fails it with ENOSPC, without a
  // mount; SIGXFSZ ignored so the write fails instead of killing the tool.
  const auto before = Tree(dir_);
  const std::string limited = "trap '' XFSZ; ulimit -f 4; exec " + std::string(LIBSPINE_SPINE_BEND);
  const ToolRun run = Run(limited, "patient --side left --out out");
  EXPECT_EQ(run.exit_code, 1) << run.stderr_text;  // a failed computation, not bad input
  EXPECT_NE(run.stderr_text.find("cannot write"), std::string::npos) << run.stderr_text;
  EXPECT_EQ(Tree(dir_), before) << "files changed or left behind";
  ASSERT_EQ(Run(LIBSPINE_SPINE_BEND, "patient --side left --out out").exit_code, 0);
  EXPECT_TRUE(fs::exists(dir_ + "/out/result.json"));
}

TEST_F(ToolOutput, AReadOnlyOutputParentIsBadInputAndNothingChanges) {
  fs::create_directories(dir_ + "/ro");
  fs::permissions(dir_ + "/ro", fs::perms::owner_read | fs::perms::owner_exec |
                                    fs::perms::group_read | fs::perms::group_exec |
                                    fs::perms::others_read | fs::perms::others_exec);
  // Root writes anywhere: run the tool as nobody then (setpriv, util-linux).
  const std::string as_user =
      ::geteuid() == 0 ? "setpriv --reuid=65534 --regid=65534 --clear-groups " : "";
  fs::permissions(dir_, fs::perms::all);  // nobody may enter the test folder
  const auto before = Tree(dir_);
  const ToolRun run = Run(as_user + LIBSPINE_SPINE_BEND, "patient --side left --out ro/out");
  EXPECT_EQ(run.exit_code, 2) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("Permission denied"), std::string::npos) << run.stderr_text;
  EXPECT_EQ(Tree(dir_), before) << "files changed or left behind";
}

TEST_F(ToolOutput, SigtermDuringARunLeavesNothingVisibleAndTheRerunCleansItsStaging) {
  const auto inputs = Tree(patient_);
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (::chdir(dir_.c_str()) != 0) ::_exit(127);
    ::execl(LIBSPINE_SPINE_PERSONALIZE, LIBSPINE_SPINE_PERSONALIZE, "patient", "--out", "out",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Terminate once the staging folder exists: mid-run, before the commit.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  auto staging = [&]() {
    for (const auto& e : fs::directory_iterator(dir_)) {
      if (e.path().filename().string().rfind(".out.partial-", 0) == 0) return true;
    }
    return false;
  };
  while (!staging() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) GTEST_SKIP() << "finished before SIGTERM";
  EXPECT_FALSE(fs::exists(dir_ + "/out")) << "a terminated run's output is visible";
  EXPECT_EQ(Tree(patient_), inputs);
  ASSERT_EQ(Run(LIBSPINE_SPINE_PERSONALIZE, "patient --out out").exit_code, 0);
  EXPECT_TRUE(fs::exists(dir_ + "/out/result.json"));
  EXPECT_FALSE(staging()) << "the terminated run's staging was not cleaned";
}

// spine-ik streams its tables into the staging folder: a run terminated
// while rows are being appended leaves no output, and its staging is
// cleaned by the next run.
TEST_F(ToolOutput, SigtermWhileSpineIkStreamsRowsLeavesNothingVisible) {
  ASSERT_EQ(Run(LIBSPINE_SPINE_AVATAR, "patient --out avatar").exit_code, 0);
  testing::WriteBackAndForthTrc(dir_ + "/trial.trc", 20000, dir_ + "/long.trc");
  const auto inputs = Tree(patient_);
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (::chdir(dir_.c_str()) != 0) ::_exit(127);
    if (!std::freopen("/dev/null", "w", stderr)) ::_exit(127);
    ::execl(LIBSPINE_SPINE_IK, LIBSPINE_SPINE_IK, "avatar/avatar.json", "--markers", "long.trc",
            "--out", "out", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Terminate once poses.csv in the staging folder holds rows (100 kB: ~60
  // frames of 17 rows), long before the 20,000th frame.
  auto staged_rows = [&]() -> std::uintmax_t {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir_, ec)) {
      if (e.path().filename().string().rfind(".out.partial-", 0) != 0) continue;
      const auto size = fs::file_size(e.path() / "poses.csv", ec);
      return ec ? 0 : size;
    }
    return 0;
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (staged_rows() < 100000 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_GE(staged_rows(), 100000u) << "the rows were not streamed into the staging folder";
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) GTEST_SKIP() << "finished before SIGTERM";
  EXPECT_FALSE(fs::exists(dir_ + "/out")) << "a terminated run's output is visible";
  EXPECT_EQ(Tree(patient_), inputs);
  ASSERT_EQ(Run(LIBSPINE_SPINE_IK, "avatar/avatar.json --markers trial.trc --out out").exit_code,
            0);
  EXPECT_TRUE(fs::exists(dir_ + "/out/poses.sto"));
  EXPECT_EQ(staged_rows(), 0u) << "the terminated run's staging was not cleaned";
}

TEST_F(ToolOutput, AFullDiskWhileSpineIkStreamsLeavesNothingAndTheRerunCompletes) {
  ASSERT_EQ(Run(LIBSPINE_SPINE_AVATAR, "patient --out avatar").exit_code, 0);
  const auto before = Tree(dir_);
  // 2 KiB a file (see AFullDiskWhileWritingLeavesNothingAndTheRerunCompletes):
  // poses.csv passes it within the first frames.
  const std::string limited = "trap '' XFSZ; ulimit -f 4; exec " + std::string(LIBSPINE_SPINE_IK);
  const ToolRun run = Run(limited, "avatar/avatar.json --markers trial.trc --out out");
  EXPECT_EQ(run.exit_code, 1) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("cannot write"), std::string::npos) << run.stderr_text;
  EXPECT_EQ(Tree(dir_), before) << "files changed or left behind";
  ASSERT_EQ(Run(LIBSPINE_SPINE_IK, "avatar/avatar.json --markers trial.trc --out out").exit_code,
            0);
  EXPECT_TRUE(fs::exists(dir_ + "/out/poses.csv"));
}

}  // namespace
}  // namespace spine
