#pragma once
// The peer of the Ipopt marker IK: the same frame solved by Simbody's own
// SimTK::Assembler with a SimTK::Markers goal on a Simbody system of the
// same avatar (pelvis and joints as MobilizedBody::Free) and the
// regularisation lambda E_model as a custom SimTK::AssemblyCondition.
// Simbody stays behind this plain interface. See docs/ik.md.

#include <memory>
#include <string>

#include "anatomy/marker_trial.h"
#include "ik/avatar_model.h"
#include "ik/ik_frame.h"
#include "ik/marker_ik.h"

namespace spine {

/// SimTK::Assembler::setAccuracy used by default: the convergence tolerance
/// of its optimizer (L-BFGS here). On the tests' 18-marker frame, from the
/// reference pose, 1e-9 stops ~1 um from the optimum, 1e-11 ~0.05 um;
/// Simbody's default 1e-3 stops millimetres away (docs/ik.md).
inline constexpr double kDefaultAssemblerAccuracy = 1e-9;

/// Workspace of the Assembler peer on one model: the Simbody system, the
/// Assembler and its internal state (the warm start). Not thread-safe; the
/// model must outlive it.
class AssemblerIkSolver {
 public:
  /// Uses lambda, the weights, the excluded markers, min_markers, the
  /// temporal prior (an extra AssemblyCondition, the same term as the Ipopt
  /// IK's) and the warm-start options of `options` (Ipopt's tolerance and iteration limit
  /// do not apply). Rigid markers only: SimTK::Markers; any skin marker: a
  /// custom goal of weighted body points with Markers' normalisation.
  /// @throws std::invalid_argument if the options are invalid or name a
  /// marker the model lacks.
  AssemblerIkSolver(const AvatarModel& model, const MarkerIkOptions& options,
                    double accuracy = kDefaultAssemblerAccuracy);
  ~AssemblerIkSolver();
  AssemblerIkSolver(const AssemblerIkSolver&) = delete;
  AssemblerIkSolver& operator=(const AssemblerIkSolver&) = delete;

  /// Solves one frame from the start IkWarmStart picks (the same rule as
  /// AvatarIkSolver): the internal state (the previous solution) or the
  /// constant-velocity extrapolation. `iterations` counts goal-gradient
  /// evaluations.
  IkFrameResult SolveFrame(const MarkerFrame& measured);
  IkTrialResult SolveTrial(const MarkerTrial& trial);

  /// Sets the Assembler's internal state to `pose` (reinitializes it).
  void SetWarmStart(const AvatarPose& pose);
  /// SetWarmStart, as if the previous frame had been solved to `pose` (the
  /// temporal prior, if on, pulls the next frame toward it).
  void SetPreviousSolution(const AvatarPose& pose);
  /// Frame rate of SolveFrame's frames (the temporal prior's time step).
  void SetFrameRate(double rate_Hz);
  /// Frames (since construction) that started from the extrapolation.
  int num_predicted_starts() const;

  /// Largest |analytic - central finite difference| of the regularisation
  /// condition's goal gradient over the Assembler's free q's at `pose`, for
  /// the current frame's scaling (a self-check of the peer).
  double CheckRegularisationGradient(const AvatarPose& pose);
  /// The same for the temporal prior's condition toward `prior` with weight
  /// c (scale 1). Needs the temporal prior on in the options.
  double CheckTemporalPriorGradient(const AvatarPose& pose, const AvatarPose& prior, double weight);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spine
