// Benchmark: one lateral-bending equilibrium solve of the example patient,
// median over runs, against one realize(Dynamics) of the same system.
#include <chrono>
#include <cstdio>
#include <vector>

#include "core/units.h"
#include "io/patient_json.h"
#include "io/tables.h"
#include "simulation/lateral_bending.h"
#include "summary_stats.h"

int main(int argc, char** argv) {
  const std::string patient_dir =
      argc > 1 ? argv[1] : spine::ShareDirectory() + "/examples/example01";
  const spine::Patient patient = spine::ReadPatient(patient_dir);
  const spine::SpineModel model =
      spine::BuildSpineModel(patient, spine::LoadStiffnessTable(spine::DefaultStiffnessTablePath()),
                             spine::LoadMorphometryTable(spine::DefaultMorphometryPath()));
  spine::LateralBendingSimulator simulator(model);
  using Clock = std::chrono::steady_clock;
  constexpr int kRuns = 200;
  std::vector<double> solve_s, realize_s;
  int iterations = 0;
  for (int run = 0; run < kRuns; ++run) {
    spine::BendingOptions options;
    options.side = run % 2 ? spine::Side::kRight : spine::Side::kLeft;
    options.target_amplitude_rad =
        spine::units::DegToRad(options.side == spine::Side::kLeft ? 18.0 : 16.0);
    const auto t0 = Clock::now();
    const spine::BendingSummary s = simulator.Solve(options);
    solve_s.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    iterations = s.newton_iterations;
    spine::EquilibriumPoint x = s.solution;
    x.r_F_rad[run % spine::kNumJoints].x() += 1e-9;  // force a fresh realization
    const auto t1 = Clock::now();
    simulator.RealizeDynamics(x);
    realize_s.push_back(std::chrono::duration<double>(Clock::now() - t1).count());
  }
  const double solve = spine::bench::UpperMedian(solve_s),
               realize = spine::bench::UpperMedian(realize_s);
  std::printf("bending solve (from standing, %d Newton iterations): median %.3f ms over %d runs\n",
              iterations, 1e3 * solve, kRuns);
  std::printf("realize(Dynamics) yardstick: median %.2f us\n", 1e6 * realize);
  std::printf("ratio solve / realize(Dynamics): %.0f\n", solve / realize);
  std::printf("target < 5 ms: %s\n", solve < 5e-3 ? "met" : "NOT met");
  return 0;
}
