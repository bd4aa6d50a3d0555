#include "rendering/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace spine {
namespace {

constexpr double kPad_px = 10.0;
constexpr double kTickLength_px = 5.0;
constexpr double kTickLabelGap_px = 4.0;
constexpr int kTargetTicks = 6;
/// Fraction of a category's slot its group of bars fills.
constexpr double kGroupFill = 0.8;
/// A profile panel spans at least this much horizontally, mm, so a straight
/// spine does not get a zero-width axis.
constexpr double kMinProfileSpan_mm = 20.0;
constexpr double kMmPerM = 1e3;
/// Smallest data area that still shows bars or points, px.
constexpr double kMinArea_px = 24.0;
constexpr double kMinFontSize_px = 6.0;
constexpr double kMaxFontSize_px = 64.0;
/// Titles are set this much larger than the other text, in bold.
constexpr double kTitleScale = 1.25;
/// A forest plot's axis reaches this many times the span of the estimates
/// (with the pooled interval and the reference) beyond it on each side; a
/// patient's interval reaching further ends in an arrowhead.
constexpr double kForestIntervalReach = 0.5;

PlotResult Invalid(const std::string& message) {
  PlotResult r;
  r.status = PlotStatus::kInvalidInput;
  r.message = message;
  return r;
}

// The answer when the labels leave the data no room.
PlotResult NoRoom(const PlotOptions& o) {
  return Invalid("plot: " + std::to_string(o.width_px) + " x " + std::to_string(o.height_px) +
                 " px leaves no room for the data next to the labels");
}

Font TextFont(const PlotOptions& o) { return {o.font_size_px, false}; }
Font TitleFont(const PlotOptions& o) { return {kTitleScale * o.font_size_px, true}; }
double TextHeight(const Font& f) { return MeasureText("Ag", f).height_px; }
double TextWidth(const std::string& text, const Font& f) { return MeasureText(text, f).width_px; }

std::string FormatTick(double v, double step) {
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  if (std::abs(v) < 1e-9 * step) v = 0.0;  // no "-0"
  char buffer[48];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, v);
  return buffer;
}

struct Axis {
  double lo = 0.0;
  double hi = 1.0;
  std::vector<double> ticks;
  bool reversed = false;
  double step() const { return ticks.size() > 1 ? ticks[1] - ticks[0] : hi - lo; }
};

Axis MakeAxis(double lo, double hi) {
  Axis a;
  a.ticks = NiceTicks(lo, hi, kTargetTicks);
  a.lo = a.ticks.front();
  a.hi = a.ticks.back();
  return a;
}

double MapX(const Axis& a, const PixelRect& r, double v) {
  double t = (v - a.lo) / (a.hi - a.lo);
  if (a.reversed) t = 1.0 - t;
  return r.x0 + t * r.width();
}
double MapY(const Axis& a, const PixelRect& r, double v) {
  return r.y1 - (v - a.lo) / (a.hi - a.lo) * r.height();
}

double TickLabelWidth(const Axis& a, const Font& font) {
  double w = 0.0;
  for (double t : a.ticks) w = std::max(w, TextWidth(FormatTick(t, a.step()), font));
  return w;
}

// `text` broken at spaces into lines no wider than `width` (a word wider
// than that keeps a line of its own).
std::vector<std::string> WrapText(const std::string& text, const Font& font, double width) {
  std::vector<std::string> lines;
  std::string line;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find(' ', start);
    if (end == std::string::npos) end = text.size();
    const std::string word = text.substr(start, end - start);
    const std::string longer = line.empty() ? word : line + " " + word;
    if (!line.empty() && TextWidth(longer, font) > width) {
      lines.push_back(line);
      line = word;
    } else {
      line = longer;
    }
    start = end + 1;
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

// Title centred at the top, on as many lines as the width needs; returns
// the y below it.
double DrawTitle(const std::string& title, const Font& font, Figure* fig) {
  if (title.empty()) return kPad_px;
  double y = kPad_px;
  for (const std::string& line : WrapText(title, font, fig->width_px() - 2.0 * kPad_px)) {
    fig->DrawText(line, 0.5 * fig->width_px(), y, font, colours::kText, TextAnchor::kTopCentre);
    y += TextHeight(font);
  }
  return y + kPad_px;
}

struct LegendEntry {
  std::string name;
  Rgba colour;
};

// The legend's entries in centred rows that fit the figure's width.
std::vector<std::vector<LegendEntry>> LegendRows(const std::vector<LegendEntry>& entries,
                                                 const Font& font, double width) {
  const double swatch = TextHeight(font);
  std::vector<std::vector<LegendEntry>> rows(1);
  double row_w = 0.0;
  for (const LegendEntry& e : entries) {
    const double w = swatch + 6.0 + TextWidth(e.name, font) + 3.0 * kPad_px;
    if (!rows.back().empty() && row_w + w > width - 2.0 * kPad_px) {
      rows.emplace_back();
      row_w = 0.0;
    }
    rows.back().push_back(e);
    row_w += w;
  }
  return rows;
}

// The height DrawLegend takes.
double LegendHeight(const std::vector<LegendEntry>& entries, const Font& font, double width) {
  if (entries.empty()) return 0.0;
  return LegendRows(entries, font, width).size() * (TextHeight(font) + kPad_px);
}

// Centred rows of swatches and names from y; returns the y below them.
double DrawLegend(const std::vector<LegendEntry>& entries, double y, const Font& font,
                  Figure* fig) {
  const double swatch = TextHeight(font);
  for (const std::vector<LegendEntry>& row : LegendRows(entries, font, fig->width_px())) {
    double total = 0.0;
    for (const LegendEntry& e : row)
      total += swatch + 6.0 + TextWidth(e.name, font) + 3.0 * kPad_px;
    double x = 0.5 * (fig->width_px() - total);
    for (const LegendEntry& e : row) {
      fig->FillRect({x, y + 0.15 * swatch, x + 0.7 * swatch, y + 0.85 * swatch}, e.colour);
      x += swatch + 6.0;
      fig->DrawText(e.name, x - 0.3 * swatch, y, font, colours::kText);
      x += TextWidth(e.name, font) + 3.0 * kPad_px;
    }
    y += swatch + kPad_px;
  }
  return y;
}

// A vertical axis label on as many columns as `height` needs (the axes'
// height, estimated before their layout); read upward, first line left.
struct YLabel {
  std::vector<std::string> lines;
  // The room it takes left of the tick labels.
  double Width(const Font& font) const {
    return lines.empty() ? 0.0 : lines.size() * TextHeight(font) + kPad_px;
  }
  void Draw(double x, double y_centre, const Font& font, Figure* fig) const {
    for (size_t i = 0; i < lines.size(); ++i) {
      fig->DrawText(lines[i], x + i * TextHeight(font), y_centre, font, colours::kText,
                    TextAnchor::kCentreLeft, TextDirection::kUpward);
    }
  }
};
YLabel MakeYLabel(const std::string& text, const Font& font, double height) {
  if (text.empty()) return {};
  return {WrapText(text, font, height)};
}

// Tick marks of a vertical axis and their labels (one per tick).
void DrawYTicks(const Axis& a, const PixelRect& area, const std::vector<std::string>& labels,
                const Font& font, Figure* fig) {
  for (size_t i = 0; i < a.ticks.size(); ++i) {
    const double y = std::round(MapY(a, area, a.ticks[i]));
    fig->FillRect({area.x0 - kTickLength_px, y - 0.5, area.x0, y + 0.5}, colours::kText);
    fig->DrawText(labels[i], area.x0 - kTickLength_px - kTickLabelGap_px, y, font, colours::kText,
                  TextAnchor::kCentreRight);
  }
}

// Horizontal grid lines, tick marks and labels of a vertical axis.
void DrawYAxis(const Axis& a, const PixelRect& area, const Font& font, Figure* fig) {
  std::vector<std::string> labels;
  for (double t : a.ticks) {
    const double y = std::round(MapY(a, area, t));
    fig->FillRect({area.x0, y - 0.5, area.x1, y + 0.5}, colours::kGrid);
    labels.push_back(FormatTick(t, a.step()));
  }
  DrawYTicks(a, area, labels, font, fig);
}

// Vertical grid lines, tick marks and labels of a horizontal axis.
// Grid lines and ticks at every tick; labels at every k-th tick, the least k
// whose labels do not touch (counted from the tick at zero when there is
// one, so zero keeps its label).
std::vector<PixelRect> DrawXAxis(const Axis& a, const PixelRect& area, const Font& font,
                                 Figure* fig) {
  std::vector<PixelRect> labels;
  const size_t n = a.ticks.size();
  double label_w = 0.0;
  size_t zero = 0;
  for (size_t i = 0; i < n; ++i) {
    label_w = std::max(label_w, TextWidth(FormatTick(a.ticks[i], a.step()), font));
    if (std::abs(a.ticks[i]) < 1e-9 * a.step()) zero = i;
  }
  const double spacing = n > 1 ? area.width() / (n - 1) : area.width();
  size_t every = 1;
  while (every < n && every * spacing < label_w + kPad_px) ++every;
  for (size_t i = 0; i < n; ++i) {
    const double x = std::round(MapX(a, area, a.ticks[i]));
    fig->FillRect({x - 0.5, area.y0, x + 0.5, area.y1}, colours::kGrid);
    fig->FillRect({x - 0.5, area.y1, x + 0.5, area.y1 + kTickLength_px}, colours::kText);
    if ((i + every - zero % every) % every != 0) continue;
    const std::string text = FormatTick(a.ticks[i], a.step());
    const double y = area.y1 + kTickLength_px + kTickLabelGap_px;
    fig->DrawText(text, x, y, font, colours::kText, TextAnchor::kTopCentre);
    labels.push_back(TextRect(text, x, y, font, TextAnchor::kTopCentre));
  }
  return labels;
}

void DrawFrame(const PixelRect& area, Figure* fig) {
  fig->StrokeRect({area.x0 - 1.0, area.y0 - 1.0, area.x1 + 1.0, area.y1 + 1.0}, 1.0,
                  colours::kText);
}

// The figure and its raster into `result`, marked OK.
void Finish(Figure&& fig, std::string message, PlotResult* result) {
  result->image = fig.Rasterise();
  result->figure = std::make_shared<Figure>(std::move(fig));
  result->status = PlotStatus::kOk;
  result->message = std::move(message);
}

DrawnPanel Describe(const std::string& title, const PixelRect& area, const Axis& x, const Axis& y) {
  DrawnPanel p;
  p.title = title;
  p.area_px = area;
  p.x_min = x.lo;
  p.x_max = x.hi;
  p.x_reversed = x.reversed;
  p.x_ticks = x.ticks;
  p.y_min = y.lo;
  p.y_max = y.hi;
  p.y_ticks = y.ticks;
  return p;
}

bool Fail(std::string* error, const std::string& what) {
  if (error) *error = what;
  return false;
}

// The shared bar chart.
struct BarInput {
  std::string title;
  std::string y_label;
  std::vector<std::string> categories;
  std::vector<BarSeries> series;
  bool legend = true;
  bool emphasise_zero = false;
};

PlotResult DrawBars(const BarInput& in, const PlotOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) return Invalid("PlotOptions: " + error);
  const Font s = TextFont(options);
  PlotResult result;
  Figure fig(options.width_px, options.height_px, options.background);
  const double W = options.width_px, H = options.height_px;

  double top = DrawTitle(in.title, TitleFont(options), &fig);
  std::vector<LegendEntry> legend;
  if (in.legend) {
    for (const BarSeries& series : in.series) legend.push_back({series.name, series.colour});
  }
  const double legend_y = top;
  top += LegendHeight(legend, s, W);

  double lo = 0.0, hi = 0.0;
  for (const BarSeries& series : in.series) {
    for (double v : series.values) {
      if (std::isnan(v)) continue;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  if (hi == lo) hi = lo + 1.0;
  const Axis y_axis = MakeAxis(lo, hi);

  const YLabel y_label = MakeYLabel(in.y_label, s, H - top - 3.0 * TextHeight(s));
  const double left =
      kPad_px + y_label.Width(s) + TickLabelWidth(y_axis, s) + kTickLabelGap_px + kTickLength_px;
  const double right = 2.0 * kPad_px;
  const int n = static_cast<int>(in.categories.size());
  const double slot = (W - left - right) / n;
  double label_w = 0.0;
  for (const std::string& c : in.categories) label_w = std::max(label_w, TextWidth(c, s));
  const bool upright = label_w <= slot - 4.0;
  const double bottom =
      kTickLength_px + kTickLabelGap_px + (upright ? TextHeight(s) : label_w) + kPad_px;
  const PixelRect area{left, top + 0.5 * TextHeight(s), W - right, H - bottom};
  if (area.width() < kMinArea_px || area.height() < kMinArea_px) {
    return NoRoom(options);
  }

  DrawYAxis(y_axis, area, s, &fig);
  const int ns = static_cast<int>(in.series.size());
  const double bar_w = kGroupFill * slot / ns;
  const double gap = ns > 1 && bar_w >= 4.0 ? 1.0 : 0.0;
  const double y_zero = MapY(y_axis, area, 0.0);
  for (int c = 0; c < n; ++c) {
    const double group_x0 = area.x0 + c * slot + 0.5 * (1.0 - kGroupFill) * slot;
    for (int k = 0; k < ns; ++k) {
      const double v = in.series[k].values[c];
      if (std::isnan(v)) continue;
      const double x0 = group_x0 + k * bar_w;
      const double y_v = MapY(y_axis, area, v);
      const PixelRect rect{x0, std::min(y_zero, y_v), x0 + bar_w - gap, std::max(y_zero, y_v)};
      fig.FillRect(rect, in.series[k].colour);
      result.bars.push_back({c, k, v, rect});
    }
    const double cx = area.x0 + (c + 0.5) * slot;
    if (upright) {
      fig.DrawText(in.categories[c], cx, area.y1 + kTickLength_px + kTickLabelGap_px, s,
                   colours::kText, TextAnchor::kTopCentre);
    } else {
      fig.DrawText(in.categories[c], cx, area.y1 + kTickLength_px + kTickLabelGap_px, s,
                   colours::kText, TextAnchor::kTopCentre, TextDirection::kUpward);
    }
    fig.FillRect({cx - 0.5, area.y1, cx + 0.5, area.y1 + kTickLength_px}, colours::kText);
  }
  const double zero_w = in.emphasise_zero ? 2.0 : 1.0;
  fig.FillRect({area.x0, y_zero - 0.5 * zero_w, area.x1, y_zero + 0.5 * zero_w}, colours::kText);
  DrawFrame(area, &fig);
  y_label.Draw(kPad_px, 0.5 * (area.y0 + area.y1), s, &fig);
  if (!legend.empty()) DrawLegend(legend, legend_y, s, &fig);
  Axis x_axis;
  x_axis.lo = 0.0;
  x_axis.hi = n;
  result.panels.push_back(Describe(in.title, area, x_axis, y_axis));
  Finish(std::move(fig), std::to_string(result.bars.size()) + " bars", &result);
  return result;
}

bool ValuesValid(const std::vector<double>& values, size_t expected, const std::string& what,
                 std::string* error) {
  if (values.size() != expected) {
    return Fail(error, what + ": " + std::to_string(values.size()) + " values for " +
                           std::to_string(expected) + " categories");
  }
  for (double v : values) {
    if (std::isinf(v)) return Fail(error, what + ": values must be finite or NaN (no bar)");
  }
  return true;
}

// Marker of series k: disc, cross, square, then again.
void DrawMarker(int k, const Eigen::Vector2d& p, const Font& font, const Rgba& colour,
                Figure* fig) {
  const double r = 0.25 * font.size_px + 1.0;
  switch (k % 3) {
    case 0:
      fig->FillDisc(p, r, colour);
      break;
    case 1:
      fig->DrawCross(p, r + 1.0, 0.125 * font.size_px + 1.0, colour);
      break;
    default:
      fig->FillRect({p.x() - r + 0.5, p.y() - r + 0.5, p.x() + r - 0.5, p.y() + r - 0.5}, colour);
  }
}

}  // namespace

std::vector<double> NiceTicks(double lo, double hi, int target) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return {0.0, 1.0};
  if (hi < lo) std::swap(lo, hi);
  if (hi == lo) hi = lo + 1.0;
  target = std::max(target, 1);
  const double raw = (hi - lo) / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / magnitude;
  const double step = (norm <= 1.0   ? 1.0
                       : norm <= 2.0 ? 2.0
                       : norm <= 5.0 ? 5.0
                                     : 10.0) *
                      magnitude;
  const double k0 = std::floor(lo / step + 1e-9);
  const double k1 = std::ceil(hi / step - 1e-9);
  std::vector<double> ticks;
  for (double k = k0; k <= k1 + 0.5; k += 1.0) ticks.push_back(k * step);
  if (ticks.size() < 2) ticks.push_back(ticks.back() + step);
  return ticks;
}

namespace {
constexpr double kPointsPerMm = 72.0 / 25.4;
}  // namespace

PlotOptions ColumnPlotOptions(const PlotOptions& screen) {
  PlotOptions column = screen;
  column.width_px = kColumnLayoutWidth_px;
  const double aspect =
      std::max(kColumnMinAspect, static_cast<double>(screen.height_px) / screen.width_px);
  column.height_px = static_cast<int>(std::lround(aspect * kColumnLayoutWidth_px));
  return column;
}

double ColumnTextSize_pt(double font_px, int layout_width_px) {
  return font_px * kJournalColumnWidth_mm * kPointsPerMm / layout_width_px;
}

std::string EncodeColumnPdf(const Figure& figure) {
  const double scale = kJournalColumnWidth_mm * kPointsPerMm / figure.width_px();
  // Whole points: the page is at most one point wider than the column.
  Figure page(static_cast<int>(std::ceil(scale * figure.width_px())),
              static_cast<int>(std::ceil(scale * figure.height_px())), colours::kBackground);
  page.DrawFigure(figure, 0.0, 0.0, scale);
  return page.EncodePdf();
}

bool PlotOptions::IsValid(std::string* error) const {
  if (width_px < 240 || width_px > 8192 || height_px < 240 || height_px > 8192) {
    return Fail(error, "width_px and height_px must lie in [240, 8192], got " +
                           std::to_string(width_px) + " x " + std::to_string(height_px));
  }
  if (!(font_size_px >= kMinFontSize_px && font_size_px <= kMaxFontSize_px)) {
    return Fail(error, "font_size_px must lie in [6, 64], got " + std::to_string(font_size_px));
  }
  if (!background.IsValid()) return Fail(error, "background colour channels must lie in [0, 1]");
  return true;
}

bool GroupedBarChart::IsValid(std::string* error) const {
  if (categories.empty()) return Fail(error, "no categories");
  if (series.empty()) return Fail(error, "no series");
  for (const BarSeries& s : series) {
    if (!ValuesValid(s.values, categories.size(), "series '" + s.name + "'", error)) return false;
    if (!s.colour.IsValid())
      return Fail(error, "series '" + s.name + "': colour channels must lie in [0, 1]");
  }
  return true;
}

bool LevelProfileChart::IsValid(std::string* error) const {
  if (series.empty()) return Fail(error, "no series");
  size_t longest = 0;
  for (const LevelSeries& s : series) {
    if (s.positions_G_m.empty()) return Fail(error, "series '" + s.name + "': no positions");
    for (const Eigen::Vector3d& p : s.positions_G_m) {
      if (!p.allFinite()) return Fail(error, "series '" + s.name + "': positions must be finite");
    }
    if (!s.colour.IsValid())
      return Fail(error, "series '" + s.name + "': colour channels must lie in [0, 1]");
    longest = std::max(longest, s.positions_G_m.size());
  }
  if (!level_names.empty() && level_names.size() != series.front().positions_G_m.size()) {
    return Fail(error, "level_names: " + std::to_string(level_names.size()) + " names for " +
                           std::to_string(series.front().positions_G_m.size()) +
                           " positions of the first series");
  }
  return true;
}

PlotResult PlotGroupedBars(const GroupedBarChart& chart, const PlotOptions& options) {
  std::string error;
  if (!chart.IsValid(&error)) return Invalid("GroupedBarChart: " + error);
  return DrawBars({chart.title, chart.y_label, chart.categories, chart.series, true, false},
                  options);
}

PlotResult PlotItemBars(const ItemBarChart& chart, const PlotOptions& options) {
  GroupedBarChart grouped{
      chart.title, chart.y_label, chart.items, {{"", chart.values, chart.colour}}};
  std::string error;
  if (!grouped.IsValid(&error)) return Invalid("ItemBarChart: " + error);
  return DrawBars({chart.title, chart.y_label, chart.items, grouped.series, false, false}, options);
}

PlotResult PlotLevelResiduals(const LevelResidualChart& chart, const PlotOptions& options) {
  GroupedBarChart grouped{
      chart.title, chart.y_label, chart.levels, {{"", chart.residuals, chart.colour}}};
  std::string error;
  if (!grouped.IsValid(&error)) return Invalid("LevelResidualChart: " + error);
  return DrawBars({chart.title, chart.y_label, chart.levels, grouped.series, false, true}, options);
}

PlotResult PlotLevelProfiles(const LevelProfileChart& chart, const PlotOptions& options) {
  std::string error;
  if (!chart.IsValid(&error)) return Invalid("LevelProfileChart: " + error);
  if (!options.IsValid(&error)) return Invalid("PlotOptions: " + error);
  const Font s = TextFont(options);
  PlotResult result;
  Figure fig(options.width_px, options.height_px, options.background);
  const double W = options.width_px, H = options.height_px;

  double top = DrawTitle(chart.title, TitleFont(options), &fig);
  std::vector<LegendEntry> legend;
  for (const LevelSeries& series : chart.series) legend.push_back({series.name, series.colour});
  top = DrawLegend(legend, top, s, &fig);
  const double panel_title_y = top;
  top += TextHeight(s) + kPad_px;

  // Panel 0: coronal (Y horizontal), panel 1: sagittal (X horizontal); both
  // reversed so the views' left sides match (docs/rendering.md).
  const int horizontal_coordinate[2] = {1, 0};
  const std::string panel_titles[2] = {"Coronal (PA view)", "Sagittal (from the left)"};
  const std::string x_labels[2] = {"Y (mm), patient's left on the left",
                                   "X (mm), anterior on the left"};
  double z_lo = std::numeric_limits<double>::infinity(), z_hi = -z_lo;
  double h_lo[2] = {z_lo, z_lo}, h_hi[2] = {z_hi, z_hi};
  for (const LevelSeries& series : chart.series) {
    for (const Eigen::Vector3d& p : series.positions_G_m) {
      z_lo = std::min(z_lo, kMmPerM * p.z());
      z_hi = std::max(z_hi, kMmPerM * p.z());
      for (int k = 0; k < 2; ++k) {
        h_lo[k] = std::min(h_lo[k], kMmPerM * p(horizontal_coordinate[k]));
        h_hi[k] = std::max(h_hi[k], kMmPerM * p(horizontal_coordinate[k]));
      }
    }
  }
  auto widen = [](double* lo, double* hi) {
    if (*hi - *lo < kMinProfileSpan_mm) {
      const double mid = 0.5 * (*lo + *hi);
      *lo = mid - 0.5 * kMinProfileSpan_mm;
      *hi = mid + 0.5 * kMinProfileSpan_mm;
    }
  };
  widen(&z_lo, &z_hi);
  const Axis z_axis = MakeAxis(z_lo, z_hi);
  Axis h_axis[2];
  for (int k = 0; k < 2; ++k) {
    widen(&h_lo[k], &h_hi[k]);
    h_axis[k] = MakeAxis(h_lo[k], h_hi[k]);
    h_axis[k].reversed = true;
  }

  double names_w = 0.0;
  for (const std::string& name : chart.level_names) names_w = std::max(names_w, TextWidth(name, s));
  // The names start clear of the last x tick label, centred on the panel's edge.
  const double names_gap =
      0.5 * std::max(TickLabelWidth(h_axis[0], s), TickLabelWidth(h_axis[1], s)) + kTickLabelGap_px;
  const double y_label_w = TextHeight(s) + kPad_px;
  const double left =
      kPad_px + y_label_w + TickLabelWidth(z_axis, s) + kTickLabelGap_px + kTickLength_px;
  const double right = (names_w > 0 ? names_w + names_gap : 0.0) + 2.0 * kPad_px;
  const double bottom = kTickLength_px + kTickLabelGap_px + 2.0 * TextHeight(s) + 2.0 * kPad_px;
  const double panel_w = 0.5 * (W - 2.0 * (left + right));
  const double area_y0 = top + 0.5 * TextHeight(s);
  if (panel_w < kMinArea_px || H - bottom - area_y0 < kMinArea_px) {
    return NoRoom(options);
  }
  for (int k = 0; k < 2; ++k) {
    const double x0 = left + k * (panel_w + left + right);
    const PixelRect area{x0, area_y0, x0 + panel_w, H - bottom};
    DrawYAxis(z_axis, area, s, &fig);
    const std::vector<PixelRect> x_labels_px = DrawXAxis(h_axis[k], area, s, &fig);
    DrawFrame(area, &fig);
    fig.DrawText(panel_titles[k], 0.5 * (area.x0 + area.x1), panel_title_y, s, colours::kText,
                 TextAnchor::kTopCentre);
    fig.DrawText(x_labels[k], 0.5 * (area.x0 + area.x1), H - kPad_px, s, colours::kText,
                 TextAnchor::kBottomCentre);
    fig.DrawText("Z (mm)", x0 - left + kPad_px, 0.5 * (area.y0 + area.y1), s, colours::kText,
                 TextAnchor::kCentreLeft, TextDirection::kUpward);
    for (int series = 0; series < static_cast<int>(chart.series.size()); ++series) {
      const LevelSeries& ls = chart.series[series];
      std::vector<Eigen::Vector2d> pixels;
      for (int i = 0; i < static_cast<int>(ls.positions_G_m.size()); ++i) {
        const Eigen::Vector3d& p = ls.positions_G_m[i];
        const Eigen::Vector2d value(kMmPerM * p(horizontal_coordinate[k]), kMmPerM * p.z());
        const Eigen::Vector2d px(MapX(h_axis[k], area, value.x()), MapY(z_axis, area, value.y()));
        pixels.push_back(px);
        result.points.push_back({k, series, i, value, px});
      }
      for (size_t i = 1; i < pixels.size(); ++i)
        fig.DrawLine(pixels[i - 1], pixels[i], 1.5, ls.colour);
      for (const Eigen::Vector2d& px : pixels) DrawMarker(series, px, s, ls.colour, &fig);
      if (series == 0) {
        // A name that would overlap the previous one drawn is left out.
        double last_y = -std::numeric_limits<double>::infinity();
        for (size_t i = 0; i < chart.level_names.size(); ++i) {
          if (std::abs(pixels[i].y() - last_y) < TextHeight(s)) continue;
          fig.DrawText(chart.level_names[i], area.x1 + names_gap, pixels[i].y(), s, colours::kText,
                       TextAnchor::kCentreLeft);
          last_y = pixels[i].y();
        }
      }
    }
    result.panels.push_back(Describe(panel_titles[k], area, h_axis[k], z_axis));
    result.panels.back().x_label_rects_px = x_labels_px;
  }
  Finish(std::move(fig), std::to_string(result.points.size()) + " points", &result);
  return result;
}

bool LogIntervalChart::IsValid(std::string* error) const {
  if (items.empty()) return Fail(error, "no items");
  if (!(axis_min > 0.0 && axis_max > axis_min && std::isfinite(axis_max)))
    return Fail(error, "the axis needs 0 < axis_min < axis_max");
  if (values.size() != items.size() || low.size() != items.size() || high.size() != items.size())
    return Fail(error, "one value, low and high per item");
  for (size_t i = 0; i < items.size(); ++i) {
    if (!(values[i] > 0.0 && std::isfinite(values[i])))
      return Fail(error, items[i] + ": the value must be positive and finite");
    if (!(low[i] >= 0.0 && low[i] <= values[i] && high[i] >= values[i]))
      return Fail(error, items[i] + ": the interval must hold the value");
  }
  for (const Band& b : bands) {
    if (!(b.lo > 0.0 && b.hi > b.lo)) return Fail(error, b.name + ": a band needs 0 < lo < hi");
  }
  return true;
}

PlotResult PlotLogIntervals(const LogIntervalChart& chart, const PlotOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) return Invalid("PlotOptions: " + error);
  if (!chart.IsValid(&error)) return Invalid("plot: " + error);
  const Font s = TextFont(options);
  PlotResult result;
  Figure fig(options.width_px, options.height_px, options.background);
  const double W = options.width_px, H = options.height_px;
  const double top = DrawTitle(chart.title, TitleFont(options), &fig);

  // The axis in log10 units; ticks at 1, 2 and 5 times each decade.
  Axis y_axis;
  y_axis.lo = std::log10(chart.axis_min);
  y_axis.hi = std::log10(chart.axis_max);
  std::vector<std::string> labels;
  for (int decade = static_cast<int>(std::floor(y_axis.lo)) - 1;
       decade <= static_cast<int>(std::ceil(y_axis.hi)); ++decade) {
    for (double m : {1.0, 2.0, 5.0}) {
      const double v = m * std::pow(10.0, decade);
      const double t = std::log10(v);
      if (t < y_axis.lo - 1e-9 || t > y_axis.hi + 1e-9) continue;
      y_axis.ticks.push_back(t);
      char b[32];
      std::snprintf(b, sizeof b, "%g", v);
      labels.push_back(b);
    }
  }
  double tick_w = 0.0;
  for (const std::string& l : labels) tick_w = std::max(tick_w, TextWidth(l, s));
  double band_w = 0.0;
  for (const auto& b : chart.bands) band_w = std::max(band_w, TextWidth(b.name, s));

  const YLabel y_label = MakeYLabel(chart.y_label, s, H - top - 3.0 * TextHeight(s));
  const double left = kPad_px + y_label.Width(s) + tick_w + kTickLabelGap_px + kTickLength_px;
  const double right = 2.0 * kPad_px + band_w;
  // Each item's label on as many lines as its share of the width needs.
  std::vector<std::vector<std::string>> item_lines;
  size_t most_lines = 1;
  for (const std::string& item : chart.items) {
    item_lines.push_back(WrapText(item, s, (W - left - right) / chart.items.size() - kPad_px));
    most_lines = std::max(most_lines, item_lines.back().size());
  }
  const double bottom = kTickLength_px + kTickLabelGap_px + most_lines * TextHeight(s) + kPad_px;
  const PixelRect area{left, top + 0.5 * TextHeight(s), W - right, H - bottom};
  if (area.width() < kMinArea_px || area.height() < kMinArea_px) {
    return NoRoom(options);
  }
  auto y_of = [&](double v) { return MapY(y_axis, area, std::log10(v)); };
  for (const auto& b : chart.bands) {
    const double y0 = std::max(area.y0, y_of(std::min(b.hi, chart.axis_max)));
    const double y1 = std::min(area.y1, y_of(std::max(b.lo, chart.axis_min)));
    if (y1 <= y0) continue;
    fig.FillRect({area.x0, y0, area.x1, y1}, b.colour);
    fig.DrawText(b.name, area.x1 + kPad_px, 0.5 * (y0 + y1), s, colours::kText,
                 TextAnchor::kCentreLeft);
  }
  DrawYTicks(y_axis, area, labels, s, &fig);
  const int n = static_cast<int>(chart.items.size());
  const double slot = area.width() / n;
  const double cap = std::min(0.15 * slot, 12.0);
  const double line_w = std::max(2.0, 0.0625 * s.size_px + 1.0);
  for (int i = 0; i < n; ++i) {
    DrawnInterval d;
    d.item = i;
    d.value = chart.values[i];
    d.open_low = !(chart.low[i] >= chart.axis_min);
    d.open_high = !(chart.high[i] <= chart.axis_max);
    d.low = d.open_low ? chart.axis_min : chart.low[i];
    d.high = d.open_high ? chart.axis_max : chart.high[i];
    d.x_px = area.x0 + (i + 0.5) * slot;
    d.value_y_px = y_of(std::clamp(d.value, chart.axis_min, chart.axis_max));
    d.low_y_px = y_of(d.low);
    d.high_y_px = y_of(d.high);
    fig.DrawLine({d.x_px, d.low_y_px}, {d.x_px, d.high_y_px}, line_w, chart.colour);
    // Closed ends get a cap; an open end (beyond the axis) none.
    if (!d.open_low)
      fig.DrawLine({d.x_px - cap, d.low_y_px}, {d.x_px + cap, d.low_y_px}, line_w, chart.colour);
    if (!d.open_high)
      fig.DrawLine({d.x_px - cap, d.high_y_px}, {d.x_px + cap, d.high_y_px}, line_w, chart.colour);
    fig.FillDisc({d.x_px, d.value_y_px}, 2.0 * line_w, chart.colour);
    for (size_t l = 0; l < item_lines[i].size(); ++l) {
      fig.DrawText(item_lines[i][l], d.x_px,
                   area.y1 + kTickLength_px + kTickLabelGap_px + l * TextHeight(s), s,
                   colours::kText, TextAnchor::kTopCentre);
    }
    result.intervals.push_back(d);
  }
  DrawFrame(area, &fig);
  y_label.Draw(kPad_px, 0.5 * (area.y0 + area.y1), s, &fig);
  Axis x_axis;
  x_axis.lo = 0.0;
  x_axis.hi = n;
  result.panels.push_back(Describe(chart.title, area, x_axis, y_axis));
  Finish(std::move(fig), std::to_string(n) + " intervals", &result);
  return result;
}

bool LineChart::IsValid(std::string* error) const {
  if (x.size() < 2) return Fail(error, "at least two x values needed");
  for (size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i])) return Fail(error, "x values must be finite");
    if (i > 0 && !(x[i] > x[i - 1])) return Fail(error, "x values must increase");
  }
  if (series.empty()) return Fail(error, "no series");
  for (const LineSeries& s : series) {
    if (!ValuesValid(s.y, x.size(), "series '" + s.name + "'", error)) return false;
    const bool band = !s.band_low.empty() || !s.band_high.empty();
    if (band && (!ValuesValid(s.band_low, x.size(), "band of '" + s.name + "'", error) ||
                 !ValuesValid(s.band_high, x.size(), "band of '" + s.name + "'", error))) {
      return false;
    }
    if (!s.colour.IsValid())
      return Fail(error, "series '" + s.name + "': colour channels must lie in [0, 1]");
  }
  return true;
}

PlotResult PlotLines(const LineChart& chart, const PlotOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) return Invalid("PlotOptions: " + error);
  if (!chart.IsValid(&error)) return Invalid("LineChart: " + error);
  const Font s = TextFont(options);
  PlotResult result;
  Figure fig(options.width_px, options.height_px, options.background);
  const double W = options.width_px, H = options.height_px;
  double top = DrawTitle(chart.title, TitleFont(options), &fig);
  std::vector<LegendEntry> legend;
  for (const LineSeries& series : chart.series) {
    if (!series.name.empty()) legend.push_back({series.name, series.colour});
  }
  if (!legend.empty()) top = DrawLegend(legend, top, s, &fig);

  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const LineSeries& series : chart.series) {
    for (const std::vector<double>* v : {&series.y, &series.band_low, &series.band_high}) {
      for (double y : *v) {
        if (std::isnan(y)) continue;
        lo = std::min(lo, y);
        hi = std::max(hi, y);
      }
    }
  }
  if (!std::isfinite(lo)) lo = 0.0, hi = 1.0;
  lo = std::min(lo, 0.0);  // values such as errors read against zero
  if (hi == lo) hi = lo + 1.0;
  const Axis y_axis = MakeAxis(lo, hi);
  Axis x_axis = MakeAxis(chart.x.front(), chart.x.back());
  // The horizontal axis spans the data exactly; ticks inside it.
  x_axis.lo = chart.x.front();
  x_axis.hi = chart.x.back();
  x_axis.ticks.erase(std::remove_if(x_axis.ticks.begin(), x_axis.ticks.end(),
                                    [&](double t) {
                                      return t < x_axis.lo - 1e-9 * (x_axis.hi - x_axis.lo) ||
                                             t > x_axis.hi + 1e-9 * (x_axis.hi - x_axis.lo);
                                    }),
                     x_axis.ticks.end());

  const YLabel y_label = MakeYLabel(chart.y_label, s, H - top - 4.0 * TextHeight(s));
  const double left =
      kPad_px + y_label.Width(s) + TickLabelWidth(y_axis, s) + kTickLabelGap_px + kTickLength_px;
  const double right = 2.0 * kPad_px + 0.5 * TickLabelWidth(x_axis, s);
  const double bottom = kTickLength_px + kTickLabelGap_px + TextHeight(s) +
                        (chart.x_label.empty() ? 0.0 : TextHeight(s) + kPad_px) + kPad_px;
  const PixelRect area{left, top + 0.5 * TextHeight(s), W - right, H - bottom};
  if (area.width() < kMinArea_px || area.height() < kMinArea_px) {
    return NoRoom(options);
  }
  DrawYAxis(y_axis, area, s, &fig);
  const std::vector<PixelRect> x_labels_px = DrawXAxis(x_axis, area, s, &fig);
  const double line_w = std::max(1.5, 0.1 * s.size_px);
  for (int k = 0; k < static_cast<int>(chart.series.size()); ++k) {
    const LineSeries& series = chart.series[k];
    if (!series.band_low.empty()) {
      // The band as one bar per x interval, so gaps stay gaps.
      Rgba band = series.colour;
      band.a = 0.25;
      for (size_t i = 0; i < chart.x.size(); ++i) {
        if (std::isnan(series.band_low[i]) || std::isnan(series.band_high[i])) continue;
        const double xa = i > 0 ? 0.5 * (chart.x[i - 1] + chart.x[i]) : chart.x[i];
        const double xb = i + 1 < chart.x.size() ? 0.5 * (chart.x[i] + chart.x[i + 1]) : chart.x[i];
        fig.FillRect({MapX(x_axis, area, xa), MapY(y_axis, area, series.band_high[i]),
                      MapX(x_axis, area, xb), MapY(y_axis, area, series.band_low[i])},
                     band);
      }
    }
    std::vector<Eigen::Vector2d> pixels;
    for (int i = 0; i < static_cast<int>(chart.x.size()); ++i) {
      const double y = series.y[i];
      if (std::isnan(y)) {
        pixels.push_back(Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN()));
        continue;
      }
      const Eigen::Vector2d px(MapX(x_axis, area, chart.x[i]), MapY(y_axis, area, y));
      pixels.push_back(px);
      result.points.push_back({0, k, i, Eigen::Vector2d(chart.x[i], y), px});
    }
    fig.DrawPolyline(pixels, line_w, series.colour);
  }
  DrawFrame(area, &fig);
  y_label.Draw(kPad_px, 0.5 * (area.y0 + area.y1), s, &fig);
  if (!chart.x_label.empty()) {
    fig.DrawText(chart.x_label, 0.5 * (area.x0 + area.x1), H - kPad_px, s, colours::kText,
                 TextAnchor::kBottomCentre);
  }
  result.panels.push_back(Describe(chart.title, area, x_axis, y_axis));
  result.panels.back().x_label_rects_px = x_labels_px;
  Finish(std::move(fig), std::to_string(result.points.size()) + " points", &result);
  return result;
}

bool ForestChart::IsValid(std::string* error) const {
  if (items.empty() && pooled_label.empty()) return Fail(error, "no items");
  if (values.size() != items.size() || low.size() != items.size() || high.size() != items.size())
    return Fail(error, "one value, low and high per item");
  for (size_t i = 0; i < items.size(); ++i) {
    if (std::isnan(values[i])) continue;
    if (!std::isfinite(values[i]) || !std::isfinite(low[i]) || !std::isfinite(high[i]) ||
        !(low[i] <= values[i] && values[i] <= high[i]))
      return Fail(error, "item " + items[i] + ": expected finite low <= value <= high");
  }
  if (!pooled_label.empty() && !(std::isfinite(pooled_low) && std::isfinite(pooled_high) &&
                                 pooled_low <= pooled && pooled <= pooled_high))
    return Fail(error, "pooled: expected finite low <= value <= high");
  if (!colour.IsValid()) return Fail(error, "colour channels must lie in [0, 1]");
  return true;
}

PlotResult PlotForest(const ForestChart& chart, const PlotOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) return Invalid("PlotOptions: " + error);
  if (!chart.IsValid(&error)) return Invalid("ForestChart: " + error);
  const Font s = TextFont(options);
  PlotResult result;
  Figure fig(options.width_px, options.height_px, options.background);
  const double W = options.width_px, H = options.height_px;
  const double top = DrawTitle(chart.title, TitleFont(options), &fig);
  // The axis holds every estimate, the pooled interval and the reference;
  // the patients' intervals only as far as kForestIntervalReach times that
  // span beyond it (one imprecise patient must not squeeze the others into
  // a column): longer ones end in an arrowhead at the frame.
  double core_lo = std::numeric_limits<double>::infinity(), core_hi = -core_lo;
  double lo = core_lo, hi = core_hi;
  for (size_t i = 0; i < chart.items.size(); ++i) {
    if (std::isnan(chart.values[i])) continue;
    core_lo = std::min(core_lo, chart.values[i]);
    core_hi = std::max(core_hi, chart.values[i]);
    lo = std::min(lo, chart.low[i]);
    hi = std::max(hi, chart.high[i]);
  }
  if (!chart.pooled_label.empty()) {
    core_lo = std::min(core_lo, chart.pooled_low);
    core_hi = std::max(core_hi, chart.pooled_high);
  }
  if (std::isfinite(chart.reference)) {
    core_lo = std::min(core_lo, chart.reference);
    core_hi = std::max(core_hi, chart.reference);
  }
  if (std::isfinite(core_lo)) {
    const double reach = kForestIntervalReach * std::max(core_hi - core_lo, 1e-12);
    lo = std::max(std::min(lo, core_lo), core_lo - reach);
    hi = std::min(std::max(hi, core_hi), core_hi + reach);
  }
  if (!std::isfinite(lo) || !std::isfinite(hi)) lo = 0.0, hi = 1.0;
  if (hi == lo) hi = lo + 1.0;
  const Axis x_axis = MakeAxis(lo, hi);
  const bool pooled_row = !chart.pooled_label.empty();
  const int rows = static_cast<int>(chart.items.size()) + (pooled_row ? 1 : 0);
  double names_w = pooled_row ? TextWidth(chart.pooled_label, s) : 0.0;
  for (const std::string& item : chart.items) names_w = std::max(names_w, TextWidth(item, s));
  const double left = 2.0 * kPad_px + names_w;
  const double right = 2.0 * kPad_px + 0.5 * TickLabelWidth(x_axis, s);
  const double bottom = kTickLength_px + kTickLabelGap_px + TextHeight(s) +
                        (chart.x_label.empty() ? 0.0 : TextHeight(s) + kPad_px) + kPad_px;
  const PixelRect area{left, top + 0.5 * TextHeight(s), W - right, H - bottom};
  const double row_h = area.height() / std::max(1, rows);
  if (area.width() < kMinArea_px || area.height() < kMinArea_px || row_h < TextHeight(s)) {
    return NoRoom(options);
  }
  const std::vector<PixelRect> x_labels_px = DrawXAxis(x_axis, area, s, &fig);
  if (std::isfinite(chart.reference)) {
    const double x = MapX(x_axis, area, chart.reference);
    fig.DrawDashedPolyline({{x, area.y0}, {x, area.y1}}, 1.5, 6.0, colours::kText);
  }
  const double line_w = std::max(1.5, 0.1 * s.size_px);
  const double mark = std::min(0.3 * row_h, 0.45 * TextHeight(s));
  for (size_t i = 0; i < chart.items.size(); ++i) {
    const double y = area.y0 + (i + 0.5) * row_h;
    fig.DrawText(chart.items[i], kPad_px, y, s, colours::kText, TextAnchor::kCentreLeft);
    if (std::isnan(chart.values[i])) continue;
    const double x = MapX(x_axis, area, chart.values[i]);
    const double x_low = MapX(x_axis, area, std::max(chart.low[i], x_axis.lo));
    const double x_high = MapX(x_axis, area, std::min(chart.high[i], x_axis.hi));
    fig.DrawLine({x_low, y}, {x_high, y}, line_w, chart.colour);
    // An interval running off the axis: an arrowhead at the frame.
    const double head = 1.2 * mark;
    if (chart.low[i] < x_axis.lo)
      fig.FillPolygon({{x_low, y}, {x_low + head, y - 0.6 * head}, {x_low + head, y + 0.6 * head}},
                      chart.colour);
    if (chart.high[i] > x_axis.hi)
      fig.FillPolygon(
          {{x_high, y}, {x_high - head, y - 0.6 * head}, {x_high - head, y + 0.6 * head}},
          chart.colour);
    fig.FillRect({x - mark, y - mark, x + mark, y + mark}, chart.colour);
    result.points.push_back(
        {0, 0, static_cast<int>(i), Eigen::Vector2d(chart.values[i], i), Eigen::Vector2d(x, y)});
  }
  if (pooled_row) {
    const double y = area.y0 + (rows - 0.5) * row_h;
    fig.DrawText(chart.pooled_label, kPad_px, y, {s.size_px, true}, colours::kText,
                 TextAnchor::kCentreLeft);
    const double x = MapX(x_axis, area, chart.pooled);
    const double x_low = MapX(x_axis, area, chart.pooled_low);
    const double x_high = MapX(x_axis, area, chart.pooled_high);
    // The diamond: its width the interval, its height a mark's.
    fig.DrawPolyline(
        {{x_low, y}, {x, y - 1.3 * mark}, {x_high, y}, {x, y + 1.3 * mark}, {x_low, y}}, line_w,
        colours::kText);
    fig.FillDisc({x, y}, 0.6 * mark, colours::kText);
    result.points.push_back({0, 1, static_cast<int>(chart.items.size()),
                             Eigen::Vector2d(chart.pooled, rows - 1), Eigen::Vector2d(x, y)});
  }
  DrawFrame(area, &fig);
  if (!chart.x_label.empty()) {
    fig.DrawText(chart.x_label, 0.5 * (area.x0 + area.x1), H - kPad_px, s, colours::kText,
                 TextAnchor::kBottomCentre);
  }
  Axis rows_axis;
  rows_axis.lo = 0.0;
  rows_axis.hi = rows;
  result.panels.push_back(Describe(chart.title, area, x_axis, rows_axis));
  result.panels.back().x_label_rects_px = x_labels_px;
  Finish(std::move(fig), std::to_string(result.points.size()) + " estimates", &result);
  return result;
}

}  // namespace spine
