// Charts: the bars and points drawn, where they are, and their colours.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "personalisation/flexibility.h"
#include "personalisation/personalisation.h"
#include "rendering/plot.h"
#include "rendering/snapshots.h"

namespace spine {
namespace {

// Bars are mapped by exact arithmetic from their values.
constexpr double kMappingTolerance_px = 1e-9;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

Rgba8 PixelAt(const RgbaImage& image, const Eigen::Vector2d& p) {
  return image.At(static_cast<int>(std::floor(p.x())), static_cast<int>(std::floor(p.y())));
}
Eigen::Vector2d Centre(const PixelRect& r) { return {0.5 * (r.x0 + r.x1), 0.5 * (r.y0 + r.y1)}; }

GroupedBarChart Ferguson() {
  GroupedBarChart chart;
  chart.title = "Ferguson angles, left bending";
  chart.y_label = "Angle (deg)";
  chart.categories = {"RT", "LL", "LT"};
  chart.series = {{"measured", {20.0, -12.0, 7.5}, colours::kSeries[0]},
                  {"simulated", {18.0, -10.5, kNaN}, colours::kSeries[1]}};
  return chart;
}

TEST(PlotGroupedBars, OneBarPerFiniteValueInSeriesColourAndOrder) {
  const PlotResult r = PlotGroupedBars(Ferguson());
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.bars.size(), 5u);  // the NaN draws no bar
  ASSERT_EQ(r.panels.size(), 1u);
  const DrawnPanel& panel = r.panels[0];
  const double zero_y =
      panel.area_px.y1 - (0.0 - panel.y_min) / (panel.y_max - panel.y_min) * panel.area_px.height();
  for (const DrawnBar& bar : r.bars) {
    // Drawn in its series' colour.
    EXPECT_EQ(PixelAt(r.image, Centre(bar.rect_px)), ToRgba8(Ferguson().series[bar.series].colour));
    // From the zero line, up for positive values and down for negative ones.
    if (bar.value > 0) {
      EXPECT_NEAR(bar.rect_px.y1, zero_y, kMappingTolerance_px);
    } else {
      EXPECT_NEAR(bar.rect_px.y0, zero_y, kMappingTolerance_px);
    }
    // Height proportional to the value.
    EXPECT_NEAR(bar.rect_px.height(),
                std::abs(bar.value) / (panel.y_max - panel.y_min) * panel.area_px.height(),
                kMappingTolerance_px);
  }
  // Groups left to right, series left to right within a group.
  for (size_t i = 1; i < r.bars.size(); ++i)
    EXPECT_GT(r.bars[i].rect_px.x0, r.bars[i - 1].rect_px.x0);
  // The axis covers the data and includes zero.
  EXPECT_LE(panel.y_min, -12.0);
  EXPECT_GE(panel.y_max, 20.0);
}

TEST(PlotItemBars, OneBarPerMarker) {
  ItemBarChart chart;
  chart.title = "Marker error";
  chart.y_label = "Error (mm)";
  for (int i = 0; i < 12; ++i) {
    chart.items.push_back("M" + std::to_string(i + 1));
    chart.values.push_back(0.5 + 0.3 * i);
  }
  const PlotResult r = PlotItemBars(chart);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.bars.size(), 12u);
  for (size_t i = 0; i < r.bars.size(); ++i) {
    EXPECT_EQ(r.bars[i].category, static_cast<int>(i));
    EXPECT_EQ(PixelAt(r.image, Centre(r.bars[i].rect_px)), ToRgba8(chart.colour));
    if (i > 0) {
      EXPECT_GT(r.bars[i].rect_px.height(), r.bars[i - 1].rect_px.height());
    }
  }
}

TEST(PlotLevelResiduals, SignedBarPerLevelWithNarrowLabels) {
  LevelResidualChart chart;
  chart.title = "Residual per level";
  chart.y_label = "Moment (N*m)";
  for (int j = 0; j < 16; ++j) {
    chart.levels.push_back("U" + std::to_string(j));
    chart.residuals.push_back(j % 2 == 0 ? 0.1 * j : -0.05 * j);
  }
  const PlotResult r = PlotLevelResiduals(chart, PlotOptions{480, 360, 9.0, colours::kBackground});
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.bars.size(), 16u);
  const DrawnPanel& panel = r.panels[0];
  const double zero_y =
      panel.area_px.y1 - (0.0 - panel.y_min) / (panel.y_max - panel.y_min) * panel.area_px.height();
  int hanging = 0;
  for (const DrawnBar& bar : r.bars) {
    hanging += bar.value < 0 && std::abs(bar.rect_px.y0 - zero_y) < kMappingTolerance_px &&
               bar.rect_px.y1 > zero_y;
  }
  EXPECT_EQ(hanging, 8);  // j = 1, 3, .., 15 hang below the zero line
}

TEST(PlotLevelProfiles, TwoPanelsWithOnePointPerLevelAndSeries) {
  LevelProfileChart chart;
  chart.title = "Body centres";
  LevelSeries truth{"true", {}, colours::kSeries[0]},
      predicted{"predicted", {}, colours::kSeries[1]};
  for (int v = 0; v < 17; ++v) {
    chart.level_names.push_back(v < 12 ? "T" + std::to_string(v + 1)
                                       : "L" + std::to_string(v - 11));
    const double z = 0.45 - 0.028 * v;
    truth.positions_G_m.push_back({0.01 * std::sin(0.3 * v), 0.02 * std::sin(0.4 * v), z});
    predicted.positions_G_m.push_back(
        {0.01 * std::sin(0.3 * v) + 0.002, 0.02 * std::sin(0.4 * v) - 0.003, z});
  }
  chart.series = {truth, predicted};
  const PlotResult r = PlotLevelProfiles(chart);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.panels.size(), 2u);
  ASSERT_EQ(r.points.size(), 2u * 2u * 17u);
  for (const DrawnPoint& p : r.points) {
    EXPECT_TRUE(r.panels[p.panel].area_px.Contains(p.pixel_px));
    const Eigen::Vector3d& q = chart.series[p.series].positions_G_m[p.index];
    // Panel 0 is coronal (Y), panel 1 sagittal (X), both in mm against Z in mm.
    EXPECT_NEAR(p.value.x(), 1e3 * (p.panel == 0 ? q.y() : q.x()), 1e-9);
    EXPECT_NEAR(p.value.y(), 1e3 * q.z(), 1e-9);
  }
  // Orientation: cephalad up; the patient's left (+Y) and anterior (+X) on
  // the panel's left.
  auto point = [&](int panel, int series, int index) {
    for (const DrawnPoint& p : r.points) {
      if (p.panel == panel && p.series == series && p.index == index) return p;
    }
    return DrawnPoint{};
  };
  EXPECT_LT(point(0, 0, 0).pixel_px.y(), point(0, 0, 16).pixel_px.y());
  for (int panel : {0, 1}) {
    const DrawnPoint a = point(panel, 1, 3), b = point(panel, 1, 8);
    EXPECT_EQ(a.value.x() > b.value.x(), a.pixel_px.x() < b.pixel_px.x()) << "panel " << panel;
  }
  // Markers in series colour at their points.
  EXPECT_EQ(PixelAt(r.image, point(0, 0, 5).pixel_px), ToRgba8(truth.colour));
}

TEST(PlotCharts, SameDataSamePixels) {
  EXPECT_EQ(PlotGroupedBars(Ferguson()).image.pixels, PlotGroupedBars(Ferguson()).image.pixels);
}

TEST(PlotCharts, InvalidDataIsReported) {
  GroupedBarChart chart = Ferguson();
  chart.series[1].values.pop_back();
  PlotResult r = PlotGroupedBars(chart);
  EXPECT_EQ(r.status, PlotStatus::kInvalidInput);
  EXPECT_NE(r.message.find("simulated"), std::string::npos) << r.message;
  chart = Ferguson();
  chart.series[0].values[0] = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(PlotGroupedBars(chart).ok());
  EXPECT_FALSE(PlotGroupedBars(Ferguson(), PlotOptions{100, 600, 16.0, colours::kBackground}).ok());
  EXPECT_FALSE(PlotItemBars(ItemBarChart{}).ok());
  LevelProfileChart profile;
  EXPECT_FALSE(PlotLevelProfiles(profile).ok());
}

TEST(PlotCharts, NiceTicksEncloseTheRangeInRoundSteps) {
  const std::vector<double> t = NiceTicks(-12.0, 20.0, 8);  // 4 per interval: step 5
  ASSERT_GE(t.size(), 2u);
  EXPECT_DOUBLE_EQ(t.front(), -15.0);
  EXPECT_DOUBLE_EQ(t.back(), 20.0);
  EXPECT_DOUBLE_EQ(t[1] - t[0], 5.0);
  EXPECT_DOUBLE_EQ(NiceTicks(-12.0, 20.0, 6)[1] - NiceTicks(-12.0, 20.0, 6)[0],
                   10.0);  // 5.3 per interval
  const std::vector<double> small = NiceTicks(0.0, 0.013, 5);
  EXPECT_NEAR(small[1] - small[0], 0.005, 1e-15);
  EXPECT_GE(small.back(), 0.013);
}

}  // namespace
}  // namespace spine

namespace spine {
namespace {

// The log axis maps v to y1 - (log10 v - log10 min) / (log10 max - log10 min)
// x height: the value, the interval's ends and the bands sit there, an end
// beyond the axis is open (no cap) and clamped to the axis end.
TEST(PlotLogIntervals, ValuesAndEndsSitOnTheLogAxisOverTheBands) {
  LogIntervalChart chart;
  chart.title = "ALPHA";
  chart.items = {"LT", "RT", "LL"};
  chart.values = {0.4, 1.0, 3.0};
  chart.low = {0.2, 0.5, 0.0};
  chart.high = {0.8, 2.0, std::numeric_limits<double>::infinity()};
  const Rgba band{0.86, 0.92, 1.00, 1.0};
  chart.bands = {{0.1, 0.8, "FLEXIBLE", band}};
  const PlotResult r = PlotLogIntervals(chart);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.intervals.size(), 3u);
  ASSERT_EQ(r.panels.size(), 1u);
  const PixelRect& area = r.panels[0].area_px;
  const auto y_of = [&](double v) { return area.y1 - (std::log10(v) + 1.0) / 2.0 * area.height(); };
  for (const DrawnInterval& d : r.intervals) {
    EXPECT_NEAR(d.value_y_px, y_of(chart.values[d.item]), kMappingTolerance_px);
    EXPECT_NEAR(d.high_y_px, y_of(std::min(chart.high[d.item], 10.0)), kMappingTolerance_px);
    EXPECT_NEAR(d.low_y_px, y_of(std::max(chart.low[d.item], 0.1)), kMappingTolerance_px);
    EXPECT_EQ(PixelAt(r.image, {d.x_px, d.value_y_px}), ToRgba8(chart.colour)) << d.item;
    EXPECT_GT(d.x_px, area.x0 + d.item * area.width() / 3.0);
    EXPECT_LT(d.x_px, area.x0 + (d.item + 1) * area.width() / 3.0);
  }
  // alpha 1 sits at mid-height of a 0.1-10 axis; 0.4 below it, 3 above.
  EXPECT_NEAR(r.intervals[1].value_y_px, 0.5 * (area.y0 + area.y1), kMappingTolerance_px);
  EXPECT_GT(r.intervals[0].value_y_px, r.intervals[1].value_y_px);
  EXPECT_LT(r.intervals[2].value_y_px, r.intervals[1].value_y_px);
  // The unbounded ends are open; the bounded ones are not.
  EXPECT_FALSE(r.intervals[0].open_low || r.intervals[0].open_high);
  EXPECT_TRUE(r.intervals[2].open_low && r.intervals[2].open_high);
  EXPECT_NEAR(r.intervals[2].high_y_px, area.y0, kMappingTolerance_px);
  // The band fills its range (away from the intervals), not above it.
  const double x_free = area.x0 + 2.0;
  EXPECT_EQ(PixelAt(r.image, {x_free, y_of(0.3)}), ToRgba8(band));
  EXPECT_NE(PixelAt(r.image, {x_free, y_of(1.5)}), ToRgba8(band));
  // A closed end has a cap beside the line; an open end none.
  const DrawnInterval& lt = r.intervals[0];
  EXPECT_EQ(PixelAt(r.image, {lt.x_px + 5.0, lt.high_y_px}), ToRgba8(chart.colour));
  const DrawnInterval& ll = r.intervals[2];
  EXPECT_NE(PixelAt(r.image, {ll.x_px + 5.0, ll.high_y_px + 1.0}), ToRgba8(chart.colour));
  // Bad input is a status.
  LogIntervalChart bad = chart;
  bad.low[0] = 0.5;  // above its value
  EXPECT_FALSE(PlotLogIntervals(bad).ok());
  bad = chart;
  bad.values[1] = -1.0;
  EXPECT_FALSE(PlotLogIntervals(bad).ok());
}

}  // namespace
}  // namespace spine

namespace spine {
namespace {

// The personalisation's alpha chart: one interval per fitted segment, its
// ends the result's alpha_low / alpha_high, labelled with segment and class,
// over the paper's class thresholds.
TEST(AlphaIntervalChart, OneIntervalPerFittedSegmentWithItsClass) {
  PersonalisationResult result;
  for (int k = 0; k < kNumSegmentKinds; ++k) result.segments[k].kind = static_cast<SegmentKind>(k);
  SegmentFit& lt = result.segments[0];
  lt.fitted = true;
  lt.alpha = 0.5;
  lt.alpha_low = 0.3;
  lt.alpha_high = 0.7;
  lt.flexibility = Flexibility::kFlexible;
  SegmentFit& ll = result.segments[2];
  ll.fitted = true;
  ll.alpha = 2.0;
  ll.alpha_low = 0.0;
  ll.alpha_high = std::numeric_limits<double>::infinity();
  ll.flexibility = Flexibility::kUndetermined;
  ll.at_bound = true;
  const LogIntervalChart chart = AlphaIntervalChart(result);
  ASSERT_EQ(chart.items.size(), 2u);
  EXPECT_EQ(chart.items[0], "LT: flexible");
  EXPECT_EQ(chart.items[1], "LL: undetermined, at a bound");
  EXPECT_EQ(chart.low[0], 0.3);
  EXPECT_EQ(chart.high[0], 0.7);
  EXPECT_TRUE(std::isinf(chart.high[1]));
  ASSERT_EQ(chart.bands.size(), 3u);
  EXPECT_EQ(chart.bands[0].hi, kFlexibleBelow);
  EXPECT_EQ(chart.bands[2].lo, kRigidAbove);
  const PlotResult r = PlotLogIntervals(chart);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(r.intervals[1].open_high && r.intervals[1].open_low);
}

TEST(PlotLines, PointsSitOnTheLinearAxesAndNaNIsAGap) {
  LineChart chart;
  chart.title = "Marker RMS";
  chart.x_label = "Time (s)";
  chart.y_label = "RMS (mm)";
  chart.x = {0.0, 0.5, 1.0, 1.5, 2.0};
  chart.series = {{"", {1.0, 2.0, kNaN, 3.0, 2.5}, {}, {}, colours::kSeries[0]}};
  const PlotResult r = PlotLines(chart);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.points.size(), 4u);  // the NaN is no point
  const DrawnPanel& p = r.panels[0];
  EXPECT_EQ(p.x_min, 0.0);  // the axis spans the data exactly
  EXPECT_EQ(p.x_max, 2.0);
  EXPECT_LE(p.y_min, 0.0);  // errors read from zero
  for (const DrawnPoint& d : r.points) {
    const double x =
        p.area_px.x0 + (d.value.x() - p.x_min) / (p.x_max - p.x_min) * p.area_px.width();
    const double y =
        p.area_px.y1 - (d.value.y() - p.y_min) / (p.y_max - p.y_min) * p.area_px.height();
    EXPECT_NEAR(d.pixel_px.x(), x, kMappingTolerance_px);
    EXPECT_NEAR(d.pixel_px.y(), y, kMappingTolerance_px);
  }
  // The anti-aliased line covers most of the pixel under an inner point.
  const Rgba8 line = ToRgba8(colours::kSeries[0]);
  for (int k : {1, 2}) {
    const Rgba8 p = PixelAt(r.image, r.points[k].pixel_px);
    EXPECT_LT(std::abs(p.r - line.r) + std::abs(p.g - line.g) + std::abs(p.b - line.b),
              0.5 * ((255 - line.r) + (255 - line.g) + (255 - line.b)))
        << "point " << k;
  }
  // Halfway between the points around the gap the line is absent; halfway
  // between two joined points it is drawn.
  auto blue_ink = [&](const Eigen::Vector2d& p) {
    const Rgba8 c = PixelAt(r.image, p);
    return c.b - c.r;  // the series is blue: 0 on white and grey
  };
  EXPECT_LT(blue_ink(0.5 * (r.points[1].pixel_px + r.points[2].pixel_px)), 10);
  EXPECT_GT(blue_ink(0.5 * (r.points[2].pixel_px + r.points[3].pixel_px)), 80);

  LineChart bad = chart;
  bad.x = {0.0, 1.0, 1.0, 2.0, 3.0};
  EXPECT_FALSE(PlotLines(bad).ok());
  bad = chart;
  bad.series[0].band_low = {0.0};
  bad.series[0].band_high = {0.0};
  EXPECT_FALSE(PlotLines(bad).ok());
}

TEST(PlotLines, ABandShadesTheRangeOfEachPoint) {
  LineChart chart;
  chart.x = {0.0, 1.0, 2.0};
  chart.series = {{"mean", {2.0, 2.0, 2.0}, {1.0, 1.0, 1.0}, {3.0, 3.0, 3.0}, colours::kSeries[2]}};
  const PlotResult r = PlotLines(chart);
  ASSERT_TRUE(r.ok()) << r.message;
  const DrawnPanel& p = r.panels[0];
  auto y_of = [&](double v) {
    return p.area_px.y1 - (v - p.y_min) / (p.y_max - p.y_min) * p.area_px.height();
  };
  const double x = r.points[1].pixel_px.x() + 20.0;
  const Rgba8 inside = PixelAt(r.image, {x, y_of(2.6)});
  const Rgba8 outside = PixelAt(r.image, {x, y_of(0.5)});  // below the band
  EXPECT_NE(inside, outside);
  // A quarter of the series colour over white.
  EXPECT_NEAR(inside.g, 255 - 0.25 * (255 - ToRgba8(colours::kSeries[2]).g), 2.0);
}

TEST(ColumnLayout, SixteenPixelTextPrintsAtSevenPointsOneColumnWide) {
  PlotOptions screen;
  screen.width_px = 1280;
  screen.height_px = 560;
  const PlotOptions column = ColumnPlotOptions(screen);
  EXPECT_EQ(column.width_px, kColumnLayoutWidth_px);
  EXPECT_EQ(column.height_px, std::lround(kColumnMinAspect * kColumnLayoutWidth_px));
  EXPECT_EQ(column.font_size_px, screen.font_size_px);
  screen.height_px = 1280;  // a taller chart keeps its aspect
  EXPECT_EQ(ColumnPlotOptions(screen).height_px, kColumnLayoutWidth_px);
  // 16 px x (85 mm x 72 / 25.4 pt/mm) / 550 px.
  EXPECT_NEAR(ColumnTextSize_pt(16.0), 16.0 * 85.0 * 72.0 / 25.4 / 550.0, 1e-12);
  EXPECT_GE(ColumnTextSize_pt(16.0), 7.0);
}

// Whether any pixel of columns [x0, x1) differs from white.
bool InkInColumns(const RgbaImage& image, int x0, int x1) {
  for (int y = 0; y < image.height; ++y) {
    for (int x = x0; x < x1; ++x) {
      if (image.At(x, y) != Rgba8{255, 255, 255, 255}) return true;
    }
  }
  return false;
}

TEST(ColumnLayout, LongTitlesLegendsAndAxisLabelsWrapInsideTheFigure) {
  LineChart chart;
  chart.title = "Lateral bending of each apex vertebra from its standing orientation";
  chart.x_label = "Time in the trial (s)";
  chart.y_label = "Rotation about X (°), +: top toward the right";
  chart.x = {0.0, 1.0, 2.0, 3.0};
  for (int k = 0; k < 4; ++k) {
    chart.series.push_back({"series number " + std::to_string(k) + " of the chart",
                            {1.0 + k, 2.0, 1.5, 3.0},
                            {},
                            {},
                            colours::kSeries[k]});
  }
  const PlotOptions column = ColumnPlotOptions(PlotOptions());
  const PlotResult r = PlotLines(chart, column);
  ASSERT_TRUE(r.ok()) << r.message;
  // Nothing runs off either side (unwrapped, the title alone is ~700 px).
  EXPECT_GT(
      TextRect(chart.title, 0, 0, {1.25 * column.font_size_px, true}, TextAnchor::kTopLeft).width(),
      column.width_px);
  EXPECT_FALSE(InkInColumns(r.image, 0, 3));
  EXPECT_FALSE(InkInColumns(r.image, r.image.width - 3, r.image.width));
  // The axes sit below two title lines and two legend rows.
  const double line = MeasureText("Ag", {column.font_size_px, false}).height_px;
  EXPECT_GT(r.panels[0].area_px.y0, 2 * 1.25 * line + 2 * line);

  const std::string pdf = EncodeColumnPdf(*r.figure);
  ASSERT_EQ(pdf.substr(0, 5), "%PDF-");
  // One page, 85 mm = 240.9 pt wide, rounded up to whole points.
  EXPECT_NE(pdf.find("/MediaBox [ 0 0 241 "), std::string::npos) << pdf.substr(0, 600);
}

TEST(ColumnLayout, XTickLabelsNeverTouch) {
  // Wide labels on a narrow axis: every other label (or fewer) is drawn,
  // zero keeps its own.
  LineChart chart;
  chart.x = {-40000.0, 80000.0};
  chart.series = {{"", {1.0, 2.0}, {}, {}, colours::kSeries[0]}};
  PlotOptions narrow;
  narrow.width_px = 300;
  narrow.height_px = 240;
  const PlotResult r = PlotLines(chart, narrow);
  ASSERT_TRUE(r.ok()) << r.message;
  const DrawnPanel& p = r.panels[0];
  const std::vector<PixelRect>& labels = p.x_label_rects_px;
  ASSERT_GE(labels.size(), 2u);
  EXPECT_LT(labels.size(), p.x_ticks.size()) << "some ticks left unlabelled";
  for (size_t i = 1; i < labels.size(); ++i) EXPECT_LT(labels[i - 1].x1, labels[i].x0) << i;
  bool zero_labelled = false;
  for (const PixelRect& rect : labels) {
    const double x_zero = p.area_px.x0 + (0.0 - p.x_min) / (p.x_max - p.x_min) * p.area_px.width();
    zero_labelled |= std::abs(0.5 * (rect.x0 + rect.x1) - x_zero) < 1.0;
  }
  EXPECT_TRUE(zero_labelled);
  // With room, every tick keeps its label.
  PlotOptions wide;
  wide.width_px = 1600;
  const PlotResult all = PlotLines(chart, wide);
  EXPECT_EQ(all.panels[0].x_label_rects_px.size(), all.panels[0].x_ticks.size());
}

TEST(PlotForest, EachEstimateSitsOnTheLinearAxisInItsRowAndThePooledOneBelow) {
  ForestChart chart;
  chart.title = "Preload stiffening s per patient";
  chart.x_label = "s";
  chart.items = {"phantom-1", "phantom-2", "phantom-3"};
  chart.values = {0.5, kNaN, 1.2};
  chart.low = {0.1, kNaN, 0.9};
  chart.high = {0.9, kNaN, 1.5};
  chart.pooled_label = "cohort";
  chart.pooled = 0.8;
  chart.pooled_low = 0.6;
  chart.pooled_high = 1.0;
  chart.reference = 0.0;
  const PlotResult r = PlotForest(chart);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.points.size(), 3u);  // the NaN item has no mark
  const DrawnPanel& p = r.panels[0];
  EXPECT_LE(p.x_min, 0.0);  // the reference is on the axis
  EXPECT_GE(p.x_max, 1.5);
  const double row_h = p.area_px.height() / 4.0;
  for (const DrawnPoint& d : r.points) {
    const double x =
        p.area_px.x0 + (d.value.x() - p.x_min) / (p.x_max - p.x_min) * p.area_px.width();
    EXPECT_NEAR(d.pixel_px.x(), x, kMappingTolerance_px);
    EXPECT_NEAR(d.pixel_px.y(), p.area_px.y0 + (d.value.y() + 0.5) * row_h, kMappingTolerance_px);
  }
  EXPECT_EQ(r.points[2].index, 3);  // the pooled row, last
  // The estimate's square is in the series colour.
  const Rgba8 mark = ToRgba8(colours::kSeries[0]);
  const Rgba8 at = PixelAt(r.image, r.points[0].pixel_px);
  EXPECT_LT(std::abs(at.r - mark.r) + std::abs(at.g - mark.g) + std::abs(at.b - mark.b), 30);
  chart.low[0] = 0.6;  // above its value
  EXPECT_FALSE(PlotForest(chart).ok());
}

// One patient's interval far wider than the others' (a patient whose films
// barely inform the effect) does not set the axis: it is cut at the frame
// with an arrowhead, and the other estimates keep their spread.
TEST(PlotForest, AnIntervalFarBeyondTheEstimatesIsCutAtTheFrame) {
  ForestChart chart;
  chart.title = "Sagittal stiffness per patient";
  chart.items = {"a", "b", "c"};
  chart.values = {1.0, 2.0, 1.5};
  chart.low = {0.8, -14.0, 1.2};
  chart.high = {1.2, 19.0, 1.8};
  chart.pooled_label = "cohort";
  chart.pooled = 1.4;
  chart.pooled_low = 1.2;
  chart.pooled_high = 1.6;
  chart.reference = 0.0;
  const PlotResult r = PlotForest(chart);
  ASSERT_TRUE(r.ok()) << r.message;
  const DrawnPanel& p = r.panels[0];
  // The estimates, the pooled interval and the reference span 0..2: the
  // axis reaches at most half that beyond, rounded out to its ticks.
  EXPECT_LE(p.x_min, 0.0);
  EXPECT_GE(p.x_max, 2.0);
  EXPECT_GT(p.x_min, -2.0);
  EXPECT_LT(p.x_max, 4.0);
  // Patient b's line runs to both sides of the frame, in its colour.
  const Rgba8 line = ToRgba8(colours::kSeries[0]);
  const double y = r.points[1].pixel_px.y();
  for (const double x : {p.area_px.x0 + 3.0, p.area_px.x1 - 3.0}) {
    const Rgba8 at = PixelAt(r.image, Eigen::Vector2d(x, y));
    EXPECT_LT(std::abs(at.r - line.r) + std::abs(at.g - line.g) + std::abs(at.b - line.b), 30) << x;
  }
}

TEST(CranialToCaudal, OrdersMarkersByTheVertebraTheirNameStartsWith) {
  const std::vector<std::string> names = {"L3_L", "T10_mid", "SCAP_L", "T1_R", "T4", "L1"};
  std::vector<std::string> ordered;
  for (size_t i : CranialToCaudal(names)) ordered.push_back(names[i]);
  EXPECT_EQ(ordered, (std::vector<std::string>{"T1_R", "T4", "T10_mid", "L1", "L3_L", "SCAP_L"}));
}

// The frame numbers a picker fed frames 1..count (every `skip`-th left out,
// as an unsolved frame is) returns.
std::vector<int> PickedFrames(int n, int count, int skip = 0) {
  FilmstripPicker picker(n);
  for (int f = 1; f <= count; ++f) {
    if (skip > 0 && f % skip == 0) continue;
    TrialFrame frame;
    frame.frame_number = f;
    frame.time_s = 0.01 * f;
    picker.Add(frame);
  }
  std::vector<int> out;
  for (const TrialFrame& f : picker.Picked()) out.push_back(f.frame_number);
  return out;
}

TEST(FilmstripPicker, SpreadsTheStripOverATrialOfUnknownLength) {
  EXPECT_EQ(PickedFrames(6, 0), std::vector<int>{});
  EXPECT_EQ(PickedFrames(6, 4), (std::vector<int>{1, 2, 3, 4}));
  EXPECT_EQ(PickedFrames(6, 6), (std::vector<int>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(PickedFrames(1, 50), std::vector<int>{1});
  // Long trials, unsolved frames among them: first and last frame added,
  // increasing, and no gap more than twice the even spacing (the kept
  // frames sit on a grid of the current stride).
  for (int count : {7, 11, 12, 13, 401, 1000, 20000, 65537}) {
    for (int skip : {0, 7}) {
      const std::vector<int> picked = PickedFrames(6, count, skip);
      ASSERT_EQ(picked.size(), 6u) << count;
      EXPECT_EQ(picked.front(), 1) << count;
      EXPECT_EQ(picked.back(), skip > 0 && count % skip == 0 ? count - 1 : count) << count;
      const double even = (picked.back() - picked.front()) / 5.0;
      for (size_t i = 1; i < picked.size(); ++i) {
        EXPECT_GT(picked[i], picked[i - 1]) << count;
        EXPECT_LE(picked[i] - picked[i - 1], 2.0 * even + 1.0) << count << " at " << i;
      }
    }
  }
}

TEST(EvenlySpaced, FirstAndLastAndRoundedBetween) {
  EXPECT_EQ(EvenlySpaced(11, 3), (std::vector<long>{0, 5, 10}));
  EXPECT_EQ(EvenlySpaced(2, 5), (std::vector<long>{0, 1}));
  EXPECT_EQ(EvenlySpaced(9, 1), std::vector<long>{0});
  EXPECT_TRUE(EvenlySpaced(0, 3).empty());
}

TEST(RenderIkAnglePlot, WritesTheAnglesAndEachApexAgainstTime) {
  TrialAngleSeries series;
  for (int k = 0; k < 50; ++k) {
    series.time_s.push_back(0.1 * k);
    series.amplitude_rad.push_back(0.3 * std::sin(0.2 * k));
  }
  series.curves = {SegmentKind::kRightThoracic, SegmentKind::kLeftLumbar};
  series.apex = {8, 13};
  for (int c = 0; c < 2; ++c) {
    series.ferguson_rad.push_back(series.amplitude_rad);
    series.apex_coronal_rad.push_back(series.amplitude_rad);
    series.apex_axial_rad.push_back(series.amplitude_rad);
  }
  std::vector<std::string> names;
  for (const NamedFile& f : RenderIkAnglePlot(series)) {
    names.push_back(f.file_name);
    EXPECT_GT(f.bytes.size(), 1000u) << f.file_name;
  }
  EXPECT_EQ(names,
            (std::vector<std::string>{"angles.png", "angles.svg", "angles.pdf",
                                      "apex_lateral_bending.png", "apex_lateral_bending.svg",
                                      "apex_lateral_bending.pdf", "apex_axial_rotation.png",
                                      "apex_axial_rotation.svg", "apex_axial_rotation.pdf"}));
  series.apex_axial_rad.pop_back();
  EXPECT_THROW(RenderIkAnglePlot(series), std::invalid_argument);
}

}  // namespace
}  // namespace spine
