// spine-ik's memory and throughput against the length of the trial: peak
// resident memory and frames per second of the streamed step (RunIkStep,
// what spine-ik runs) and of the whole-trial path it replaced (ReadTrc,
// RunIkTrial, the tables built as strings), on the same generated trials,
// in one run.
//
//   bench_ik_stream [--frames N]... [--no-in-memory] [--tool PATH] [--keep DIR]
//
// The avatar is spine-avatar's of share/examples/phantom01; each trial is
// phantom01's trials/lateral_bending.trc (401 frames, 100 Hz, 18 markers)
// played forward and back to N frames (testing/long_trial.h). Every run is a
// fresh process (this program re-executed, or --tool PATH, e.g. another
// build's spine-ik), whose peak RSS is wait4's ru_maxrss; frames/s is N over
// the process's wall time (reading, solving, writing). The streamed and the
// whole-trial outputs are compared byte for byte. Default N: 10000 and
// 100000 (about six minutes in all on two cores).
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "core/output_dir.h"
#include "core/output_policy.h"
#include "core/share_directory.h"
#include "core/version.h"
#include "ik/avatar_model.h"
#include "ik/ik_trial.h"
#include "ik/marker_matching.h"
#include "io/avatar_file.h"
#include "io/ik_report.h"
#include "io/trc.h"
#include "pipeline/avatar_step.h"
#include "testing/long_trial.h"

namespace {

namespace fs = std::filesystem;

// The whole-trial path, as spine-ik ran it before it streamed: the trial,
// every frame's result and every table in memory at once.
void RunInMemory(const std::string& avatar_path, const std::string& trc_path,
                 const std::string& out_dir) {
  const spine::AvatarFile avatar = spine::ReadAvatarFile(avatar_path);
  spine::OutputPolicy policy;
  policy.tool = "spine-ik";
  spine::OutputDirectory out(out_dir, policy.WithInputs({avatar_path, trc_path, avatar.patient_path,
                                                         avatar.stiffness_path}));
  const spine::AvatarModel model = spine::MakeAvatarModel(avatar);
  const spine::MarkerTrial trial = spine::ReadTrc(trc_path);
  spine::CheckTrialMarkerScale(model, trial, spine::MatchTrialMarkers(model, trial), trc_path);
  spine::IkTrialRunOptions options;
  options.ik = avatar.ik_options;
  const spine::IkTrialRun run = spine::RunIkTrial(model, trial, options);
  out.WriteFile("poses.csv", spine::IkPosesToCsv(model, trial, run));
  out.WriteFile("poses.sto", spine::IkPosesToSto(model, trial, run));
  out.WriteFile("marker_errors.csv", spine::IkMarkerErrorsToCsv(model, trial, run));
  out.WriteFile("result.json",
                spine::IkTrialSummaryToJson(model, trc_path, spine::SummarizeIkTrial(trial, run),
                                            spine::Version()));
  out.Commit();
}

void RunStreamed(const std::string& avatar_path, const std::string& trc_path,
                 const std::string& out_dir) {
  spine::OutputPolicy policy;
  policy.tool = "spine-ik";
  spine::RunIkStep(avatar_path, trc_path, spine::IkStepOptions(), out_dir, policy);
}

struct Measured {
  int exit_code = -1;
  double wall_s = 0.0;
  double peak_rss_MB = 0.0;
};

// Runs argv in a fresh process, stderr to `log`.
Measured Measure(const std::vector<std::string>& argv, const std::string& log) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (!std::freopen(log.c_str(), "w", stderr)) ::_exit(127);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  int status = 0;
  struct rusage usage = {};
  ::wait4(pid, &status, 0, &usage);
  Measured m;
  m.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  m.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  m.peak_rss_MB = usage.ru_maxrss / 1024.0;  // kB on Linux
  return m;
}

std::string Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 6 && std::string(argv[1]) == "--child") {
    try {
      const std::string mode = argv[2];
      if (mode == "stream") {
        RunStreamed(argv[3], argv[4], argv[5]);
      } else {
        RunInMemory(argv[3], argv[4], argv[5]);
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_ik_stream: %s\n", e.what());
      return 1;
    }
    return 0;
  }
  std::vector<int> frames;
  bool in_memory = true;
  std::string tool, keep;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--frames" && has_value) {
      frames.push_back(std::atoi(argv[++i]));
    } else if (arg == "--no-in-memory") {
      in_memory = false;
    } else if (arg == "--tool" && has_value) {
      tool = argv[++i];
    } else if (arg == "--keep" && has_value) {
      keep = argv[++i];
    } else {
      std::fprintf(stderr,
                   "usage: bench_ik_stream [--frames N]... [--no-in-memory] [--tool PATH] "
                   "[--keep DIR]\n");
      return 2;
    }
  }
  if (frames.empty()) frames = {10000, 100000};
  for (int n : frames) {
    if (n < 2) {
      std::fprintf(stderr, "bench_ik_stream: --frames must be at least 2\n");
      return 2;
    }
  }
  const fs::path dir =
      keep.empty() ? fs::temp_directory_path() / ("bench_ik_stream_" + std::to_string(::getpid()))
                   : fs::path(keep);
  fs::create_directories(dir);
  const std::string phantom = spine::ShareDirectory() + "/examples/phantom01";
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  {
    spine::OutputPolicy policy;
    policy.tool = "spine-avatar";
    policy.overwrite = true;
    spine::RunAvatarStep(phantom, spine::AvatarStepOptions(), (dir / "avatar").string(), policy);
  }
  const std::string avatar = (dir / "avatar" / "avatar.json").string();

  std::printf("| path | frames | TRC MB | wall s | frames/s | peak RSS MB | exit |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|\n");
  bool identical = true;
  for (int n : frames) {
    const std::string trc = (dir / ("trial_" + std::to_string(n) + ".trc")).string();
    spine::testing::WriteBackAndForthTrc(phantom + "/trials/lateral_bending.trc", n, trc);
    const double trc_MB = static_cast<double>(fs::file_size(trc)) / (1 << 20);
    struct Path {
      std::string name;
      std::vector<std::string> argv;
      std::string out;
    };
    std::vector<Path> paths;
    const std::string tag = std::to_string(n);
    paths.push_back({"streamed (RunIkStep)",
                     {self, "--child", "stream", avatar, trc, (dir / ("stream_" + tag)).string()},
                     (dir / ("stream_" + tag)).string()});
    if (in_memory) {
      paths.push_back({"whole trial in memory",
                       {self, "--child", "memory", avatar, trc, (dir / ("memory_" + tag)).string()},
                       (dir / ("memory_" + tag)).string()});
    }
    if (!tool.empty()) {
      paths.push_back({tool,
                       {tool, avatar, "--markers", trc, "--out", (dir / ("tool_" + tag)).string()},
                       (dir / ("tool_" + tag)).string()});
    }
    for (const Path& p : paths) {
      fs::remove_all(p.out);
      const Measured m = Measure(p.argv, p.out + ".log");
      std::printf("| %s | %d | %.1f | %.1f | %.0f | %.1f | %d |\n", p.name.c_str(), n, trc_MB,
                  m.wall_s, n / m.wall_s, m.peak_rss_MB, m.exit_code);
      std::fflush(stdout);
    }
    for (std::size_t k = 1; k < paths.size(); ++k) {
      for (const char* file : {"poses.csv", "poses.sto", "marker_errors.csv"}) {
        if (Slurp(fs::path(paths[0].out) / file) != Slurp(fs::path(paths[k].out) / file)) {
          std::printf("%d frames: %s of '%s' differs from the streamed one\n", n, file,
                      paths[k].name.c_str());
          identical = false;
        }
      }
    }
    for (const Path& p : paths) fs::remove_all(p.out);
    fs::remove(trc);
  }
  std::printf("\nTables of every path %s\n",
              identical ? "byte-identical to the streamed ones" : "DIFFER (see above)");
  if (keep.empty()) fs::remove_all(dir);
  return identical ? 0 : 1;
}
