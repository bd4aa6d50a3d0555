// Benchmark: marker IK of a synthetic trial (a smooth lateral bending of the
// example patient's avatar, the 18 radio-opaque markers of the 2023 paper with
// 1 mm noise) by the Ipopt IK and by its SimTK::Assembler peer, in one run:
// frames per second, marker RMS, vertebral position error, and their ratio.
//
//   bench_ik [--frames N] [--lambda L] [--ipopt-tol T]... [--peer-accuracy A]...
//            [PATIENT_DIR]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <random>
#include <string>
#include <vector>

#include "core/rotation.h"
#include "ik/assembler_ik.h"
#include "ik/avatar_marker_sets.h"
#include "ik/marker_ik.h"
#include "ik/synthetic_motion.h"
#include "io/patient_json.h"
#include "io/tables.h"
#include "io/units.h"

namespace {

constexpr double kRate_Hz = 60.0;
constexpr double kPeriod_s = 5.0;            // one left-right bending cycle
constexpr double kBendAmplitude_deg = 20.0;  // T1 tilt toward each side
constexpr double kPelvisSway_m = 0.01;       // lateral pelvis shift
constexpr double kPelvisTurn_deg = 2.0;      // pelvis axial rotation
constexpr double kNoise_m = 1e-3;            // per coordinate, Gaussian

struct Trial {
  std::vector<spine::MarkerFrame> measured;
  std::vector<spine::AvatarBodyFrames> truth;
};

Trial MakeTrial(const spine::AvatarModel& model, int frames) {
  Trial trial;
  std::mt19937 rng(20240611);
  std::normal_distribution<double> noise(0.0, kNoise_m);
  for (int f = 0; f < frames; ++f) {
    const double phase = 2.0 * spine::units::kPi * (f / kRate_Hz) / kPeriod_s;
    spine::AvatarPose pose = spine::LateralBendingPose(
        model, spine::units::DegToRad(kBendAmplitude_deg) * std::sin(phase));
    pose.X_G_P.translation().y() += kPelvisSway_m * std::sin(phase);
    pose.X_G_P.linear() =
        spine::ExpSO3(
            Eigen::Vector3d(0.0, 0.0, spine::units::DegToRad(kPelvisTurn_deg) * std::cos(phase))) *
        pose.X_G_P.linear();
    trial.truth.push_back(model.CalcBodyFrames(pose));
    spine::MarkerFrame markers = model.CalcMarkerPositions(trial.truth.back());
    for (auto& p : markers) p += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    trial.measured.push_back(std::move(markers));
  }
  return trial;
}

struct Run {
  std::string name;
  double wall_s = 0.0, cpu_s = 0.0;
  int converged = 0;
  double iterations = 0.0;
  double marker_rms_m = 0.0;      // mean over frames
  double vertebra_error_m = 0.0;  // mean over frames and T1..L5
  double vertebra_max_m = 0.0;
  std::vector<spine::AvatarBodyFrames> poses;
};

template <typename Solver>
Run Solve(const std::string& name, Solver& solver, const Trial& trial) {
  Run run;
  run.name = name;
  std::vector<spine::IkFrameResult> results;
  results.reserve(trial.measured.size());
  const auto wall0 = std::chrono::steady_clock::now();
  const std::clock_t cpu0 = std::clock();
  for (const auto& frame : trial.measured) results.push_back(solver.SolveFrame(frame));
  run.cpu_s = double(std::clock() - cpu0) / CLOCKS_PER_SEC;
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  for (size_t f = 0; f < results.size(); ++f) {
    const spine::IkFrameResult& r = results[f];
    run.converged += r.status == spine::IkFrameStatus::kConverged;
    run.iterations += r.iterations;
    run.marker_rms_m += r.marker_rms_m;
    for (int v = 0; v < spine::kNumVertebrae; ++v) {
      const double e = (r.X_G_B[v].translation() - trial.truth[f][v].translation()).norm();
      run.vertebra_error_m += e;
      run.vertebra_max_m = std::max(run.vertebra_max_m, e);
    }
    run.poses.push_back(r.X_G_B);
  }
  const double n = static_cast<double>(results.size());
  run.iterations /= n;
  run.marker_rms_m /= n;
  run.vertebra_error_m /= n * spine::kNumVertebrae;
  return run;
}

double MeanVertebraDifference(const Run& a, const Run& b) {
  double sum = 0.0;
  for (size_t f = 0; f < a.poses.size(); ++f) {
    for (int v = 0; v < spine::kNumVertebrae; ++v)
      sum += (a.poses[f][v].translation() - b.poses[f][v].translation()).norm();
  }
  return sum / (a.poses.size() * spine::kNumVertebrae);
}

void Print(const Run& r, int frames) {
  std::printf(
      "%-34s %8.1f fps (%6.2f ms/frame wall, %6.2f cpu)  %4d/%d converged  %7.1f it/frame  "
      "marker RMS %.3f mm  vertebra error mean %.3f mm max %.3f mm\n",
      r.name.c_str(), frames / r.wall_s, 1e3 * r.wall_s / frames, 1e3 * r.cpu_s / frames,
      r.converged, frames, r.iterations, 1e3 * r.marker_rms_m, 1e3 * r.vertebra_error_m,
      1e3 * r.vertebra_max_m);
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 600;
  double lambda = 1e-5;
  std::vector<double> accuracies, tolerances;
  std::string patient_dir = spine::ShareDirectory() + "/examples/example01";
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--frames" && i + 1 < argc) {
      frames = std::atoi(argv[++i]);
    } else if (arg == "--lambda" && i + 1 < argc) {
      lambda = std::atof(argv[++i]);
    } else if (arg == "--ipopt-tol" && i + 1 < argc) {
      tolerances.push_back(std::atof(argv[++i]));
    } else if (arg == "--peer-accuracy" && i + 1 < argc) {
      accuracies.push_back(std::atof(argv[++i]));
    } else {
      patient_dir = arg;
    }
  }
  // Simbody's default accuracy, two tighter ones, the peer's default; Ipopt's
  // default tolerance and a tracking one (one Gauss-Newton step fewer).
  if (accuracies.empty()) accuracies = {1e-3, 1e-4, 1e-6, spine::kDefaultAssemblerAccuracy};
  if (tolerances.empty()) tolerances = {spine::MarkerIkOptions().tolerance, 1e-2};

  const spine::AvatarModel model(
      spine::ReadPatient(patient_dir),
      spine::LoadAvatarStiffnessTable(spine::DefaultAvatarStiffnessPath()),
      spine::MakeRadioOpaqueMarkerSet());
  const Trial trial = MakeTrial(model, frames);
  spine::MarkerIkOptions options;
  options.lambda_m2_per_J = lambda;
  std::printf(
      "avatar of %s, %d markers; %d frames at %.0f Hz of lateral bending +-%.0f deg, noise %.1f "
      "mm; "
      "lambda %.1e m^2/J\n",
      model.patient_id().c_str(), model.num_markers(), frames, kRate_Hz, kBendAmplitude_deg,
      1e3 * kNoise_m, lambda);

  std::vector<Run> ipopt_runs;
  for (double tolerance : tolerances) {
    options.tolerance = tolerance;
    spine::AvatarIkSolver ipopt(model, options);
    char name[64];
    std::snprintf(name, sizeof name, "Ipopt IK (tol %.0e)", tolerance);
    ipopt_runs.push_back(Solve(name, ipopt, trial));
    Print(ipopt_runs.back(), frames);
  }
  for (double accuracy : accuracies) {
    spine::AssemblerIkSolver peer(model, options, accuracy);
    char name[64];
    std::snprintf(name, sizeof name, "SimTK::Assembler (accuracy %.0e)", accuracy);
    const Run peer_run = Solve(name, peer, trial);
    Print(peer_run, frames);
    for (const Run& ipopt_run : ipopt_runs) {
      const double rate_ratio = peer_run.wall_s / ipopt_run.wall_s;
      const double error_ratio = ipopt_run.vertebra_error_m / peer_run.vertebra_error_m;
      // The target: at least twice the frame rate at equal or better error
      // (equal: within 1%, the spread of the error across tolerances).
      const bool met = rate_ratio >= 2.0 && error_ratio <= 1.01;
      std::printf(
          "  %-26s vs this: frame rate x%.2f, vertebra error x%.3f, mean vertebra "
          "difference %.4f mm; target %s\n",
          ipopt_run.name.c_str(), rate_ratio, error_ratio,
          1e3 * MeanVertebraDifference(ipopt_run, peer_run), met ? "met" : "NOT met");
    }
  }
  return 0;
}
