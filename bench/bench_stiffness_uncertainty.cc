// Calibration of the personalised stiffness's reported uncertainty on a
// phantom cohort against its hidden truth, per protocol: the error of ln
// alpha, the share of true factors within the reported 2 SD, the share
// flagged well determined and how many of those miss the truth, the
// classes, fits at a bound, statuses and time per patient (the joint
// protocol is the in-run yardstick). docs/personalisation.md.
//
// Usage: bench_stiffness_uncertainty [PATIENTS=30] [FIRST_SEED=6000]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "discovery/all_observables_fit.h"
#include "io/tables.h"
#include "personalisation/personalisation.h"
#include "phantom/phantom_patient.h"
#include "summary_stats.h"

int main(int argc, char** argv) {
  const int patients = argc > 1 ? std::atoi(argv[1]) : 30;
  const int first_seed = argc > 2 ? std::atoi(argv[2]) : 6000;
  const spine::StiffnessTable stiffness =
      spine::LoadStiffnessTable(spine::DefaultStiffnessTablePath());
  const spine::MorphometryTable morphometry =
      spine::LoadMorphometryTable(spine::DefaultMorphometryPath());
  std::vector<spine::Phantom> phantoms;
  for (int i = 0; i < patients; ++i) {
    spine::PhantomOptions o;
    o.seed = static_cast<uint64_t>(first_seed + i);
    phantoms.push_back(spine::MakePhantom(o, stiffness, morphometry));
  }
  using Clock = std::chrono::steady_clock;
  std::printf("%d phantoms, seeds %d-%d (no hidden effect)\n", patients, first_seed,
              first_seed + patients - 1);
  std::printf(
      "| protocol | median |ln err| | 90th pct | truth within 2 SD | well determined | of those, "
      "truth outside 2 SD | undetermined | at a bound | not converged | median s | max s |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|\n");
  const spine::ModelBuilder build = [&](const spine::Patient& p, const spine::ModelOptions& mo) {
    return spine::BuildSpineModel(p, stiffness, morphometry, mo);
  };
  for (auto protocol :
       {spine::PersonalisationProtocol::kSequential, spine::PersonalisationProtocol::kJoint,
        spine::PersonalisationProtocol::kAllObservables}) {
    std::vector<double> err, seconds;
    int max_iterations = 0;
    int factors = 0, covered = 0, well = 0, well_missed = 0, undetermined = 0, at_bound = 0,
        failed = 0;
    for (const spine::Phantom& phantom : phantoms) {
      const spine::SpineModel model =
          spine::BuildSpineModel(phantom.patient, stiffness, morphometry);
      spine::PersonalisationOptions options;
      options.protocol = protocol;
      options.rebuild_model = build;
      const auto t0 = Clock::now();
      const spine::PersonalisationResult r =
          protocol == spine::PersonalisationProtocol::kAllObservables
              ? spine::PersonaliseFromAllObservables(phantom.patient, build, options)
              : spine::PersonaliseStiffness(model, phantom.patient, options);
      seconds.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
      max_iterations = std::max(max_iterations, r.ipopt_iterations);
      if (!r.IsSolutionUsable()) {
        ++failed;
        std::fprintf(stderr, "seed %llu, %s: %s: %s\n",
                     static_cast<unsigned long long>(phantom.truth.seed),
                     spine::ProtocolName(protocol).c_str(),
                     spine::PersonalisationStatusName(r.status).c_str(), r.message.c_str());
      }
      for (int k = 0; k < spine::kNumSegmentKinds; ++k) {
        const spine::SegmentFit& f = r.segments[k];
        if (!f.fitted) continue;
        ++factors;
        const double e = std::abs(std::log(f.alpha / phantom.truth.alpha[k]));
        err.push_back(e);
        const bool in = e <= options.interval_sds * f.log_sd;
        if (!in && std::getenv("BENCH_VERBOSE")) {
          std::fprintf(stderr, "  miss: seed %llu %s k=%d alpha %.3f truth %.3f sd %.3f z %.1f%s\n",
                       static_cast<unsigned long long>(phantom.truth.seed),
                       spine::ProtocolName(protocol).c_str(), k, f.alpha, phantom.truth.alpha[k],
                       f.log_sd, e / f.log_sd, f.at_bound ? " at bound" : "");
        }
        covered += in;
        well += f.well_determined;
        well_missed += f.well_determined && !in;
        undetermined += f.flexibility == spine::Flexibility::kUndetermined;
        at_bound += f.at_bound;
      }
    }
    std::vector<double> sorted = err;
    std::sort(sorted.begin(), sorted.end());
    const double p90 =
        sorted[std::min(sorted.size() - 1, static_cast<size_t>(0.9 * sorted.size()))];
    std::printf("| %s | %.2f | %.2f | %d/%d | %d/%d | %d | %d | %d | %d | %.2f | %.2f |\n",
                spine::ProtocolName(protocol).c_str(), spine::bench::UpperMedian(err), p90, covered,
                factors, well, factors, well_missed, undetermined, at_bound, failed,
                spine::bench::UpperMedian(seconds),
                *std::max_element(seconds.begin(), seconds.end()));
    std::fprintf(stderr, "%s: most Ipopt iterations of a patient (all stages) %d\n",
                 spine::ProtocolName(protocol).c_str(), max_iterations);
  }
  return 0;
}
