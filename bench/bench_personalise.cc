// Benchmark: a full personalisation (both sides) per patient on a phantom
// cohort, wall time and equilibrium solves, with one bending solve of the
// same patients as the yardstick (ratio printed).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "io/tables.h"
#include "personalisation/personalisation.h"
#include "phantom/phantom_patient.h"
#include "summary_stats.h"

int main(int argc, char** argv) {
  const int patients = argc > 1 ? std::atoi(argv[1]) : 20;
  const spine::StiffnessTable stiffness =
      spine::LoadStiffnessTable(spine::DefaultStiffnessTablePath());
  const spine::MorphometryTable morphometry =
      spine::LoadMorphometryTable(spine::DefaultMorphometryPath());
  using Clock = std::chrono::steady_clock;
  for (auto protocol :
       {spine::PersonalisationProtocol::kSequential, spine::PersonalisationProtocol::kJoint}) {
    std::vector<double> fit_s, bend_s;
    std::vector<int> solves;
    for (int i = 0; i < patients; ++i) {
      spine::PhantomOptions o;
      o.seed = 9000 + i;
      const spine::Phantom phantom = spine::MakePhantom(o, stiffness, morphometry);
      const spine::SpineModel model =
          spine::BuildSpineModel(phantom.patient, stiffness, morphometry);
      spine::PersonalisationOptions options;
      options.protocol = protocol;
      const auto t0 = Clock::now();
      const spine::PersonalisationResult r =
          spine::PersonaliseStiffness(model, phantom.patient, options);
      fit_s.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
      solves.push_back(r.equilibrium_solves);
      spine::LateralBendingSimulator simulator(model);
      spine::BendingOptions bo;
      bo.target_amplitude_rad = phantom.patient.left_bending->amplitude_rad;
      const auto t1 = Clock::now();
      simulator.Solve(bo);
      bend_s.push_back(std::chrono::duration<double>(Clock::now() - t1).count());
    }
    using spine::bench::UpperMedian;
    const double fit = UpperMedian(fit_s), bend = UpperMedian(bend_s);
    const double fit_max = *std::max_element(fit_s.begin(), fit_s.end());
    std::printf(
        "%s personalisation over %d phantom patients: median %.1f ms per patient (max %.1f ms), "
        "median %d equilibrium solves; one bending solve from standing %.2f ms; ratio %.0f\n",
        spine::ProtocolName(protocol).c_str(), patients, 1e3 * fit, 1e3 * fit_max,
        UpperMedian(solves), 1e3 * bend, fit / bend);
    std::printf("  target < 500 ms per patient: %s\n", fit < 0.5 ? "met" : "NOT met");
  }
  return 0;
}
