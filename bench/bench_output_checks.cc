// What the output-safety checks cost spine-bend, against the bend itself, in
// one run: the median over runs of
//   checks   OutputDirectory on the target (CheckOutputFolder, dead-staging
//            scan, staging folder, SetRunInputs: the SHA-256 of every input
//            file), an empty result.json (envelope and provenance), the
//            marker, CheckOutputFolder again and the rename (Commit);
//   check    CheckOutputFolder alone, on the target holding its own output;
//   hash     SetRunInputs alone (the patient folder, the tables);
//   compute  the bend without an output folder: BuildSpineModel,
//            SimulateBending, result.json and poses.csv as strings;
//   bend     RunBendStep, everything spine-bend does after reading its
//            inputs (checks and compute together).
// Each is timed in a fresh process (forked after the inputs are read), as a
// tool runs: no digest is cached from an earlier run. From the second run on
// every target holds its own previous output, as a rerun does.
//
//   bench_output_checks [--runs N] [PATIENT_DIR]     (default 21, phantom01)
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/output_dir.h"
#include "core/output_policy.h"
#include "core/provenance.h"
#include "core/share_directory.h"
#include "core/version.h"
#include "io/bending_report_json.h"
#include "io/internal/result_envelope.h"
#include "model/spine_model.h"
#include "pipeline/steps.h"
#include "simulation/bend_patient.h"
#include "simulation/lateral_bending.h"
#include "summary_stats.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// Seconds `work` takes in a forked child (NaN if the child fails).
double TimeInChild(const std::function<void()>& work) {
  int fds[2];
  if (::pipe(fds) != 0) return std::nan("");
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    double seconds = std::nan("");
    try {
      const auto t0 = Clock::now();
      work();
      seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_output_checks: %s\n", e.what());
    }
    const bool written = ::write(fds[1], &seconds, sizeof seconds) == sizeof seconds;
    ::_exit(written ? 0 : 1);
  }
  ::close(fds[1]);
  double seconds = std::nan("");
  if (::read(fds[0], &seconds, sizeof seconds) != sizeof seconds) seconds = std::nan("");
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return seconds;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 21;
  std::string patient_dir = spine::ShareDirectory() + "/examples/phantom01";
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--runs" && i + 1 < argc) {
      runs = std::atoi(argv[++i]);
    } else if (!arg.empty() && arg[0] != '-') {
      patient_dir = arg;
    } else {
      std::fprintf(stderr, "usage: bench_output_checks [--runs N] [PATIENT_DIR]\n");
      return 2;
    }
  }
  if (runs < 1) {
    std::fprintf(stderr, "bench_output_checks: --runs must be at least 1\n");
    return 2;
  }
  const char* const tool_argv[] = {"spine-bend", patient_dir.c_str(), "--side", "left", "--out",
                                   "X"};
  spine::SetCommandLine("spine-bend", 6, tool_argv);
  const spine::StepInputs inputs = spine::LoadStepInputs(patient_dir);
  spine::OutputPolicy policy;
  policy.tool = "spine-bend";
  const spine::OutputPolicy with_inputs = policy.WithInputs(inputs.paths);
  const fs::path dir =
      fs::temp_directory_path() / ("bench_output_checks_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string checks_out = (dir / "checks").string(), bend_out = (dir / "bend").string();

  std::vector<double> checks_s, check_s, hash_s, compute_s, bend_s;
  for (int run = 0; run < runs; ++run) {
    checks_s.push_back(TimeInChild([&]() {
      spine::OutputDirectory out(checks_out, with_inputs);
      out.WriteFile("result.json",
                    spine::ResultEnvelope("libspine-bending-result", 1, spine::Version()).dump(2));
      out.Commit();
    }));
    check_s.push_back(TimeInChild([&]() { spine::CheckOutputFolder(checks_out, with_inputs); }));
    hash_s.push_back(TimeInChild([&]() { spine::SetRunInputs(inputs.paths, checks_out); }));
    compute_s.push_back(TimeInChild([&]() {
      const spine::SpineModel model =
          spine::BuildSpineModel(inputs.patient, inputs.stiffness, inputs.morphometry);
      spine::LateralBendingSimulator simulator(model);
      const spine::BendingReport report =
          spine::SimulateBending(model, simulator, inputs.patient, spine::Side::kLeft,
                                 spine::MeasuredAmplitude(inputs.patient, spine::Side::kLeft));
      const std::string json = spine::BendingReportToJson(model, report, spine::Version());
      const std::string csv = spine::BendingPosesToCsv(model, report);
      if (json.empty() || csv.empty()) std::abort();
    }));
    bend_s.push_back(TimeInChild(
        [&]() { spine::RunBendStep(inputs, spine::Side::kLeft, std::nullopt, bend_out, policy); }));
  }
  fs::remove_all(dir);

  auto ms = [](const std::vector<double>& s) { return 1e3 * spine::bench::UpperMedian(s); };
  std::printf("spine-bend %s --side left, median of %d runs, each a fresh process\n\n",
              patient_dir.c_str(), runs);
  std::printf("| part | median ms |\n|---|---:|\n");
  std::printf("| checks + staging + marker + commit (empty result) | %.2f |\n", ms(checks_s));
  std::printf("| of which CheckOutputFolder (once) | %.2f |\n", ms(check_s));
  std::printf("| of which SetRunInputs (SHA-256 of the inputs) | %.2f |\n", ms(hash_s));
  std::printf("| compute (model, bend, result as strings) | %.2f |\n", ms(compute_s));
  std::printf("| RunBendStep (all of it) | %.2f |\n", ms(bend_s));
  std::printf("\nchecks / RunBendStep = %.3f; checks / compute = %.3f\n", ms(checks_s) / ms(bend_s),
              ms(checks_s) / ms(compute_s));
  return 0;
}
