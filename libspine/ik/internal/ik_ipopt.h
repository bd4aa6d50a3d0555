#pragma once
// What the frame-by-frame IK (marker_ik.cc) and the window smoother
// (window_smoother.cc) share of Ipopt: the options of the scaled problem
// and the frame status of a return. Internal: Ipopt's headers stay behind
// ik/.

#include <string>

#include <coin/IpIpoptApplication.hpp>

#include "ik/ik_frame.h"
#include "ik/marker_ik.h"

namespace spine {

/// Ipopt works on the scaled problem: objective in mm^2 (f in m^2 times
/// 1e6), translations in mm and rotations in mrad (x times 1e3), so that
/// gradient and Hessian entries are O(1) for O(1 mm) errors and `tolerance`
/// means the same per coordinate in both solvers.
inline constexpr double kIkObjectiveScale = 1e6;
inline constexpr double kIkVariableScale = 1e3;

/// Sets the IK's Ipopt options on `app` (docs/ik.md, "Ipopt"), reads
/// options.ipopt_extra_options and initializes it; false if that failed.
/// `banded`: the window smoother's band (MA27's work arrays exactly as the
/// analysis asks).
bool InitializeIkIpopt(const MarkerIkOptions& options, bool banded, Ipopt::IpoptApplication* app);

/// The status of frames solved by a return of Ipopt, and its message.
IkFrameStatus IkStatusOfIpopt(Ipopt::ApplicationReturnStatus status, int max_iterations,
                              std::string* message);

}  // namespace spine
