#pragma once
// A patient's one-page summary (summary.png, summary.pdf): the bending
// snapshots of both sides, the stiffness factors with their intervals, the
// Ferguson angles measured and simulated, the avatar's marker error, the
// IK's vertebral error along the spine, the named effect, and what is not
// known. Drawn from the results, not from the step pictures (but for the
// bending snapshots, which are 3D renders), so the PDF stays vector.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "anatomy/level.h"
#include "personalisation/personalisation.h"
#include "rendering/figure.h"
#include "rendering/image.h"

namespace spine {

struct PatientSummary {
  std::string patient_id;
  std::string software;  ///< e.g. "libspine 0.9.0", printed in the footer
  /// The coronal snapshot of each side's bend (left, right; the personalised
  /// model's where it was run), with its caption; an empty image: none.
  std::array<RgbaImage, 2> bend_coronal;
  std::array<std::string, 2> bend_caption;
  std::optional<PersonalisationResult> personalisation;
  /// Mean marker distance of the avatar after rigid registration and after
  /// the pose correction, m.
  std::optional<double> avatar_marker_before_m, avatar_marker_after_m;
  /// The IK's mean 3D error of each vertebra against each side's
  /// reconstruction (left, right), m; empty: not scored. NaN: not scored at
  /// that level.
  std::array<std::vector<double>, 2> ik_error_m;
  std::string ik_trial;  ///< the trial scored
  int ik_frames = 0, ik_frames_solved = 0;
  /// The discovery's named effects ("none" if none; empty: not run), and
  /// whether a residual beyond the measurement noise remains.
  std::string named_effects;
  bool unexplained_residual = false;
};

/// Page size: A4 landscape in points (the PDF's unit; 1 pt = 1 unit).
inline constexpr int kSummaryWidth_pt = 842;
inline constexpr int kSummaryHeight_pt = 595;
/// summary.png is the page at this many pixels per point (144 dpi).
inline constexpr double kSummaryPngScale = 2.0;

/// The page. @throws std::runtime_error if a chart cannot be drawn.
Figure DrawPatientSummary(const PatientSummary& summary);

/// The sentences of the page's "What is not known" box, in order: each
/// stiffness factor the films leave undetermined or at a fitting bound,
/// frames the IK did not solve, a side not scored, an unexplained residual,
/// and the steps not run.
std::vector<std::string> SummaryCaveats(const PatientSummary& summary);

}  // namespace spine
