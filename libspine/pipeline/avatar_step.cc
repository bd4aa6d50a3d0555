#include "pipeline/avatar_step.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "anatomy/marker_trial_view.h"
#include "anatomy/vertebral_frame.h"
#include "core/error.h"
#include "core/output_dir.h"
#include "core/units.h"
#include "core/version.h"
#include "ik/avatar_stiffness.h"
#include "ik/marker_matching.h"
#include "ik/shape_fit.h"
#include "io/avatar_file.h"
#include "io/ik_report.h"
#include "io/marker_trial_stream.h"
#include "io/patient_json.h"
#include "io/tables.h"
#include "io/trial_frame_files.h"
#include "mesh/mesh_io.h"
#include "metrics/curve_angles.h"
#include "metrics/isb_angles.h"
#include "rendering/png_writer.h"
#include "rendering/snapshots.h"

namespace spine {
namespace {

/// The scan PLY of a patient folder is in millimetres (docs/formats.md).
constexpr double kScanLengthUnit_m = 1e-3;
/// Meshes written by the avatar step are in millimetres.
constexpr double kMeshFileUnit_m = 1e-3;

/// The snapshot's filmstrip: 6 frames, each 256 x 512 px.
constexpr int kFilmstripFrames = 6;
constexpr int kFilmstripFrameWidth_px = 256;
constexpr int kFilmstripHeight_px = 512;

// Per-frame values of the trial's charts (marker RMS, bending amplitude,
// Ferguson angles), in bounded memory: one point per frame up to
// kMaxMarkerRmsPoints, then pairs of points merged (and twice the frames a
// point from then on) whenever the limit is reached. A point holds, per
// channel, the mean of its finite values (NaN without one: a gap) and
// their range, at the mean time of its frames.
class FramePoints {
 public:
  explicit FramePoints(int channels) : channels_(channels) {}

  /// `values` has one entry per channel; NaN: no value in this frame.
  void Add(double time_s, const std::vector<double>& values) {
    if (points_.empty() || points_.back().frames == frames_per_point_) {
      if (static_cast<int>(points_.size()) == kMaxMarkerRmsPoints) MergePairs();
      if (points_.empty() || points_.back().frames == frames_per_point_)
        points_.emplace_back(channels_);
    }
    Point& p = points_.back();
    ++p.frames;
    p.time_sum_s += time_s;
    for (int c = 0; c < channels_; ++c) p.channels[c].Add(values[c]);
  }
  /// At least two points are needed for a line.
  bool Drawable() const { return points_.size() >= 2; }
  int frames_per_point() const { return frames_per_point_; }
  std::vector<double> Times() const {
    std::vector<double> t;
    for (const Point& p : points_) t.push_back(p.time_sum_s / p.frames);
    return t;
  }
  /// Means (which = 0), smallest (1) or largest (2) value of channel c.
  std::vector<double> Values(int c, int which) const {
    std::vector<double> v;
    for (const Point& p : points_) v.push_back(p.channels[c].Get(which));
    return v;
  }

 private:
  struct Channel {
    int count = 0;
    double sum = 0.0;
    double min = std::numeric_limits<double>::infinity();
    double max = -std::numeric_limits<double>::infinity();
    void Add(double v) {
      if (std::isnan(v)) return;
      ++count;
      sum += v;
      min = std::min(min, v);
      max = std::max(max, v);
    }
    void Merge(const Channel& o) {
      count += o.count;
      sum += o.sum;
      min = std::min(min, o.min);
      max = std::max(max, o.max);
    }
    double Get(int which) const {
      if (count == 0) return std::nan("");
      return which == 0 ? sum / count : which == 1 ? min : max;
    }
  };
  struct Point {
    explicit Point(int n) : channels(n) {}
    int frames = 0;
    double time_sum_s = 0.0;
    std::vector<Channel> channels;
  };
  void MergePairs() {
    std::vector<Point> merged;
    for (std::size_t i = 0; i < points_.size(); i += 2) {
      Point p = points_[i];
      if (i + 1 < points_.size()) {
        const Point& q = points_[i + 1];
        p.frames += q.frames;
        p.time_sum_s += q.time_sum_s;
        for (int c = 0; c < channels_; ++c) p.channels[c].Merge(q.channels[c]);
      }
      merged.push_back(p);
    }
    points_ = std::move(merged);
    frames_per_point_ *= 2;
  }

  int channels_ = 0;
  std::vector<Point> points_;
  int frames_per_point_ = 1;
};

}  // namespace

AvatarStepResult RunAvatarStep(const std::string& patient_dir, const AvatarStepOptions& options,
                               const std::string& out_dir, const OutputPolicy& policy) {
  namespace fs = std::filesystem;
  fs::path dir(patient_dir);
  if (fs::is_regular_file(dir)) dir = dir.parent_path();
  const std::string stiffness_path =
      options.stiffness_path.empty() ? DefaultAvatarStiffnessPath() : options.stiffness_path;
  const std::string morphometry_path = DefaultMorphometryPath();
  OutputDirectory out(out_dir, policy.WithInputs({dir.string(), stiffness_path, morphometry_path}));
  const Patient patient = ReadPatient(dir.string());
  const AvatarStiffnessTable stiffness = LoadAvatarStiffnessTable(stiffness_path);
  const std::string scan_path = (dir / "scan" / "back_surface_S.ply").string();
  const TriangleMesh skin_S = ReadMesh(scan_path, kScanLengthUnit_m);
  CheckSkinScan(skin_S, scan_path);
  const ScanMarkerSet markers = ReadScanMarkers((dir / "scan" / "markers.json").string());

  AvatarBuildOptions build_options;
  build_options.correction_ik.lambda_m2_per_J = options.lambda_m2_per_J;
  build_options.bind_corrected_skin = options.bind_corrected_skin;
  build_options.registration.inlier_threshold_m = options.inlier_threshold_m;
  AvatarStepResult step;
  step.patient_id = patient.id;
  step.build = BuildAvatar(patient, stiffness, skin_S, markers, build_options);
  const AvatarBuildResult& result = step.build;
  if (!result.ok()) return step;

  AvatarFile avatar;
  avatar.patient_id = patient.id;
  // Relative to the folder of avatar.json: an absolute path would name the
  // user's folders (often the patient) and break when the study moves.
  const fs::path avatar_folder = fs::absolute(out_dir).lexically_normal();
  avatar.patient_path =
      fs::absolute(dir).lexically_normal().lexically_relative(avatar_folder).string();
  avatar.stiffness_path =
      fs::absolute(stiffness_path).lexically_normal().lexically_relative(avatar_folder).string();
  avatar.avatar_options = build_options.avatar;
  avatar.markers = result.avatar_markers;
  avatar.ik_options = MarkerIkOptions();
  avatar.ik_options.lambda_m2_per_J = options.lambda_m2_per_J;

  out.WriteFile("avatar.json", AvatarFileToJson(avatar, Version()));
  out.WriteFile("result.json", AvatarBuildToJson(result, patient.id, Version()));
  out.WriteFile("markers.csv", AvatarMarkerErrorsToCsv(result));
  // Shape step: the template vertebrae placed and scaled onto the patient's
  // reconstruction, written in the X-ray frame G (mm).
  TemplateMeshOptions mesh_options;
  mesh_options.grid_spacing_m = options.mesh_spacing_m;
  const ShapeFitResult shapes =
      FitVertebraTemplates(patient, LoadMorphometryTable(morphometry_path), mesh_options);
  fs::create_directory(out.PathOf("meshes"));
  std::ostringstream shape_csv;
  shape_csv << "vertebra,scale,landmark_rms_mm\n";
  for (Level v = 0; v < kNumVertebrae; ++v) {
    const TriangleMesh mesh_G =
        Transformed(shapes.meshes_V[v], CalcVertebralFrame(patient.vertebrae[v]));
    WriteMesh(mesh_G, out.PathOf("meshes/" + LevelName(v) + ".stl"), MeshFileFormat::kStlBinary,
              kMeshFileUnit_m);
    shape_csv << LevelName(v) << ',' << shapes.scale[v] << ','
              << units::MToMm(shapes.landmark_rms_m[v]) << '\n';
  }
  out.WriteFile("meshes/shape_fit.csv", shape_csv.str());
  WriteMesh(result.skin_corrected_G, out.PathOf("skin_G.ply"), MeshFileFormat::kPlyAscii,
            kScanLengthUnit_m);
  if (options.snapshot) {
    for (const NamedFile& f : RenderAvatarMarkerPlot(result, patient.id))
      out.WriteFile(f.file_name, f.bytes);
  }
  out.Commit();
  return step;
}

IkStepResult RunIkStep(const std::string& avatar_path, const std::string& trc_path,
                       const IkStepOptions& options, const std::string& out_dir,
                       const OutputPolicy& policy) {
  const AvatarFile avatar = ReadAvatarFile(avatar_path);
  std::vector<std::string> inputs = {avatar_path, trc_path, avatar.patient_path,
                                     avatar.stiffness_path};
  for (const std::string& f : TrialFrameInputFiles(options.frame)) inputs.push_back(f);
  // The filmstrip's template vertebrae.
  const std::string morphometry_path = DefaultMorphometryPath();
  if (options.snapshot) inputs.push_back(morphometry_path);
  OutputDirectory out(out_dir, policy.WithInputs(inputs));
  const AvatarModel model = MakeAvatarModel(avatar);
  const std::unique_ptr<MarkerTrialStream> source = OpenMarkerTrialStream(trc_path);
  PreparedTrialFrame prepared = PrepareTrialFrame(model, trc_path, source->header().marker_names,
                                                  options.excluded_markers, options.frame);
  MarkerTrialView view(*source, prepared.frame.X_GL, prepared.labels.marker_names);
  MarkerTrialLookahead trial(view);
  const MarkerTrialHeader& header = trial.header();

  IkTrialRunOptions run_options;
  run_options.ik = avatar.ik_options;
  run_options.max_listed_failures = options.max_listed_failures;
  run_options.smoother = options.smoother;
  run_options.window = options.window;
  if (options.smoother == IkSmoother::kWindow) {
    if (std::string error; !options.window.IsValid(&error))
      throw InputError("--window-frames/--window-overlap", "window", error);
    if (!(run_options.ik.temporal_sd_per_sqrt_s > 0.0)) {
      throw InputError(avatar_path, "ik_options.temporal_sd_per_sqrt_s",
                       "0 (off): the window smoother needs the temporal prior, which links the "
                       "frames; rebuild the avatar with spine-avatar");
    }
  }
  // Refuses an unknown --exclude name, a trial in other units than its
  // header says and a trial that is not in G (or mislabelled), before any
  // frame is solved.
  const TrialMarkerMatch match =
      MatchTrialMarkerNames(model, header.marker_names, options.excluded_markers);
  const MarkerTrial& ahead = ReadAheadToFirstCompleteFrame(&trial, match);
  CheckTrialMarkerScale(model, ahead, match, trc_path);
  CheckPreparedTrialInXrayFrame(model, ahead, match, options.excluded_markers, options.frame,
                                trc_path, &prepared);
  run_options.ik.excluded_markers.insert(run_options.ik.excluded_markers.end(),
                                         options.excluded_markers.begin(),
                                         options.excluded_markers.end());

  const std::function<double()> clock_s = options.clock_s ? options.clock_s : []() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  };
  std::optional<IkTrialProgress> progress;
  if (options.progress) progress.emplace(header.num_frames, options.progress_interval_s, clock_s());
  IkTableWriter tables(out.PathOf(""), model, header.num_frames);
  // The charts' channels: marker RMS (m), the bending amplitude (rad) and
  // the Ferguson angle of each curve of the patient (rad).
  std::optional<Patient> patient;
  SpinePose standing;  // the reconstruction: apex rotations, filmstrip
  std::vector<int> curves;
  if (options.snapshot) {
    patient = ReadPatient(avatar.patient_path);
    for (Level v = 0; v < kNumVertebrae; ++v)
      standing.X_G_V[v] = CalcVertebralFrame(patient->vertebrae[v]);
    for (int k = 0; k < kNumSegmentKinds; ++k) {
      if (patient->segments[k]) curves.push_back(k);
    }
  }
  // Channels: marker RMS, amplitude, then per curve its Ferguson angle and
  // its apex's lateral bending and axial rotation from standing.
  const int num_channels = 2 + 3 * static_cast<int>(curves.size());
  FramePoints points(num_channels);
  FilmstripPicker strip(kFilmstripFrames);
  int frames_done = 0;
  IkStepResult step;
  try {
    step.summary = RunIkTrialStream(
        model, trial, run_options, [&](const MarkerTrialFrame& frame, const IkFrameResult& r) {
          tables.Add(frame.frame_number, frame.time_s, r);
          if (options.snapshot) {
            const double nan = std::nan("");
            std::vector<double> v(num_channels, nan);
            if (r.IsSolutionUsable()) {
              SpinePose pose;
              for (Level b = 0; b < kNumVertebrae; ++b) pose.X_G_V[b] = r.X_G_B[b];
              v[0] = r.marker_rms_m;
              v[1] = CalcBendingAmplitude(pose, patient->pelvis);
              for (size_t k = 0; k < curves.size(); ++k) {
                const CurveSegment& seg = *patient->segments[curves[k]];
                v[2 + 3 * k] = CalcFergusonAngle(pose, seg);
                const IsbAngles a = CalcIsbRelativeAngles(pose.X_G_V[seg.apex].linear(),
                                                          standing.X_G_V[seg.apex].linear());
                v[3 + 3 * k] = a.coronal_rad;
                v[4 + 3 * k] = a.axial_rad;
              }
              strip.Add({frame.frame_number, frame.time_s, pose});
            }
            points.Add(frame.time_s, v);
          }
          ++frames_done;
          if (progress) {
            const std::string line = progress->Update(frames_done, clock_s());
            if (!line.empty()) options.progress(line);
          }
        });
  } catch (const std::invalid_argument& e) {
    throw InputError(trc_path, "markers", e.what());
  }
  if (progress) {
    const std::string line = progress->Finish(frames_done, clock_s());
    if (!line.empty()) options.progress(line);
  }
  tables.Finish();
  step.frame = prepared.frame;
  step.labels = prepared.labels;
  out.WriteFile("result.json",
                IkTrialSummaryToJson(model, trc_path, step.summary, Version(), avatar_path,
                                     &prepared.frame, &prepared.labels, prepared.marker_map_path));
  out.WriteFile("lab_to_xray.txt", LabToXrayText(prepared.frame.X_GL, prepared.frame.how));
  if (options.snapshot) {
    if (points.Drawable()) {
      MarkerRmsSeries rms;
      rms.time_s = points.Times();
      rms.rms_m = points.Values(0, 0);
      rms.frames_per_point = points.frames_per_point();
      if (rms.frames_per_point > 1) {
        rms.min_rms_m = points.Values(0, 1);
        rms.max_rms_m = points.Values(0, 2);
      }
      for (const NamedFile& f : RenderIkMarkerRmsPlot(rms)) out.WriteFile(f.file_name, f.bytes);
      TrialAngleSeries angles;
      angles.time_s = rms.time_s;
      angles.frames_per_point = rms.frames_per_point;
      angles.amplitude_rad = points.Values(1, 0);
      for (size_t k = 0; k < curves.size(); ++k) {
        const int c = 2 + 3 * static_cast<int>(k);
        angles.curves.push_back(static_cast<SegmentKind>(curves[k]));
        angles.ferguson_rad.push_back(points.Values(c, 0));
        angles.apex_coronal_rad.push_back(points.Values(c + 1, 0));
        angles.apex_axial_rad.push_back(points.Values(c + 2, 0));
        angles.apex.push_back(patient->segments[curves[k]]->apex);
      }
      for (const NamedFile& f : RenderIkAnglePlot(angles)) out.WriteFile(f.file_name, f.bytes);
    }
    const std::vector<TrialFrame> picked = strip.Picked();
    if (picked.size() > 1) {
      TrialFramesOptions strip_options;
      strip_options.width_px = kFilmstripFrameWidth_px;
      strip_options.height_px = kFilmstripHeight_px;
      std::vector<RgbaImage> images;
      const RenderResult r =
          RenderTrialFrames(picked, standing, LoadMorphometryTable(morphometry_path), strip_options,
                            [&](size_t, const RgbaImage& i) { images.push_back(i); });
      if (!r.ok()) throw std::runtime_error("filmstrip snapshot: " + r.message);
      out.WriteFile("filmstrip.png", EncodePng(TileSideBySide(images)));
    }
  }
  out.Commit();
  return step;
}

}  // namespace spine
