#include "rendering/snapshots.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <stdexcept>

#include "core/units.h"
#include "personalisation/flexibility.h"
#include "rendering/offscreen_renderer.h"
#include "rendering/plot.h"
#include "rendering/png_writer.h"
#include "rendering/spine_scene.h"

namespace spine {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
double DegOrNaN(const std::optional<double>& rad) { return rad ? units::RadToDeg(*rad) : kNaN; }

// STEM.png and STEM.svg of `draw` at `screen`, and STEM.pdf at the journal
// column layout (ColumnPlotOptions) scaled to the column's width; throws
// naming the chart if it failed.
template <typename Draw>
void AddFigure(const Draw& draw, const PlotOptions& screen, const std::string& stem,
               std::vector<NamedFile>* out) {
  const PlotResult plot = draw(screen);
  if (!plot.ok()) throw std::runtime_error(stem + " plot: " + plot.message);
  out->push_back({stem + ".png", EncodePng(plot.image)});
  out->push_back({stem + ".svg", plot.figure->EncodeSvg()});
  const PlotResult column = draw(ColumnPlotOptions(screen));
  if (!column.ok()) throw std::runtime_error(stem + " plot, column layout: " + column.message);
  out->push_back({stem + ".pdf", EncodeColumnPdf(*column.figure)});
}

}  // namespace

namespace {

/// Image sides, px: those of spine-render.
constexpr int kMinSnapshotSide_px = 16;
constexpr int kMaxSnapshotSide_px = 4096;
/// Room above the render for the title, px.
constexpr double kSnapshotTitleBand_px = 60.0;
constexpr double kAnnotationLine_px = 2.0;
constexpr double kDash_px = 8.0;
/// The construction lines' colours: T1-L5 line, iliac-crest line.
constexpr Rgba kAmplitudeLine{0.80, 0.10, 0.10, 1.0};
constexpr Rgba kStandingLine{0.15, 0.30, 0.75, 1.0};
constexpr Rgba kCrestLine{0.20, 0.20, 0.20, 1.0};

/// The annotations are laid out on a page this wide and scaled with the
/// image, so a smaller image keeps their arrangement.
constexpr double kSnapshotLayoutWidth = 768.0;

// The top `rows` rows of `image` (rows <= image.height).
RgbaImage TopRows(const RgbaImage& image, int rows) {
  RgbaImage out(image.width, rows, Rgba8{255, 255, 255, 255});
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < image.width; ++x) out.Set(x, y, image.At(x, y));
  }
  return out;
}

// Where a bending snapshot's render sits on its page: the page is laid out
// kSnapshotLayoutWidth units wide and rasterised at `scale` px per unit.
struct SnapshotPage {
  double scale = 1.0;
  double title_band = kSnapshotTitleBand_px;  ///< page units, a whole number of px

  // Projected point on the page (the render sits under the title band).
  Eigen::Vector2d OnPage(const Camera& camera, const Eigen::Vector3d& p_G) const {
    return camera.Project(p_G) / scale + Eigen::Vector2d(0.0, title_band);
  }
};

void DrawLegendRow(Figure* fig, double x, double y, const Rgba& colour, const std::string& text,
                   bool line) {
  const Font font{14.0, false};
  if (line) {
    fig->DrawDashedPolyline({{x, y + 9.0}, {x + 22.0, y + 9.0}}, kAnnotationLine_px, 4.0, colour);
  } else {
    fig->FillRect({x + 4.0, y + 2.0, x + 18.0, y + 16.0}, colour);
  }
  fig->DrawText(text, x + 28.0, y, font, colours::kText);
}

}  // namespace

bool BendSnapshotOptions::IsValid(std::string* error) const {
  std::string problem;
  if (views.empty()) problem = "no view";
  for (int side : {width_px, height_px}) {
    if (problem.empty() && (side < kMinSnapshotSide_px || side > kMaxSnapshotSide_px)) {
      problem = "image sides must be " + std::to_string(kMinSnapshotSide_px) + ".." +
                std::to_string(kMaxSnapshotSide_px) + " px, got " + std::to_string(side);
    }
  }
  if (error != nullptr) *error = problem;
  return problem.empty();
}

BendSnapshotScene BendSnapshotSceneOf(const SpineModel& model, const BendingReport& report,
                                      const std::string& patient_id) {
  BendSnapshotScene scene;
  scene.patient_id = patient_id;
  scene.side = report.side == Side::kLeft ? "left" : "right";
  scene.standing.X_G_V = model.X_G_V;
  scene.bent = report.summary.pose;
  scene.pelvis = model.pelvis;
  scene.amplitude_rad = report.summary.amplitude_rad;
  scene.target_amplitude_rad = report.target_amplitude_rad;
  scene.standing_amplitude_rad = report.standing_amplitude_rad;
  scene.segments = model.segments;
  for (int k = 0; k < kNumSegmentKinds; ++k) {
    if (report.bent[k]) scene.bent_ferguson_rad[k] = report.bent[k]->ferguson_rad;
  }
  return scene;
}

std::vector<NamedFile> RenderBendSnapshots(const BendSnapshotScene& scene,
                                           const MorphometryTable& morphometry,
                                           const BendSnapshotOptions& options) {
  const std::vector<RgbaImage> images = RenderBendSnapshotImages(scene, morphometry, options);
  std::vector<NamedFile> out;
  for (size_t k = 0; k < images.size(); ++k)
    out.push_back({ViewName(options.views[k]) + ".png", EncodePng(images[k])});
  return out;
}

std::vector<RgbaImage> RenderBendSnapshotImages(const BendSnapshotScene& in,
                                                const MorphometryTable& morphometry,
                                                const BendSnapshotOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("BendSnapshotOptions: " + error);
  const int width_px = options.width_px;
  SnapshotPage page;
  page.scale = width_px / kSnapshotLayoutWidth;
  const int band_px = static_cast<int>(std::lround(kSnapshotTitleBand_px * page.scale));
  page.title_band = band_px / page.scale;
  const int render_height_px = options.height_px - band_px;
  const double page_height = options.height_px / page.scale;
  SpineSceneInput input;
  input.pose = in.bent;
  input.overlay_pose = in.standing;
  input.pelvis = in.pelvis;
  VertebraTemplates templates;
  if (options.anatomical_meshes) {
    AnatomicalMeshes meshes = MakeAnatomicalMeshes(morphometry, in.pelvis);
    templates = std::move(meshes.vertebrae_V);
    input.pelvis_mesh_G = std::move(meshes.pelvis_G);
  }
  char amplitude[160];
  std::snprintf(amplitude, sizeof amplitude, "amplitude %.1f° (film %.1f°, standing %.1f°)",
                units::RadToDeg(in.amplitude_rad), units::RadToDeg(in.target_amplitude_rad),
                units::RadToDeg(in.standing_amplitude_rad));
  std::vector<RgbaImage> out;
  OffscreenRenderer renderer;
  SpineSceneOptions scene_options;
  scene_options.primary.labels = options.labels;
  const Scene scene = BuildSpineScene(input, morphometry, scene_options, templates);
  for (ViewKind view : options.views) {
    RenderOptions render;
    render.view.kind = view;
    render.view.width_px = width_px;
    render.view.height_px = render_height_px;
    const RenderResult r = renderer.Render(scene, render);
    if (!r.ok()) throw std::runtime_error("snapshot " + ViewName(view) + ": " + r.message);
    const bool coronal = view == ViewKind::kCoronal;
    Figure fig(static_cast<int>(kSnapshotLayoutWidth), static_cast<int>(std::ceil(page_height)),
               colours::kBackground);
    fig.DrawImage(r.image, 0.0, page.title_band, 1.0 / page.scale);
    const std::string who = in.patient_id.empty() ? "" : in.patient_id + ": ";
    const std::string seen = view == ViewKind::kCoronal    ? "PA view"
                             : view == ViewKind::kSagittal ? "seen from the left"
                                                           : ViewName(view) + " view";
    fig.DrawText(who + in.side + " bend, simulated, " + seen, 0.5 * kSnapshotLayoutWidth, 8.0,
                 {18.0, true}, colours::kText, TextAnchor::kTopCentre);
    fig.DrawText(amplitude, 0.5 * kSnapshotLayoutWidth, 34.0, {14.0, false}, colours::kText,
                 TextAnchor::kTopCentre);
    double legend_y = page.title_band + 8.0;
    // The legend on the side the spine bends away from (on the PA view a
    // right bend leans to the image right), so it covers neither pose.
    const bool bends_image_right = coronal && in.side == "right";
    const double legend_x = bends_image_right ? 16.0 : kSnapshotLayoutWidth - 250.0;
    DrawLegendRow(&fig, legend_x, legend_y, colours::kBone, "bent (simulated)", false);
    legend_y += 20.0;
    Rgba standing_colour = colours::kOverlaySpine;
    standing_colour.a = 0.8;
    DrawLegendRow(&fig, legend_x, legend_y, standing_colour, "standing (reconstruction)", false);
    legend_y += 20.0;
    if (coronal) {
      const SpinePose& bent = in.bent;
      const Eigen::Vector3d t1 = bent.X_G_V[0].translation();
      const Eigen::Vector3d l5 = bent.X_G_V[kNumVertebrae - 1].translation();
      fig.DrawDashedPolyline({page.OnPage(r.camera, t1), page.OnPage(r.camera, l5)},
                             kAnnotationLine_px, kDash_px, kAmplitudeLine);
      fig.DrawDashedPolyline(
          {page.OnPage(r.camera, in.standing.X_G_V[0].translation()),
           page.OnPage(r.camera, in.standing.X_G_V[kNumVertebrae - 1].translation())},
          kAnnotationLine_px, kDash_px, kStandingLine);
      DrawLegendRow(&fig, legend_x, legend_y, kAmplitudeLine, "T1–L5 line, bent", true);
      legend_y += 20.0;
      DrawLegendRow(&fig, legend_x, legend_y, kStandingLine, "T1–L5 line, standing", true);
      legend_y += 20.0;
      if (in.pelvis) {
        const Eigen::Vector3d& a = in.pelvis->iliac_crest_left;
        const Eigen::Vector3d& b = in.pelvis->iliac_crest_right;
        fig.DrawPolyline({page.OnPage(r.camera, a), page.OnPage(r.camera, b)}, kAnnotationLine_px,
                         kCrestLine);
        // The cephalad normal to the crest line through its midpoint, in the
        // frontal plane: the amplitude's zero.
        const Eigen::Vector3d mid = 0.5 * (a + b);
        Eigen::Vector3d across = b - a;
        across.x() = 0.0;
        const Eigen::Vector3d up =
            Eigen::Vector3d(0.0, -across.z(), across.y()).normalized() * (t1 - l5).norm();
        const Eigen::Vector3d normal_end = mid + (up.z() < 0.0 ? -up : up);
        fig.DrawDashedPolyline({page.OnPage(r.camera, mid), page.OnPage(r.camera, normal_end)}, 1.0,
                               4.0, kCrestLine);
        DrawLegendRow(&fig, legend_x, legend_y, kCrestLine, "iliac-crest line, its normal", true);
        legend_y += 20.0;
      }
      for (int k = 0; k < kNumSegmentKinds; ++k) {
        const auto& seg = in.segments[k];
        if (!seg || !in.bent_ferguson_rad[k]) continue;
        const Rgba colour = colours::kSeries[k % colours::kSeries.size()];
        const Eigen::Vector2d apex = page.OnPage(r.camera, bent.X_G_V[seg->apex].translation());
        fig.DrawPolyline({page.OnPage(r.camera, bent.X_G_V[seg->upper_end].translation()), apex,
                          page.OnPage(r.camera, bent.X_G_V[seg->lower_end].translation())},
                         kAnnotationLine_px, colour);
        fig.FillDisc(apex, 4.0, colour);
        char label[64];
        std::snprintf(label, sizeof label, "%s Ferguson %.1f°",
                      SegmentAbbreviation(static_cast<SegmentKind>(k)).c_str(),
                      units::RadToDeg(*in.bent_ferguson_rad[k]));
        // On a white box, so the label reads over either pose's bones.
        const Font font{14.0, true};
        const PixelRect box =
            TextRect(label, apex.x() - 12.0, apex.y(), font, TextAnchor::kCentreRight);
        fig.FillRect({box.x0 - 3.0, box.y0 - 1.0, box.x1 + 3.0, box.y1 + 1.0},
                     {1.0, 1.0, 1.0, 0.85});
        fig.DrawText(label, apex.x() - 12.0, apex.y(), font, colour, TextAnchor::kCentreRight);
      }
    }
    RgbaImage image = fig.Rasterise(page.scale);
    out.push_back(image.height == options.height_px ? std::move(image)
                                                    : TopRows(image, options.height_px));
  }
  return out;
}

RenderResult RenderTrialFrames(const std::vector<TrialFrame>& frames, const SpinePose& standing,
                               const MorphometryTable& morphometry,
                               const TrialFramesOptions& options,
                               const std::function<void(size_t, const RgbaImage&)>& emit) {
  SpineSceneOptions scene_options;
  scene_options.primary.labels = options.labels && frames.size() == 1;
  const VertebraTemplates templates =
      options.anatomical_meshes ? MakeAnatomicalMeshes(morphometry, std::nullopt).vertebrae_V
                                : VertebraTemplates();
  const auto scene_of = [&](const TrialFrame& f) {
    SpineSceneInput input;
    input.pose = f.pose;
    input.overlay_pose = standing;
    return BuildSpineScene(input, morphometry, scene_options, templates);
  };
  RenderOptions render;
  render.view.kind = options.view;
  render.view.width_px = options.width_px;
  render.view.height_px = options.height_px;
  std::optional<SceneLabel> label;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  if (frames.size() > 1) {
    // One scale and centre for every frame: the bounds of all (scenes built
    // and dropped one at a time).
    for (const TrialFrame& f : frames) {
      for (const SceneMesh& m : scene_of(f).meshes) {
        lo = lo.cwiseMin(m.vertices_m.rowwise().minCoeff());
        hi = hi.cwiseMax(m.vertices_m.rowwise().maxCoeff());
      }
    }
    const Eigen::Vector3d size = hi - lo;
    const double aspect = static_cast<double>(options.height_px) / options.width_px;
    // Image across: Y (left) in a coronal view, X (anterior) in a sagittal
    // one; the larger of both otherwise.
    const double across = options.view == ViewKind::kCoronal    ? size.y()
                          : options.view == ViewKind::kSagittal ? size.x()
                                                                : size.head<2>().maxCoeff();
    render.view.extent = ViewExtent{0.5 * (lo + hi) + Eigen::Vector3d(0, 0, 0.04 * size.z()),
                                    1.15 * std::max(1.1 * size.z(), across * aspect)};
    label.emplace();
    label->anchor_m =
        Eigen::Vector3d(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), hi.z() + 0.06 * size.z());
    label->size_px = 12.0;
  }
  OffscreenRenderer renderer;
  RenderResult r;
  for (size_t k = 0; k < frames.size(); ++k) {
    Scene scene = scene_of(frames[k]);
    if (label) {
      char text[64];
      std::snprintf(text, sizeof text, "frame %d, %.2f s", frames[k].frame_number,
                    frames[k].time_s);
      label->text = text;
      scene.labels.push_back(*label);
    }
    r = renderer.Render(scene, render);
    if (!r.ok()) return r;
    emit(k, r.image);
  }
  return r;
}

RgbaImage TileSideBySide(const std::vector<RgbaImage>& images) {
  int width = 0;
  for (const RgbaImage& i : images) width += i.width;
  RgbaImage out(width, images.empty() ? 0 : images[0].height, Rgba8{255, 255, 255, 255});
  int x0 = 0;
  for (const RgbaImage& i : images) {
    for (int y = 0; y < std::min(i.height, out.height); ++y) {
      for (int x = 0; x < i.width; ++x) out.Set(x0 + x, y, i.At(x, y));
    }
    x0 += i.width;
  }
  return out;
}

std::vector<long> EvenlySpaced(long count, int n) {
  std::vector<long> picked;
  if (count <= 0 || n <= 0) return picked;
  const long m = std::min<long>(n, count);
  for (long k = 0; k < m; ++k)
    picked.push_back(m == 1 ? 0 : std::lround(k * (count - 1.0) / (m - 1.0)));
  return picked;
}

FilmstripPicker::FilmstripPicker(int n) : n_(n) {
  if (n < 1) throw std::invalid_argument("FilmstripPicker: n must be at least 1");
}

void FilmstripPicker::Add(const TrialFrame& frame) {
  last_ = frame;
  if (seen_++ % stride_ != 0) return;
  kept_.push_back(frame);
  if (kept_.size() < 2 * static_cast<size_t>(n_)) return;
  std::vector<TrialFrame> half;
  for (size_t i = 0; i < kept_.size(); i += 2) half.push_back(std::move(kept_[i]));
  kept_ = std::move(half);
  stride_ *= 2;
}

std::vector<TrialFrame> FilmstripPicker::Picked() const {
  std::vector<TrialFrame> all = kept_;
  if (last_ && (seen_ - 1) % stride_ != 0) all.push_back(*last_);
  std::vector<TrialFrame> out;
  for (long i : EvenlySpaced(static_cast<long>(all.size()), n_)) out.push_back(all[i]);
  return out;
}

std::vector<NamedFile> RenderCohortForestPlot(const std::string& parameter,
                                              const std::vector<std::string>& patient_ids,
                                              const std::vector<double>& estimates,
                                              const std::vector<double>& sds,
                                              const PooledEstimates& pooled, double null_value,
                                              double shared, double shared_sd) {
  if (estimates.size() != patient_ids.size() || sds.size() != patient_ids.size())
    throw std::invalid_argument("RenderCohortForestPlot: one estimate and SD per patient");
  ForestChart chart;
  chart.title = "Each patient's estimate of " + parameter + " (2 SD) and the cohort's";
  chart.x_label = parameter + " (dashed: no effect)";
  chart.items = patient_ids;
  for (size_t i = 0; i < estimates.size(); ++i) {
    const bool usable = std::isfinite(estimates[i]) && std::isfinite(sds[i]) && sds[i] > 0.0;
    chart.values.push_back(usable ? estimates[i] : kNaN);
    chart.low.push_back(usable ? estimates[i] - 2.0 * sds[i] : kNaN);
    chart.high.push_back(usable ? estimates[i] + 2.0 * sds[i] : kNaN);
  }
  if (std::isfinite(shared)) {
    chart.items.push_back("shared fit (2 SD)");
    const bool usable = std::isfinite(shared_sd) && shared_sd > 0.0;
    chart.values.push_back(shared);
    chart.low.push_back(usable ? shared - 2.0 * shared_sd : kNaN);
    chart.high.push_back(usable ? shared + 2.0 * shared_sd : kNaN);
  }
  if (pooled.valid) {
    char label[96];
    std::snprintf(label, sizeof label, "pooled (2 SE; between-patient SD %.3g)", pooled.tau);
    chart.pooled_label = label;
    chart.pooled = pooled.mean;
    chart.pooled_low = pooled.mean - 2.0 * pooled.mean_sd;
    chart.pooled_high = pooled.mean + 2.0 * pooled.mean_sd;
  }
  chart.reference = null_value;
  PlotOptions options;
  options.width_px = 1000;
  options.height_px = std::max(360, 140 + 34 * static_cast<int>(chart.items.size() + 1));
  std::vector<NamedFile> out;
  AddFigure([&](const PlotOptions& o) { return PlotForest(chart, o); }, options, "forest", &out);
  return out;
}

std::vector<size_t> CranialToCaudal(const std::vector<std::string>& names) {
  std::vector<size_t> order(names.size());
  std::vector<int> key(names.size(), kNumVertebrae);
  for (size_t i = 0; i < names.size(); ++i) {
    order[i] = i;
    const std::string& n = names[i];
    size_t end = 0;
    while (end < n.size() && std::isalnum(static_cast<unsigned char>(n[end]))) ++end;
    if (const auto level = ParseLevel(n.substr(0, end))) key[i] = *level;
  }
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return key[a] < key[b]; });
  return order;
}

LogIntervalChart AlphaIntervalChart(const PersonalisationResult& result) {
  LogIntervalChart chart;
  chart.title = "Segment stiffness factor α with its 2 SD interval";
  chart.y_label = "α (log scale)";
  chart.axis_min = kAlphaAxisMin;
  chart.axis_max = kAlphaAxisMax;
  chart.bands = {{kAlphaAxisMin, kFlexibleBelow, "flexible", {0.86, 0.92, 1.00, 1.0}},
                 {kFlexibleBelow, kRigidAbove, "nominal", {0.93, 0.93, 0.93, 1.0}},
                 {kRigidAbove, kAlphaAxisMax, "rigid", {1.00, 0.90, 0.84, 1.0}}};
  for (const SegmentFit& f : result.segments) {
    if (!f.fitted) continue;
    chart.items.push_back(SegmentAbbreviation(f.kind) + ": " + FlexibilityName(f.flexibility) +
                          (f.at_bound ? ", at a bound" : ""));
    chart.values.push_back(f.alpha);
    chart.low.push_back(std::min(f.alpha, std::max(0.0, f.alpha_low)));
    chart.high.push_back(std::isnan(f.alpha_high) ? std::numeric_limits<double>::infinity()
                                                  : std::max(f.alpha, f.alpha_high));
  }
  return chart;
}

std::vector<NamedFile> RenderPersonalisationPlots(const PersonalisationResult& result) {
  std::vector<NamedFile> out;
  GroupedBarChart ferguson;
  ferguson.title = "Ferguson angles on the bending films: measured and simulated";
  ferguson.y_label = "Ferguson angle (°)";
  BarSeries measured{"measured", {}, colours::kSeries[0]};
  BarSeries before{"initial model", {}, colours::kSeries[1]};
  BarSeries after{"personalised", {}, colours::kSeries[2]};
  for (const auto& side : result.sides) {
    if (!side) continue;
    for (int k = 0; k < kNumSegmentKinds; ++k) {
      if (!side->ferguson_before_rad[k]) continue;
      ferguson.categories.push_back(SegmentAbbreviation(static_cast<SegmentKind>(k)) +
                                    (side->side == Side::kLeft ? ", left bend" : ", right bend"));
      measured.values.push_back(DegOrNaN(side->measured_ferguson_rad[k]));
      before.values.push_back(DegOrNaN(side->ferguson_before_rad[k]));
      after.values.push_back(DegOrNaN(side->ferguson_after_rad[k]));
    }
  }
  ferguson.series = {measured, before, after};
  AddFigure([&](const PlotOptions& o) { return PlotGroupedBars(ferguson, o); }, PlotOptions(),
            "ferguson", &out);
  const LogIntervalChart alpha = AlphaIntervalChart(result);
  AddFigure([&](const PlotOptions& o) { return PlotLogIntervals(alpha, o); }, PlotOptions(),
            "alpha", &out);

  GroupedBarChart moments;
  moments.title = "Frontal moment at the curves' apices and junctions (Petit 2004, Table 3)";
  moments.y_label = "Frontal moment (N·m)";
  BarSeries m_before{"initial model", {}, colours::kSeries[1]};
  BarSeries m_after{"personalised", {}, colours::kSeries[2]};
  const char* names[5] = {"LT apex", "T junction", "RT apex", "TL junction", "LL apex"};
  for (const auto& side : result.sides) {
    if (!side) continue;
    const Table3Moments* m[2] = {&side->moments_before_Nm, &side->moments_after_Nm};
    for (int level = 0; level < 5; ++level) {
      moments.categories.push_back(std::string(names[level]) +
                                   (side->side == Side::kLeft ? ", left" : ", right"));
      for (int pass = 0; pass < 2; ++pass) {
        const std::optional<double>* v[5] = {&m[pass]->lt_apex, &m[pass]->t_limit,
                                             &m[pass]->rt_apex, &m[pass]->tl_limit,
                                             &m[pass]->ll_apex};
        (pass == 0 ? m_before : m_after).values.push_back(*v[level] ? **v[level] : kNaN);
      }
    }
  }
  moments.series = {m_before, m_after};
  PlotOptions wide;
  wide.width_px = 1280;
  AddFigure([&](const PlotOptions& o) { return PlotGroupedBars(moments, o); }, wide, "moments",
            &out);
  return out;
}

std::vector<NamedFile> RenderPositionPlots(const SpinePose& predicted, const SpinePose& reference,
                                           const std::string& predicted_name,
                                           const std::string& reference_name) {
  LevelProfileChart chart;
  chart.title = "Vertebral body centres";
  LevelSeries p{predicted_name, {}, colours::kSeries[0]};
  LevelSeries r{reference_name, {}, colours::kSeries[1]};
  for (Level v = 0; v < kNumVertebrae; ++v) {
    p.positions_G_m.push_back(predicted.X_G_V[v].translation());
    r.positions_G_m.push_back(reference.X_G_V[v].translation());
    chart.level_names.push_back(LevelName(v));
  }
  chart.series = {p, r};
  std::vector<NamedFile> out;
  AddFigure([&](const PlotOptions& o) { return PlotLevelProfiles(chart, o); }, PlotOptions(),
            "positions", &out);
  return out;
}

std::vector<NamedFile> RenderScoreProfilePlots(const SpineScore& score,
                                               const std::string& title_suffix) {
  struct Group {
    const char* stem;
    const char* title;
    const char* y_label;
    std::vector<ScoreColumn> columns;
    std::vector<std::string> names;
  };
  const std::vector<Group> groups = {
      {"position_errors",
       "Position error per vertebra",
       "Mean absolute error (mm)",
       {ScoreColumn::k3dDistance, ScoreColumn::kAnteroPosterior, ScoreColumn::kMedioLateral,
        ScoreColumn::kInferoSuperior},
       {"3D distance", "anteroposterior (X)", "mediolateral (Y)", "inferosuperior (Z)"}},
      {"angle_errors",
       "Orientation error per vertebra (ISB angles)",
       "Mean absolute error (°)",
       {ScoreColumn::kCoronal, ScoreColumn::kSagittal, ScoreColumn::kAxial},
       {"coronal", "sagittal", "axial"}}};
  std::vector<NamedFile> out;
  for (const Group& g : groups) {
    GroupedBarChart chart;
    chart.title = std::string(g.title) + title_suffix;
    chart.y_label = g.y_label;
    for (size_t c = 0; c < g.columns.size(); ++c) {
      BarSeries series{g.names[c], {}, colours::kSeries[c % colours::kSeries.size()]};
      for (const ScoreTableRow& row : score.table) {
        if (!ParseLevel(row.name)) continue;  // the "All" row
        if (c == 0) chart.categories.push_back(row.name);
        const MeanSd& cell = row.cells[static_cast<int>(g.columns[c])];
        series.values.push_back(cell.count == 0               ? kNaN
                                : IsAngleColumn(g.columns[c]) ? units::RadToDeg(cell.mae)
                                                              : units::MToMm(cell.mae));
      }
      chart.series.push_back(series);
    }
    PlotOptions wide;
    wide.width_px = 1280;
    AddFigure([&](const PlotOptions& o) { return PlotGroupedBars(chart, o); }, wide, g.stem, &out);
  }
  return out;
}

std::vector<NamedFile> RenderDiscoveryPlots(const DiscoveryResult& result) {
  return RenderResidualPlots(result.residuals, "", "with the named effects");
}

std::vector<NamedFile> RenderResidualPlots(const std::vector<ObservableResidual>& residuals,
                                           const std::string& scope,
                                           const std::string& after_name) {
  std::array<double, kNumVertebrae> before2{}, after2{};
  std::array<int, kNumVertebrae> count{};
  for (const ObservableResidual& r : residuals) {
    if (r.label.kind != "midpoint") continue;
    const auto level = ParseLevel(r.label.name.substr(0, r.label.name.find('.')));
    if (!level) continue;
    before2[*level] += r.before * r.before;
    after2[*level] += r.after * r.after;
    ++count[*level];
  }
  GroupedBarChart chart;
  chart.title = "Held-out endplate-midpoint residual per vertebra" + scope;
  chart.y_label = "RMS residual (mm)";
  BarSeries before{"current model", {}, colours::kSeries[1]};
  BarSeries after{after_name, {}, colours::kSeries[2]};
  for (Level v = 0; v < kNumVertebrae; ++v) {
    chart.categories.push_back(LevelName(v));
    before.values.push_back(count[v] ? std::sqrt(before2[v] / count[v]) : kNaN);
    after.values.push_back(count[v] ? std::sqrt(after2[v] / count[v]) : kNaN);
  }
  chart.series = {before, after};
  PlotOptions wide;
  wide.width_px = 1280;
  std::vector<NamedFile> pngs;
  AddFigure([&](const PlotOptions& o) { return PlotGroupedBars(chart, o); }, wide, "residuals",
            &pngs);

  // Markers on the bending radiographs, when the patient has them: RMS over
  // both sides and the three axes per marker.
  std::map<std::string, std::array<double, 3>> markers;  // before^2, after^2, count
  for (const ObservableResidual& r : residuals) {
    if (r.label.kind != "marker") continue;
    auto& m = markers[r.label.name.substr(0, r.label.name.rfind('.'))];
    m[0] += r.before * r.before;
    m[1] += r.after * r.after;
    m[2] += 1.0;
  }
  if (!markers.empty()) {
    GroupedBarChart mchart;
    mchart.title = "Held-out residual of the skin markers on the bending films" + scope;
    mchart.y_label = "RMS residual (mm)";
    BarSeries mb{"current model", {}, colours::kSeries[1]};
    BarSeries ma{after_name, {}, colours::kSeries[2]};
    std::vector<std::string> names;
    for (const auto& entry : markers) names.push_back(entry.first);
    for (size_t i : CranialToCaudal(names)) {
      const std::array<double, 3>& m = markers.at(names[i]);
      mchart.categories.push_back(names[i]);
      mb.values.push_back(std::sqrt(m[0] / m[2]));
      ma.values.push_back(std::sqrt(m[1] / m[2]));
    }
    mchart.series = {mb, ma};
    AddFigure([&](const PlotOptions& o) { return PlotGroupedBars(mchart, o); }, wide,
              "marker_residuals", &pngs);
  }
  return pngs;
}

std::vector<NamedFile> RenderAvatarMarkerPlot(const AvatarBuildResult& result,
                                              const std::string& patient_id) {
  GroupedBarChart chart;
  chart.title = "Radio-opaque marker error of the avatar, " + patient_id;
  chart.y_label = "Distance to the X-ray marker (mm)";
  BarSeries before{"rigid registration (RANSAC)", {}, colours::kSeries[0]};
  BarSeries after{"pose corrected", {}, colours::kSeries[1]};
  std::vector<std::string> names;
  for (const AvatarMarkerError& e : result.markers) names.push_back(e.name);
  for (size_t i : CranialToCaudal(names)) {
    const AvatarMarkerError& e = result.markers[i];
    chart.categories.push_back(e.name);
    before.values.push_back(units::MToMm(e.before_m));
    after.values.push_back(units::MToMm(e.after_m));
  }
  chart.series = {before, after};
  PlotOptions plot;
  plot.width_px = 1400;
  std::vector<NamedFile> out;
  AddFigure([&](const PlotOptions& o) { return PlotGroupedBars(chart, o); }, plot, "marker_errors",
            &out);
  return out;
}

std::vector<NamedFile> RenderIkMarkerRmsPlot(const MarkerRmsSeries& series) {
  const size_t n = series.time_s.size();
  const bool band = !series.min_rms_m.empty();
  if (series.rms_m.size() != n ||
      (band && (series.min_rms_m.size() != n || series.max_rms_m.size() != n))) {
    throw std::invalid_argument("RenderIkMarkerRmsPlot: one RMS (and range) per time needed");
  }
  LineChart chart;
  chart.title = series.frames_per_point == 1 ? "Marker RMS of the inverse kinematics, per frame"
                                             : "Marker RMS of the inverse kinematics, mean of " +
                                                   std::to_string(series.frames_per_point) +
                                                   " frames a point (their range shaded)";
  chart.x_label = "Time in the trial (s)";
  chart.y_label = "Marker RMS (mm)";
  chart.x = series.time_s;
  LineSeries line{"", {}, {}, {}, colours::kSeries[0]};
  for (size_t i = 0; i < n; ++i) {
    line.y.push_back(units::MToMm(series.rms_m[i]));
    if (band) {
      line.band_low.push_back(units::MToMm(series.min_rms_m[i]));
      line.band_high.push_back(units::MToMm(series.max_rms_m[i]));
    }
  }
  chart.series = {line};
  PlotOptions options;
  options.width_px = 1280;
  options.height_px = 480;
  std::vector<NamedFile> out;
  AddFigure([&](const PlotOptions& o) { return PlotLines(chart, o); }, options, "marker_rms", &out);
  return out;
}

std::vector<NamedFile> RenderIkAnglePlot(const TrialAngleSeries& series) {
  const size_t n = series.time_s.size();
  if (series.amplitude_rad.size() != n || series.ferguson_rad.size() != series.curves.size())
    throw std::invalid_argument("RenderIkAnglePlot: one value per time and curve needed");
  LineChart chart;
  chart.title = series.frames_per_point == 1
                    ? "Bending amplitude and Ferguson angles through the trial"
                    : "Bending amplitude and Ferguson angles, mean of " +
                          std::to_string(series.frames_per_point) + " frames a point";
  chart.x_label = "Time in the trial (s)";
  chart.y_label = "Angle (°)";
  chart.x = series.time_s;
  auto degrees = [&](const std::vector<double>& rad) {
    if (rad.size() != n)
      throw std::invalid_argument("RenderIkAnglePlot: one value per time and curve needed");
    std::vector<double> deg;
    for (double v : rad) deg.push_back(units::RadToDeg(v));
    return deg;
  };
  chart.series.push_back(
      {"amplitude (+: toward the left)", degrees(series.amplitude_rad), {}, {}, colours::kText});
  for (size_t k = 0; k < series.curves.size(); ++k) {
    chart.series.push_back(
        {SegmentAbbreviation(series.curves[k]) + " Ferguson",
         degrees(series.ferguson_rad[k]),
         {},
         {},
         colours::kSeries[static_cast<int>(series.curves[k]) % colours::kSeries.size()]});
  }
  PlotOptions options;
  options.width_px = 1280;
  options.height_px = 560;
  std::vector<NamedFile> out;
  AddFigure([&](const PlotOptions& o) { return PlotLines(chart, o); }, options, "angles", &out);
  if (series.apex.size() != series.curves.size() ||
      series.apex_coronal_rad.size() != series.curves.size() ||
      series.apex_axial_rad.size() != series.curves.size())
    throw std::invalid_argument("RenderIkAnglePlot: one apex series per curve needed");
  const std::string mean =
      series.frames_per_point == 1
          ? ""
          : ", mean of " + std::to_string(series.frames_per_point) + " frames a point";
  for (int which = 0; which < 2; ++which) {
    LineChart apex;
    apex.title = std::string(which == 0 ? "Lateral bending" : "Axial rotation") +
                 " of each apex vertebra from its standing orientation" + mean;
    apex.x_label = chart.x_label;
    // Right-handed about X (anterior): + tilts the top toward the right;
    // about Z (cephalad): + turns the front toward the left.
    apex.y_label = which == 0 ? "Rotation about X (°), +: top toward the right"
                              : "Rotation about Z (°), +: front toward the left";
    apex.x = series.time_s;
    for (size_t k = 0; k < series.curves.size(); ++k) {
      apex.series.push_back(
          {LevelName(series.apex[k]) + " (" + SegmentAbbreviation(series.curves[k]) + " apex)",
           degrees(which == 0 ? series.apex_coronal_rad[k] : series.apex_axial_rad[k]),
           {},
           {},
           colours::kSeries[static_cast<int>(series.curves[k]) % colours::kSeries.size()]});
    }
    AddFigure([&](const PlotOptions& o) { return PlotLines(apex, o); }, options,
              which == 0 ? "apex_lateral_bending" : "apex_axial_rotation", &out);
  }
  return out;
}

}  // namespace spine
