#pragma once
// The pictures the tools leave beside their numbers (`--snapshot`): encoded
// files with their names, for io/ to write. Every chart is written twice
// from one drawing: NAME.png (raster) and NAME.svg (vector, for papers).

#include <array>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "rendering/offscreen_renderer.h"
#include "rendering/plot.h"

#include "anatomy/curve_segment.h"
#include "anatomy/landmarks.h"
#include "anatomy/morphometry.h"
#include "anatomy/spine_pose.h"
#include "discovery/discover.h"
#include "discovery/patient_pooling.h"
#include "ik/avatar_builder.h"
#include "ik/ik_trial.h"
#include "metrics/vertebra_errors.h"
#include "model/spine_model.h"
#include "personalisation/personalisation.h"
#include "rendering/camera.h"
#include "simulation/bend_patient.h"

namespace spine {

struct NamedFile {
  std::string file_name;  ///< e.g. "coronal.png"
  std::string bytes;      ///< encoded PNG, SVG or PDF
};

/// What a bending snapshot draws: the poses and numbers of one spine-bend
/// run, from the live model and report (BendSnapshotSceneOf) or read back
/// from its result.json (io/bend_result_poses.h).
struct BendSnapshotScene {
  std::string patient_id;  ///< in the title
  std::string side;        ///< "left" or "right"
  SpinePose standing;      ///< the reconstruction, frame G
  SpinePose bent;          ///< the simulated bend, frame G
  /// The pelvis (its template mesh, the iliac-crest line); none: neither
  /// is drawn.
  std::optional<PelvisLandmarks> pelvis;
  double amplitude_rad = 0.0;           ///< reached
  double target_amplitude_rad = 0.0;    ///< the film's
  double standing_amplitude_rad = 0.0;  ///< the reconstruction's
  /// The curves whose Ferguson construction (upper end vertebra - apex -
  /// lower end vertebra, body centres of the bent pose) the coronal view
  /// draws, labelled with the bent Ferguson angle (none: not drawn).
  CurveSegments segments;
  std::array<std::optional<double>, kNumSegmentKinds> bent_ferguson_rad{};
};

/// The snapshot scene of `report`, simulated on `model`.
BendSnapshotScene BendSnapshotSceneOf(const SpineModel& model, const BendingReport& report,
                                      const std::string& patient_id);

struct BendSnapshotOptions {
  /// Template vertebrae and pelvis (MakeAnatomicalMeshes); false: proxies.
  bool anatomical_meshes = true;
  /// One image per view, named VIEW.png (e.g. coronal.png).
  std::vector<ViewKind> views = {ViewKind::kCoronal, ViewKind::kSagittal};
  int width_px = 768;    ///< of each image; at least 320
  int height_px = 1084;  ///< of each image, title band included; at least 320
  bool labels = true;    ///< the vertebra names

  bool IsValid(std::string* error = nullptr) const;
};

/// One image per view (raster only): a title (patient, side, amplitude
/// reached, the film's and the standing one, view), the bent spine (bone)
/// over the standing one (translucent blue) and the pelvis, a legend, a
/// scale bar; on the coronal (PA) view also the T1-L5 body-centre line of
/// both poses, the iliac-crest line with its cephalad normal (the
/// amplitude's reference) and each curve's Ferguson construction.
/// @throws std::invalid_argument if !options.IsValid(); std::runtime_error if
/// rendering fails (no OSMesa context).
std::vector<NamedFile> RenderBendSnapshots(const BendSnapshotScene& scene,
                                           const MorphometryTable& morphometry,
                                           const BendSnapshotOptions& options = {});

/// The images RenderBendSnapshots encodes, in the order of options.views.
std::vector<RgbaImage> RenderBendSnapshotImages(const BendSnapshotScene& scene,
                                                const MorphometryTable& morphometry,
                                                const BendSnapshotOptions& options = {});

/// One frame of a trial to draw.
struct TrialFrame {
  int frame_number = 0;
  double time_s = 0.0;
  SpinePose pose;  ///< frame G
};

struct TrialFramesOptions {
  ViewKind view = ViewKind::kCoronal;
  int width_px = 768;    ///< of each frame, 16..4096
  int height_px = 1024;  ///< of each frame, 16..4096
  /// Vertebra names (drawn only when there is a single frame).
  bool labels = true;
  /// Template vertebrae (MakeAnatomicalMeshes); false: proxies.
  bool anatomical_meshes = true;
};

/// Each of `frames` in bone over the `standing` reconstruction (translucent
/// blue), passed to `emit` in order, one image at a time (a long sequence
/// is never held in memory). Several frames share one scale and centre, so
/// the motion reads across them, and carry their frame number and time
/// above the spine.
/// @returns the first failed render, or the last one (ok).
RenderResult RenderTrialFrames(const std::vector<TrialFrame>& frames, const SpinePose& standing,
                               const MorphometryTable& morphometry,
                               const TrialFramesOptions& options,
                               const std::function<void(size_t, const RgbaImage&)>& emit);

/// `images` side by side, left to right, on the height of the first.
RgbaImage TileSideBySide(const std::vector<RgbaImage>& images);

/// The indices 0..count-1 of `n` items evenly spaced over `count` (first
/// and last included; all of them if n >= count).
std::vector<long> EvenlySpaced(long count, int n);

/// `n` frames spread over a trial whose length need not be known, picked
/// as the frames stream past, in memory bounded by 2n frames: every
/// stride-th frame is kept, and when 2n are held every other one is dropped
/// and the stride doubles. Picked() spaces n evenly over those kept and ends
/// on the last frame added.
class FilmstripPicker {
 public:
  /// Precondition: n >= 1.
  explicit FilmstripPicker(int n);
  void Add(const TrialFrame& frame);
  /// Fewer than n only if fewer frames were added; in the order added.
  std::vector<TrialFrame> Picked() const;

 private:
  int n_;
  std::vector<TrialFrame> kept_;
  std::optional<TrialFrame> last_;
  long seen_ = 0;
  long stride_ = 1;
};

/// forest (.png, .svg, .pdf): each patient's own estimate of an effect's
/// `parameter` with its 2 SD interval (an estimate without a finite SD is
/// left out), the cohort's shared fit with its 2 SD (a row after the
/// patients; none when `shared` is NaN) and, below, the random-effects
/// mean of the patients' estimates with its 2 SE interval
/// (PoolPatientEstimates), over a dashed line at the null value.
std::vector<NamedFile> RenderCohortForestPlot(
    const std::string& parameter, const std::vector<std::string>& patient_ids,
    const std::vector<double>& estimates, const std::vector<double>& sds,
    const PooledEstimates& pooled, double null_value,
    double shared = std::numeric_limits<double>::quiet_NaN(), double shared_sd = 0.0);

/// The order in which marker charts list `names`: cranial to caudal by the
/// vertebra a name starts with ("T4", "T4_L", "L1_R"; letters and digits up
/// to the first other character); names without one keep their order after
/// them.
std::vector<size_t> CranialToCaudal(const std::vector<std::string>& names);

/// The alpha chart's axis: the personalisation's default bounds.
inline constexpr double kAlphaAxisMin = 0.1;
inline constexpr double kAlphaAxisMax = 10.0;

/// Every fitted segment's alpha with its interval [alpha_low, alpha_high]
/// (exp(ln alpha -+ 2 SD); an unconstrained factor's runs off the axis) on a
/// log axis over the flexible / nominal / rigid bands of the paper's
/// thresholds, each labelled with its segment and class.
LogIntervalChart AlphaIntervalChart(const PersonalisationResult& result);

/// ferguson: Ferguson angles per side and segment, measured vs simulated
/// before and after personalisation; alpha: AlphaIntervalChart;
/// moments: Table 3 frontal moments before and after, per side.
std::vector<NamedFile> RenderPersonalisationPlots(const PersonalisationResult& result);

/// positions.png: predicted vs reference vertebral body centres on the
/// coronal and sagittal planes (the 2023 paper's Figure 4 layout).
std::vector<NamedFile> RenderPositionPlots(const SpinePose& predicted, const SpinePose& reference,
                                           const std::string& predicted_name,
                                           const std::string& reference_name);

/// position_errors and angle_errors (.png, .svg): the score's mean error per
/// vertebra along the spine, T1 to L5: 3D, anteroposterior, mediolateral and
/// inferosuperior distances (mm); coronal, sagittal and axial ISB angles
/// (degrees). @throws std::runtime_error if the score has no table.
std::vector<NamedFile> RenderScoreProfilePlots(const SpineScore& score,
                                               const std::string& title_suffix);

/// residuals.png: held-out endplate-midpoint residual RMS per vertebra
/// (both sides), before and after the named effects.
std::vector<NamedFile> RenderDiscoveryPlots(const DiscoveryResult& result);

/// The same charts for any set of held-out residual rows (e.g. every
/// patient's of a cohort): residuals and, when there are marker rows,
/// marker_residuals, RMS per vertebra (per marker) over the rows;
/// `scope` follows each title (e.g. ", 8 patients"), `after_name` names the
/// second series.
std::vector<NamedFile> RenderResidualPlots(const std::vector<ObservableResidual>& residuals,
                                           const std::string& scope, const std::string& after_name);

/// marker_errors.png: each radio-opaque marker's distance error after the
/// rigid (RANSAC) registration and after pose correction, 1400 px wide.
std::vector<NamedFile> RenderAvatarMarkerPlot(const AvatarBuildResult& result,
                                              const std::string& patient_id);

/// The IK's marker RMS against time, as a line, one point per frame or, in a
/// long trial, per run of frames (their mean, with their range shaded).
struct MarkerRmsSeries {
  std::vector<double> time_s;     ///< increasing
  std::vector<double> rms_m;      ///< NaN: no usable frame (a gap)
  std::vector<double> min_rms_m;  ///< empty, or the range of each point's frames
  std::vector<double> max_rms_m;
  int frames_per_point = 1;
};

/// marker_rms.png and .svg: `series` under a title naming the frames a
/// point averages. @throws std::invalid_argument if the sizes disagree, or
///   std::runtime_error if the chart cannot be drawn (fewer than two times,
///   times not increasing).
std::vector<NamedFile> RenderIkMarkerRmsPlot(const MarkerRmsSeries& series);
/// The spine's angles through a trial: the bending amplitude and each
/// curve's Ferguson angle per frame (or run of frames: their mean).
struct TrialAngleSeries {
  std::vector<double> time_s;                     ///< increasing
  std::vector<double> amplitude_rad;              ///< NaN: no usable frame
  std::vector<SegmentKind> curves;                ///< the patient's curves
  std::vector<std::vector<double>> ferguson_rad;  ///< per curve, per point
  /// Per curve, per point: its apex vertebra's rotation from the standing
  /// reconstruction, X-Y'-Z'' (CalcIsbRelativeAngles): about X (lateral
  /// bending, + top toward the right) and about Z'' (axial rotation, + front
  /// toward the left).
  std::vector<std::vector<double>> apex_coronal_rad;
  std::vector<std::vector<double>> apex_axial_rad;
  std::vector<Level> apex;  ///< per curve
  int frames_per_point = 1;
};

/// angles.png and .svg: the amplitude (T1-L5 line against the iliac-crest
/// normal, positive to the patient's left) and the Ferguson angles against
/// time, degrees; apex_lateral_bending and apex_axial_rotation (.png, .svg):
/// each curve's apex vertebra against time, from its standing orientation.
/// @throws std::invalid_argument if the sizes disagree.
std::vector<NamedFile> RenderIkAnglePlot(const TrialAngleSeries& series);

}  // namespace spine
