// Benchmark of spine-ik's marker IK (Ipopt): the frame-by-frame filter, the
// window smoother and the SimTK::Assembler peer on the same phantom
// lateral-bending trial, in one run: frames per second (wall and CPU),
// converged frames, mean marker RMS and mean 3D vertebral error against the
// phantom's truth, and the frame-rate and error ratios.
//
//   bench_ik [--frames N] [--cycles C] [--seed S] [--lambda L] [--temporal-sd S]
//            [--ipopt-tol T]... [--reference-tol T] [--peer-accuracy A]...
//            [--no-peer] [--no-predict] [--linear-solver dense|mumps]
//            [--window-frames F] [--window-overlap O] [--no-smoother]
//            [--ipopt-option "NAME VALUE"]...
//
// The trial: the phantom of seed S (3 = share/examples/phantom01), its
// back-surface scan and radio-opaque markers, and MakeLateralBendingTrial at
// 100 Hz with duration (N - 1) / 100 s, i.e. N frames of C bending cycles
// (default 1: one 60-s cycle; 15 gives phantom01's 4-s cycles), with its soft-tissue artefact,
// noise, missing samples and gap. The avatar is BuildAvatar with spine-avatar's defaults (18 rigged
// skin markers); both solvers get the same avatar, markers, weights, exclusions, regularisation and
// warm-start rule, and the same temporal prior (--temporal-sd, mm or mrad per sqrt(s); default
// spine-ik's MarkerIkOptions). Default N = 6000 (one 60-s cycle, several minutes); ctest runs
// only `--frames 30` as a smoke test (not timed).
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "ik/avatar_builder.h"
#include "ik/avatar_stiffness.h"
#include "ik/ik_frame.h"
#include "ik/marker_ik.h"
#include "ik/marker_matching.h"
#include "ik/window_smoother.h"
#include "io/tables.h"
#include "phantom/marker_protocol.h"
#include "phantom/marker_trial.h"
#include "phantom/phantom_patient.h"
#include "testing/assembler_ik.h"

namespace {

constexpr double kRate_Hz = 100.0;
// Two mean vertebral errors closer than this (relative) count as equal: the
// spread of the error over Ipopt tolerances that all reach the optimum.
constexpr double kEqualErrorTolerance = 0.01;

struct Run {
  std::string name;
  double wall_s = 0.0, cpu_s = 0.0;
  int frames = 0, converged = 0, predicted = 0;
  double iterations = 0.0;
  double marker_rms_m = 0.0;      // mean over converged frames
  double vertebra_error_m = 0.0;  // mean over converged frames and T1..L5
  double vertebra_max_m = 0.0;
  double objective_m2 = 0.0;                                  // mean over converged frames
  std::array<double, spine::kNumVertebrae> per_vertebra_m{};  // mean over converged frames
  std::vector<spine::IkFrameResult> results;

  double fps() const { return frames / wall_s; }
  double cpu_fps() const { return frames / cpu_s; }
};

// Iterations, convergence, marker RMS, objective and the vertebral error
// against the phantom's truth of the frames in run->results.
void SummarizeFrames(const spine::PhantomMarkerTrial& trial, Run* out) {
  Run& run = *out;
  for (size_t f = 0; f < run.results.size(); ++f) {
    const spine::IkFrameResult& r = run.results[f];
    run.iterations += r.iterations;
    if (r.status != spine::IkFrameStatus::kConverged) continue;
    ++run.converged;
    run.marker_rms_m += r.marker_rms_m;
    run.objective_m2 += r.objective_m2;
    for (int v = 0; v < spine::kNumVertebrae; ++v) {
      const double e = (r.X_G_B[v].translation() - trial.X_G_V[f][v].translation()).norm();
      run.vertebra_error_m += e;
      run.per_vertebra_m[v] += e;
      run.vertebra_max_m = std::max(run.vertebra_max_m, e);
    }
  }
  for (double& e : run.per_vertebra_m) e /= std::max(run.converged, 1);
  run.iterations /= run.frames;
  const double n = std::max(run.converged, 1);
  run.marker_rms_m /= n;
  run.objective_m2 /= n;
  run.vertebra_error_m /= n * spine::kNumVertebrae;
}

template <typename Solver>
Run Solve(const std::string& name, Solver& solver, const std::vector<spine::MarkerFrame>& measured,
          const spine::PhantomMarkerTrial& trial) {
  solver.SetFrameRate(kRate_Hz);
  Run run;
  run.name = name;
  run.frames = static_cast<int>(measured.size());
  run.results.reserve(measured.size());
  const auto wall0 = std::chrono::steady_clock::now();
  const std::clock_t cpu0 = std::clock();
  for (const auto& frame : measured) run.results.push_back(solver.SolveFrame(frame));
  run.cpu_s = double(std::clock() - cpu0) / CLOCKS_PER_SEC;
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  run.predicted = solver.num_predicted_starts();
  SummarizeFrames(trial, &run);
  return run;
}

// The window smoother over the same frames, timed the same way.
Run Smooth(const std::string& name, const spine::AvatarModel& model,
           const spine::MarkerIkOptions& options, const spine::IkWindowOptions& window,
           const std::vector<spine::MarkerFrame>& measured,
           const spine::PhantomMarkerTrial& trial) {
  Run run;
  run.name = name;
  run.frames = static_cast<int>(measured.size());
  run.results.reserve(measured.size());
  const auto wall0 = std::chrono::steady_clock::now();
  const std::clock_t cpu0 = std::clock();
  spine::IkWindowSmoother smoother(model, options, window, kRate_Hz);
  for (const auto& frame : measured) smoother.Push(frame, &run.results);
  smoother.Finish(&run.results);
  run.cpu_s = double(std::clock() - cpu0) / CLOCKS_PER_SEC;
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  SummarizeFrames(trial, &run);  // iterations: those of each frame's window
  return run;
}

// Mean and largest |difference| of the vertebra centres and mean relative
// objective excess of `a` over `reference`, over frames both converged.
void CompareToReference(const Run& a, const Run& reference, double* vertebra_m,
                        double* vertebra_max_m, double* objective_rel) {
  double sum = 0.0, rel = 0.0;
  *vertebra_max_m = 0.0;
  int frames = 0;
  for (size_t f = 0; f < a.results.size(); ++f) {
    if (a.results[f].status != spine::IkFrameStatus::kConverged ||
        reference.results[f].status != spine::IkFrameStatus::kConverged)
      continue;
    ++frames;
    for (int v = 0; v < spine::kNumVertebrae; ++v) {
      const double d =
          (a.results[f].X_G_B[v].translation() - reference.results[f].X_G_B[v].translation())
              .norm();
      sum += d;
      *vertebra_max_m = std::max(*vertebra_max_m, d);
    }
    rel += (a.results[f].objective_m2 - reference.results[f].objective_m2) /
           reference.results[f].objective_m2;
  }
  *vertebra_m = frames ? sum / (frames * spine::kNumVertebrae) : NAN;
  *objective_rel = frames ? rel / frames : NAN;
}

void Print(const Run& r, const Run* reference) {
  std::printf("| %-30s | %7.0f | %7.0f | %5.2f | %4d/%d | %6.1f | %5d | %.3f | %.3f | %.2f |",
              r.name.c_str(), r.fps(), r.cpu_fps(), 1e3 * r.wall_s / r.frames, r.converged,
              r.frames, r.iterations, r.predicted, 1e3 * r.marker_rms_m, 1e3 * r.vertebra_error_m,
              1e3 * r.vertebra_max_m);
  if (reference && reference != &r) {
    double dv, dv_max, dobj;
    CompareToReference(r, *reference, &dv, &dv_max, &dobj);
    std::printf(" %.1e / %.1e | %+.1e |\n", 1e3 * dv, 1e3 * dv_max, dobj);
  } else {
    std::printf(" reference | reference |\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 6000;
  int cycles = 1;
  uint64_t seed = 3;
  bool predict = true;
  bool run_peer = true;
  bool run_smoother = true;
  std::vector<double> cv_sds;
  spine::IkWindowOptions window;
  spine::MarkerIkOptions options;  // spine-avatar's ik_options
  double reference_tolerance = 1e-10;
  std::vector<double> accuracies, tolerances;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--frames" && has_value) {
      frames = std::atoi(argv[++i]);
    } else if (arg == "--cycles" && has_value) {
      cycles = std::atoi(argv[++i]);
    } else if (arg == "--seed" && has_value) {
      seed = std::strtoull(argv[++i], nullptr, 10);
    } else if (arg == "--lambda" && has_value) {
      options.lambda_m2_per_J = std::atof(argv[++i]);
    } else if (arg == "--ipopt-tol" && has_value) {
      tolerances.push_back(std::atof(argv[++i]));
    } else if (arg == "--reference-tol" && has_value) {
      reference_tolerance = std::atof(argv[++i]);
    } else if (arg == "--peer-accuracy" && has_value) {
      accuracies.push_back(std::atof(argv[++i]));
    } else if (arg == "--ipopt-option" && has_value) {
      options.ipopt_extra_options += std::string(argv[++i]) + "\n";
    } else if (arg == "--temporal-sd" && has_value) {
      options.temporal_sd_per_sqrt_s = std::atof(argv[++i]);
    } else if (arg == "--linear-solver" && has_value) {
      const std::string name = argv[++i];
      if (name != "dense" && name != "mumps") {
        std::fprintf(stderr, "bench_ik: --linear-solver must be dense or mumps, not '%s'\n",
                     name.c_str());
        return 2;
      }
      options.linear_solver =
          name == "dense" ? spine::IkLinearSolver::kDense : spine::IkLinearSolver::kMumps;
    } else if (arg == "--window-frames" && has_value) {
      window.window_frames = std::atoi(argv[++i]);
    } else if (arg == "--window-overlap" && has_value) {
      window.overlap_frames = std::atoi(argv[++i]);
    } else if (arg == "--cv-sd" && has_value) {
      cv_sds.push_back(std::atof(argv[++i]));
    } else if (arg == "--no-smoother") {
      run_smoother = false;
    } else if (arg == "--no-peer") {
      run_peer = false;
    } else if (arg == "--no-predict") {
      predict = false;
    } else {
      std::fprintf(stderr, "bench_ik: unknown argument '%s'\n", arg.c_str());
      return 2;
    }
  }
  if (frames < 2) {
    std::fprintf(stderr, "bench_ik: --frames must be at least 2\n");
    return 2;
  }
  options.predict_warm_start = predict;
  if (std::string error; !options.IsValid(&error)) {
    std::fprintf(stderr, "bench_ik: %s\n", error.c_str());
    return 2;
  }
  // Simbody's default accuracy, OpenSim's IK tool default (1e-5) and the
  // settings around them.
  if (accuracies.empty()) accuracies = {1e-3, 1e-4, 1e-5, 1e-6};
  // spine-ik's default tolerance and two tighter ones (the old default 1e-6).
  const double default_tolerance = options.tolerance;
  if (tolerances.empty()) tolerances = {1e-6, 1e-3, default_tolerance};

  // The phantom, its scan and trial, and spine-avatar's avatar.
  const spine::MorphometryTable morphometry =
      spine::LoadMorphometryTable(spine::DefaultMorphometryPath());
  spine::PhantomOptions phantom_options;
  phantom_options.seed = seed;
  const spine::Phantom phantom = spine::MakePhantom(
      phantom_options, spine::LoadStiffnessTable(spine::DefaultStiffnessTablePath()), morphometry);
  const spine::PhantomScan scan = spine::MakePhantomScan(phantom, morphometry);
  spine::MarkerTrialOptions trial_options;
  trial_options.rate_Hz = kRate_Hz;
  trial_options.duration_s = (frames - 1) / kRate_Hz;
  trial_options.cycles = cycles;
  trial_options.gap_duration_s =
      std::min(trial_options.gap_duration_s, 0.5 * trial_options.duration_s);
  const spine::PhantomMarkerTrial trial =
      spine::MakeLateralBendingTrial(phantom, scan, trial_options);
  spine::ScanMarkerSet scan_markers;
  for (size_t m = 0; m < scan.layout.size(); ++m) {
    scan_markers.p_G_m[scan.layout[m].name] = scan.p_G_xray_m[m];
    scan_markers.p_S_m[scan.layout[m].name] = scan.p_S_scan_m[m];
  }
  const spine::AvatarStiffnessTable stiffness =
      spine::LoadAvatarStiffnessTable(spine::DefaultAvatarStiffnessPath());
  const spine::AvatarBuildResult avatar =
      spine::BuildAvatar(phantom.patient, stiffness, scan.scan_mesh_S, scan_markers);
  if (avatar.status != spine::AvatarBuildStatus::kOk &&
      avatar.status != spine::AvatarBuildStatus::kCorrectionFailed) {
    std::fprintf(stderr, "bench_ik: avatar not built: %s\n", avatar.message.c_str());
    return 1;
  }
  const spine::AvatarModel model(phantom.patient, stiffness, avatar.avatar_markers);
  const std::vector<spine::MarkerFrame> measured =
      spine::TrialMarkerFrames(trial.trial, spine::MatchTrialMarkers(model, trial.trial));
  char temporal_text[96] = "off";
  if (options.temporal_sd_per_sqrt_s > 0.0) {
    std::snprintf(temporal_text, sizeof temporal_text, "%.3g mm (mrad) per sqrt(s), %.3g per frame",
                  options.temporal_sd_per_sqrt_s,
                  options.temporal_sd_per_sqrt_s / std::sqrt(kRate_Hz));
  }
  const std::string temporal = temporal_text;
  int skin = 0;
  for (const auto& m : model.markers()) skin += !m.attachment.IsRigid();
  std::printf(
      "phantom seed %llu (%s), avatar of spine-avatar (%d markers, %d skin); %d frames at %.0f Hz, "
      "%d lateral-bending cycle(s) of %.1f s, soft-tissue artefact up to %.1f mm, noise %.1f mm, "
      "%d missing "
      "samples; lambda %.1e m^2/J; temporal prior %s; warm start: %s; 1 thread\n\n",
      static_cast<unsigned long long>(seed), phantom.patient.id.c_str(), model.num_markers(), skin,
      frames, kRate_Hz, cycles, trial_options.duration_s / cycles, 1e3 * trial.max_artefact_m,
      1e3 * trial_options.noise_sd_m, trial.missing_samples, options.lambda_m2_per_J,
      temporal.c_str(), predict ? "constant-velocity predictor with fallback" : "previous frame");
  std::printf(
      "| solver | fps wall | fps CPU | ms/frame | converged | it/frame | predicted | marker RMS "
      "mm | vertebra mean mm | vertebra max mm | vs Ipopt tol %.0e: vertebra diff mean / max mm | "
      "objective "
      "rel. diff |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
      reference_tolerance);

  char name[96];
  spine::MarkerIkOptions reference_options = options;
  reference_options.tolerance = reference_tolerance;
  spine::AvatarIkSolver reference_solver(model, reference_options);
  std::snprintf(name, sizeof name, "Ipopt IK, tol %.0e (reference)", reference_tolerance);
  const Run reference = Solve(name, reference_solver, measured, trial);
  Print(reference, &reference);

  std::vector<Run> ipopt_runs;
  for (double tolerance : tolerances) {
    options.tolerance = tolerance;
    spine::AvatarIkSolver ipopt(model, options);
    std::snprintf(name, sizeof name, "Ipopt IK, tol %.0e%s", tolerance,
                  tolerance == default_tolerance ? " (spine-ik)" : "");
    ipopt_runs.push_back(Solve(name, ipopt, measured, trial));
    Print(ipopt_runs.back(), &reference);
  }
  options.tolerance = default_tolerance;
  // Held-out markers (3 folds: marker i in fold i % 3) against the prior's
  // scale: the RMS distance of each fold's markers, predicted by the filter
  // solved without them, and the vertebral error with all markers.
  if (!cv_sds.empty())
    std::printf("\n| s | held-out marker RMS mm | vertebra mean mm |\n|---|---|---|\n");
  for (double sd : cv_sds) {
    double sum2 = 0.0;
    int count = 0;
    for (int fold = 0; fold < 3; ++fold) {
      spine::MarkerIkOptions o = options;
      o.temporal_sd_per_sqrt_s = sd;
      for (int i = fold; i < model.num_markers(); i += 3)
        o.excluded_markers.push_back(model.markers()[i].name);
      spine::AvatarIkSolver solver(model, o);
      const Run run = Solve("cv", solver, measured, trial);
      for (size_t f = 0; f < run.results.size(); ++f) {
        if (!run.results[f].IsSolutionUsable()) continue;
        const auto p = model.CalcMarkerPositions(run.results[f].X_G_B);
        for (int i = fold; i < model.num_markers(); i += 3) {
          if (!measured[f][i].allFinite()) continue;
          sum2 += (p[i] - measured[f][i]).squaredNorm();
          ++count;
        }
      }
    }
    spine::MarkerIkOptions o = options;
    o.temporal_sd_per_sqrt_s = sd;
    spine::AvatarIkSolver solver(model, o);
    const Run all = Solve("all", solver, measured, trial);
    std::printf("| %g | %.4f | %.4f |\n", sd, 1e3 * std::sqrt(sum2 / std::max(count, 1)),
                1e3 * all.vertebra_error_m);
  }
  std::vector<Run> smoother_runs;
  if (run_smoother) {
    std::snprintf(name, sizeof name, "window smoother, %d/%d (it/window)", window.window_frames,
                  window.overlap_frames);
    smoother_runs.push_back(Smooth(name, model, options, window, measured, trial));
    Print(smoother_runs.back(), &reference);
  }
  std::vector<Run> peer_runs;
  if (!run_peer) accuracies.clear();
  for (double accuracy : accuracies) {
    spine::AssemblerIkSolver peer(model, options, accuracy);
    std::snprintf(name, sizeof name, "Assembler, accuracy %.0e", accuracy);
    peer_runs.push_back(Solve(name, peer, measured, trial));
    Print(peer_runs.back(), &reference);
  }

  // The mean error per vertebra, T1 .. L5.
  std::printf("\nMean vertebral error per vertebra, mm (T1 .. L5):\n");
  std::vector<const Run*> all = {&reference};
  for (const Run& r : ipopt_runs) all.push_back(&r);
  for (const Run& r : smoother_runs) all.push_back(&r);
  for (const Run& r : peer_runs) all.push_back(&r);
  for (const Run* r : all) {
    std::printf("  %-38s", r->name.c_str());
    for (double e : r->per_vertebra_m) std::printf(" %5.2f", 1e3 * e);
    std::printf("\n");
  }

  // The target: at least twice the Assembler's frame rate at equal or better
  // vertebral error, against every Assembler setting whose error is equal to
  // or worse than spine-ik's.
  std::printf("\nTarget: Ipopt fps >= 2 x Assembler fps at equal or better vertebral error\n");
  for (const Run& ipopt : ipopt_runs) {
    for (const Run& peer : peer_runs) {
      const double rate_ratio = ipopt.fps() / peer.fps();
      const double error_ratio = ipopt.vertebra_error_m / peer.vertebra_error_m;
      const bool comparable = error_ratio <= 1.0 + kEqualErrorTolerance;
      std::printf("  %s vs %s: fps x%.2f (CPU x%.2f), vertebral error x%.3f: %s\n",
                  ipopt.name.c_str(), peer.name.c_str(), rate_ratio,
                  ipopt.cpu_fps() / peer.cpu_fps(), error_ratio,
                  !comparable         ? "Assembler error is lower: target not applicable, NOT met"
                  : rate_ratio >= 2.0 ? "target met"
                                      : "target NOT met");
    }
  }
  // The smoother's target: a lower vertebral error than every Assembler
  // setting and at least twice the frame rate of the fastest.
  for (const Run& smoother : smoother_runs) {
    if (peer_runs.empty()) break;
    const Run* fastest = &peer_runs.front();
    bool lower_error = true;
    for (const Run& peer : peer_runs) {
      if (peer.fps() > fastest->fps()) fastest = &peer;
      lower_error = lower_error && smoother.vertebra_error_m < peer.vertebra_error_m;
      std::printf("  %s vs %s: fps x%.2f, vertebral error x%.3f\n", smoother.name.c_str(),
                  peer.name.c_str(), smoother.fps() / peer.fps(),
                  smoother.vertebra_error_m / peer.vertebra_error_m);
    }
    const double rate_ratio = smoother.fps() / fastest->fps();
    std::printf(
        "Smoother target (error below every Assembler setting, fps >= 2 x the fastest, %s): "
        "error %s, fps x%.2f: %s\n",
        fastest->name.c_str(),
        lower_error ? "lower than every setting" : "NOT lower than every setting", rate_ratio,
        lower_error && rate_ratio >= 2.0 ? "met" : "NOT met");
  }
  return 0;
}
