#pragma once
// Charts as figures (rendering/figure: PNG, SVG and PDF from one drawing):
// grouped bars, bars per item, positions per level on the coronal and
// sagittal planes, and residuals per level. Every plot returns what it drew
// (bar rectangles, point positions, panels) next to the image. Deterministic:
// the same data and options give the same pixels.
//
// Bar values are drawn as given, in the unit the y label names (e.g.
// degrees, mm); positions are taken in metres and drawn in millimetres.

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "rendering/colour.h"
#include "rendering/figure.h"
#include "rendering/image.h"

namespace spine {

struct PlotOptions {
  int width_px = 960;
  int height_px = 600;
  /// Em size of tick and axis labels, px; titles are 1.25 times larger, bold.
  double font_size_px = 16.0;
  Rgba background = colours::kBackground;
  /// False (and *error set) if a size is outside [240, 8192] px or the font
  /// size outside [6, 64] px.
  bool IsValid(std::string* error) const;
};

/// A journal's single column, mm (Elsevier 90, Springer 84, IEEE 88.9).
inline constexpr double kJournalColumnWidth_mm = 85.0;
/// The print layout's width, px: a chart laid out this wide and set one
/// column wide prints its 16 px text at 7.0 pt, the smallest size most
/// journals accept (6-8 pt).
inline constexpr int kColumnLayoutWidth_px = 550;
/// The print layout's least height / width: room for the axes between a
/// two-line title and legend above and upright category names below.
inline constexpr double kColumnMinAspect = 0.75;

/// `screen` laid out for a journal column: kColumnLayoutWidth_px wide, the
/// screen aspect (at least kColumnMinAspect), the same font size.
PlotOptions ColumnPlotOptions(const PlotOptions& screen);

/// The size in pt of `font_px` text on a `layout_width_px` figure set
/// kJournalColumnWidth_mm wide.
double ColumnTextSize_pt(double font_px, int layout_width_px = kColumnLayoutWidth_px);

/// A one-page PDF kJournalColumnWidth_mm wide holding `figure` scaled to
/// that width (vectors and text stay vectors).
std::string EncodeColumnPdf(const Figure& figure);

/// One series of a bar chart: one value per category; NaN draws no bar.
struct BarSeries {
  std::string name;
  std::vector<double> values;
  Rgba colour = colours::kSeries[0];
};

/// Bars grouped by category, one bar per series in each group (e.g. the
/// Ferguson angle per segment, measured vs simulated). Values may be negative.
struct GroupedBarChart {
  std::string title;
  std::string y_label;
  std::vector<std::string> categories;
  std::vector<BarSeries> series;
  bool IsValid(std::string* error) const;
};

/// One bar per item (e.g. the error of each marker), >= 0 or signed.
struct ItemBarChart {
  std::string title;
  std::string y_label;
  std::vector<std::string> items;
  std::vector<double> values;
  Rgba colour = colours::kSeries[0];
};

/// One signed bar per level or functional unit (e.g. the equilibrium or fit
/// residual), with the zero line emphasised.
struct LevelResidualChart {
  std::string title;
  std::string y_label;
  std::vector<std::string> levels;
  std::vector<double> residuals;
  Rgba colour = colours::kSeries[3];
};

/// Positions of one series (e.g. predicted or true body centres), one per
/// level, global frame, m.
struct LevelSeries {
  std::string name;
  std::vector<Eigen::Vector3d> positions_G_m;
  Rgba colour = colours::kSeries[0];
};

/// Two panels, sharing the vertical axis Z (mm, cephalad up): the coronal
/// plane (horizontal Y, mm, with the patient's left on the panel's LEFT, as
/// in the PA view) and the sagittal plane (horizontal X, mm, anterior on the
/// panel's LEFT, as in the sagittal view from the patient's left).
struct LevelProfileChart {
  std::string title;
  std::vector<LevelSeries> series;
  /// Optional names of the levels, drawn beside the first series' points.
  std::vector<std::string> level_names;
  bool IsValid(std::string* error) const;
};

/// Positive values with their intervals on a logarithmic vertical axis, one
/// column per item, over horizontal bands (e.g. the segment stiffness
/// factors alpha with exp(ln alpha -+ 2 SD) over the flexible / nominal /
/// rigid classes). An interval end beyond the axis (or infinite: an
/// unconstrained factor) is drawn to the axis end with an open end.
struct LogIntervalChart {
  struct Band {
    double lo = 0.0, hi = 0.0;  ///< > 0, in the values' unit
    std::string name;
    Rgba colour = colours::kGrid;
  };
  std::string title;
  std::string y_label;
  std::vector<std::string> items;
  std::vector<double> values;              ///< > 0 and finite
  std::vector<double> low;                 ///< >= 0 (0: unbounded below), <= value
  std::vector<double> high;                ///< >= value, may be infinite
  double axis_min = 0.1, axis_max = 10.0;  ///< 0 < axis_min < axis_max
  std::vector<Band> bands;
  Rgba colour = colours::kSeries[0];
  bool IsValid(std::string* error) const;
};

/// One series of a line chart: a value per x (NaN: a gap in the line) and,
/// optionally, a shaded band [band_low, band_high] per x (e.g. the range of
/// the frames a point summarises; empty: no band).
struct LineSeries {
  std::string name;
  std::vector<double> y;
  std::vector<double> band_low, band_high;
  Rgba colour = colours::kSeries[0];
};

/// Lines against a continuous horizontal axis (e.g. time in a trial).
struct LineChart {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<double> x;  ///< finite, increasing
  std::vector<LineSeries> series;
  bool IsValid(std::string* error) const;
};

/// Estimates with their intervals on a horizontal linear axis, one row per
/// item, top to bottom, and a pooled estimate as a diamond below them (a
/// forest plot: e.g. each patient's estimate of an effect and the cohort's).
struct ForestChart {
  std::string title;
  std::string x_label;
  std::vector<std::string> items;
  std::vector<double> values, low, high;  ///< per item; a NaN value: no mark
  std::string pooled_label;               ///< empty: no pooled row
  double pooled = 0.0, pooled_low = 0.0, pooled_high = 0.0;
  /// A dashed vertical line (e.g. the effect's null value); NaN: none.
  double reference = std::numeric_limits<double>::quiet_NaN();
  Rgba colour = colours::kSeries[0];
  bool IsValid(std::string* error) const;
};

enum class PlotStatus { kOk, kInvalidInput };

/// One bar as drawn: its category (or item, level), series, value and pixel
/// rectangle (zero height for a zero value).
struct DrawnBar {
  int category = 0;
  int series = 0;
  double value = 0.0;
  PixelRect rect_px;
};

/// One data point as drawn: panel, series, index (level) in the series, its
/// value in the panel's units (mm for positions) and its pixel centre.
struct DrawnPoint {
  int panel = 0;
  int series = 0;
  int index = 0;
  Eigen::Vector2d value = Eigen::Vector2d::Zero();
  Eigen::Vector2d pixel_px = Eigen::Vector2d::Zero();
};

/// A panel's data area and axes: the value range mapped onto area_px and the
/// tick values. A reversed axis grows to the left.
struct DrawnPanel {
  std::string title;
  PixelRect area_px;
  double x_min = 0.0, x_max = 1.0, y_min = 0.0, y_max = 1.0;
  bool x_reversed = false;
  std::vector<double> x_ticks, y_ticks;
  /// The boxes of the x tick labels drawn (continuous x axes only); ticks
  /// whose labels would touch a neighbour's go unlabelled.
  std::vector<PixelRect> x_label_rects_px;
};

/// One interval as drawn: item, value, ends (clamped to the axis) and their
/// pixel heights at column x_px; open_low / open_high when an end was beyond
/// the axis.
struct DrawnInterval {
  int item = 0;
  double value = 0.0, low = 0.0, high = 0.0;
  double x_px = 0.0, value_y_px = 0.0, low_y_px = 0.0, high_y_px = 0.0;
  bool open_low = false, open_high = false;
};

struct PlotResult {
  PlotStatus status = PlotStatus::kInvalidInput;
  std::string message;
  RgbaImage image;                       ///< the figure rasterised
  std::shared_ptr<const Figure> figure;  ///< for SVG and PDF; null unless ok()
  std::vector<DrawnPanel> panels;
  std::vector<DrawnBar> bars;
  std::vector<DrawnPoint> points;
  std::vector<DrawnInterval> intervals;

  bool ok() const { return status == PlotStatus::kOk; }
};

PlotResult PlotGroupedBars(const GroupedBarChart& chart,
                           const PlotOptions& options = PlotOptions());
PlotResult PlotItemBars(const ItemBarChart& chart, const PlotOptions& options = PlotOptions());
PlotResult PlotLevelResiduals(const LevelResidualChart& chart,
                              const PlotOptions& options = PlotOptions());
PlotResult PlotLevelProfiles(const LevelProfileChart& chart,
                             const PlotOptions& options = PlotOptions());
PlotResult PlotLogIntervals(const LogIntervalChart& chart,
                            const PlotOptions& options = PlotOptions());
/// Points are reported for every finite value (panel 0, series, index).
PlotResult PlotLines(const LineChart& chart, const PlotOptions& options = PlotOptions());
/// points: one per item with a value (index = item, value = (estimate,
/// row)) and the pooled one (index = items.size()); panels[0] its axis.
PlotResult PlotForest(const ForestChart& chart, const PlotOptions& options = PlotOptions());

/// "Nice" tick values (1, 2 or 5 x 10^k apart) covering [lo, hi] with about
/// `target` intervals; the first and last ticks enclose the range.
std::vector<double> NiceTicks(double lo, double hi, int target);

}  // namespace spine
