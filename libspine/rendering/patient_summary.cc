#include "rendering/patient_summary.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "core/units.h"
#include "personalisation/flexibility.h"
#include "rendering/plot.h"
#include "rendering/snapshots.h"

namespace spine {
namespace {

constexpr double kMargin_pt = 20.0;
constexpr double kGap_pt = 12.0;
constexpr double kTitleSize_pt = 17.0;
constexpr double kHeadingSize_pt = 10.5;
constexpr double kBodySize_pt = 8.5;
constexpr double kLineSpacing = 1.3;  ///< of the text size
/// Charts are drawn at their usual pixel size and scaled onto the page.
constexpr int kChartWidth_px = 960;
constexpr int kChartHeight_px = 640;

const char* const kSideNames[2] = {"left", "right"};

std::string Format(const char* format, double v) {
  char b[64];
  std::snprintf(b, sizeof b, format, v);
  return b;
}

// Words of `text` broken into lines no wider than `width_pt`.
std::vector<std::string> Wrap(const std::string& text, const Font& font, double width_pt) {
  std::vector<std::string> lines;
  std::string line, word;
  auto flush_word = [&] {
    if (word.empty()) return;
    const std::string candidate = line.empty() ? word : line + " " + word;
    if (!line.empty() && MeasureText(candidate, font).width_px > width_pt) {
      lines.push_back(line);
      line = word;
    } else {
      line = candidate;
    }
    word.clear();
  };
  for (char c : text) {
    if (c == ' ') {
      flush_word();
    } else {
      word += c;
    }
  }
  flush_word();
  if (!line.empty()) lines.push_back(line);
  return lines;
}

// A heading and its paragraphs (each wrapped) from y down; returns the y below.
double DrawBlock(const std::string& heading, const std::vector<std::string>& paragraphs, double x,
                 double y, double width_pt, Figure* page) {
  const Font head{kHeadingSize_pt, true}, body{kBodySize_pt, false};
  page->DrawText(heading, x, y, head, colours::kText);
  y += kLineSpacing * kHeadingSize_pt + 2.0;
  for (const std::string& p : paragraphs) {
    for (const std::string& line : Wrap(p, body, width_pt)) {
      page->DrawText(line, x, y, body, colours::kText);
      y += kLineSpacing * kBodySize_pt;
    }
    y += 0.4 * kBodySize_pt;
  }
  return y + 0.6 * kGap_pt;
}

// A chart drawn at its pixel size, scaled to `width_pt` at (x, y); returns
// the y below it.
double PlaceChart(const PlotResult& chart, const char* what, double x, double y, double width_pt,
                  Figure* page) {
  if (!chart.ok()) throw std::runtime_error(std::string("summary ") + what + ": " + chart.message);
  const double scale = width_pt / chart.figure->width_px();
  page->DrawFigure(*chart.figure, x, y, scale);
  return y + scale * chart.figure->height_px() + kGap_pt;
}

double DegOrNaN(const std::optional<double>& rad) {
  return rad ? units::RadToDeg(*rad) : std::nan("");
}

std::string DegCell(double deg) { return std::isnan(deg) ? "–" : Format("%.1f", deg); }

// The Ferguson angles as a table: segment and side, measured, initial,
// personalised (degrees); returns the y below it.
double DrawFergusonTable(const PersonalisationResult& r, double x, double y, double width_pt,
                         Figure* page) {
  const Font head{kHeadingSize_pt, true}, body{kBodySize_pt, false}, bold{kBodySize_pt, true};
  page->DrawText("Ferguson angles on the bending films (°)", x, y, head, colours::kText);
  y += kLineSpacing * kHeadingSize_pt + 2.0;
  // Right edges of the three number columns.
  const double right[3] = {x + 0.55 * width_pt, x + 0.74 * width_pt, x + width_pt};
  page->DrawText("segment, side", x, y, bold, colours::kText);
  const char* headers[3] = {"measured", "initial", "personalised"};
  for (int c = 0; c < 3; ++c)
    page->DrawText(headers[c], right[c], y, bold, colours::kText, TextAnchor::kTopRight);
  y += kLineSpacing * kBodySize_pt;
  page->FillRect({x, y - 2.0, x + width_pt, y - 1.5}, colours::kText);
  for (const auto& side : r.sides) {
    if (!side) continue;
    for (int k = 0; k < kNumSegmentKinds; ++k) {
      if (!side->ferguson_before_rad[k]) continue;
      const std::string name = SegmentAbbreviation(static_cast<SegmentKind>(k)) + ", " +
                               (side->side == Side::kLeft ? "left" : "right");
      const double v[3] = {DegOrNaN(side->measured_ferguson_rad[k]),
                           DegOrNaN(side->ferguson_before_rad[k]),
                           DegOrNaN(side->ferguson_after_rad[k])};
      page->DrawText(name, x, y, body, colours::kText);
      for (int c = 0; c < 3; ++c)
        page->DrawText(DegCell(v[c]), right[c], y, body, colours::kText, TextAnchor::kTopRight);
      y += kLineSpacing * kBodySize_pt;
    }
  }
  page->DrawText("Cost " + Format("%.0f", units::Rad2ToDeg2(r.total_cost_before_rad2)) + " → " +
                     Format("%.0f", units::Rad2ToDeg2(r.total_cost_after_rad2)) +
                     " deg² (sum of squared Ferguson differences)",
                 x, y + 2.0, body, colours::kText);
  return y + kLineSpacing * kBodySize_pt + kGap_pt;
}

}  // namespace

std::vector<std::string> SummaryCaveats(const PatientSummary& s) {
  std::vector<std::string> out;
  if (s.personalisation) {
    for (const SegmentFit& f : s.personalisation->segments) {
      if (!f.fitted) continue;
      const std::string seg = SegmentAbbreviation(f.kind);
      if (f.flexibility == Flexibility::kUndetermined) {
        out.push_back(seg +
                      ": the films do not decide whether the segment is flexible, "
                      "nominal or rigid (its 2 SD interval of α straddles a class "
                      "boundary).");
      }
      if (f.at_bound) {
        out.push_back(seg + ": α = " + Format("%.3g", f.alpha) +
                      " sits at a bound of the fit (0.1–10): the data push it further, so "
                      "the value is a limit, not an estimate.");
      }
    }
  } else {
    out.push_back("Stiffness: the personalisation was not run (no bending film).");
  }
  if (s.ik_frames > 0 && s.ik_frames_solved < s.ik_frames) {
    out.push_back("IK: " + std::to_string(s.ik_frames - s.ik_frames_solved) + " of " +
                  std::to_string(s.ik_frames) + " frames were not solved; they are gaps.");
  }
  if (s.ik_frames == 0) out.push_back("IK: no motion trial was tracked.");
  for (int k = 0; k < 2; ++k) {
    if (s.ik_frames > 0 && s.ik_error_m[k].empty()) {
      out.push_back(std::string("IK error: not scored against the ") + kSideNames[k] +
                    " film (no reconstruction).");
    }
  }
  if (!s.avatar_marker_after_m) out.push_back("Avatar: not built (no back-surface scan).");
  if (s.named_effects.empty()) out.push_back("Missing effects: the discovery was not run.");
  if (s.unexplained_residual) {
    out.push_back(
        "A gap between model and films remains beyond the measurement noise that no "
        "effect of the library explains.");
  }
  return out;
}

Figure DrawPatientSummary(const PatientSummary& s) {
  Figure page(kSummaryWidth_pt, kSummaryHeight_pt, colours::kBackground);
  const double W = kSummaryWidth_pt;
  page.DrawText("Patient summary: " + s.patient_id, kMargin_pt, kMargin_pt - 4.0,
                {kTitleSize_pt, true}, colours::kText);
  page.DrawText(s.software, W - kMargin_pt, kMargin_pt, {kBodySize_pt, false}, colours::kText,
                TextAnchor::kTopRight);
  const double top = kMargin_pt + 1.6 * kTitleSize_pt;
  page.FillRect({kMargin_pt, top - 6.0, W - kMargin_pt, top - 5.5}, colours::kText);

  // Column 1: the bending snapshots, then the Ferguson table.
  const double col1 = kMargin_pt, col1_w = 290.0;
  double y1 = top;
  const double snap_w = 0.5 * (col1_w - kGap_pt);
  double snap_h = 0.0;
  for (int k = 0; k < 2; ++k) {
    const double x = col1 + k * (snap_w + kGap_pt);
    const Font caption{kBodySize_pt, false};
    if (s.bend_coronal[k].width > 0) {
      const double scale = snap_w / s.bend_coronal[k].width;
      page.DrawImage(s.bend_coronal[k], x, y1, scale);
      snap_h = std::max(snap_h, scale * s.bend_coronal[k].height);
    } else {
      page.DrawText(std::string("no ") + kSideNames[k] + " bending film", x + 0.5 * snap_w,
                    y1 + 40.0, caption, colours::kText, TextAnchor::kTopCentre);
      snap_h = std::max(snap_h, 80.0);
    }
  }
  for (int k = 0; k < 2; ++k) {
    const double x = col1 + k * (snap_w + kGap_pt);
    double yc = y1 + snap_h + 2.0;
    for (const std::string& line : Wrap(s.bend_caption[k], {kBodySize_pt, false}, snap_w)) {
      page.DrawText(line, x + 0.5 * snap_w, yc, {kBodySize_pt, false}, colours::kText,
                    TextAnchor::kTopCentre);
      yc += kLineSpacing * kBodySize_pt;
    }
  }
  y1 += snap_h + 2.0 + 2.0 * kLineSpacing * kBodySize_pt + kGap_pt;
  if (s.personalisation) DrawFergusonTable(*s.personalisation, col1, y1, col1_w, &page);

  // Column 2: alpha and the IK error profile.
  const double col2 = col1 + col1_w + kGap_pt + 4.0, col2_w = 290.0;
  double y2 = top;
  PlotOptions chart;
  chart.width_px = kChartWidth_px;
  chart.height_px = kChartHeight_px;
  chart.font_size_px = 22.0;
  if (s.personalisation) {
    y2 = PlaceChart(PlotLogIntervals(AlphaIntervalChart(*s.personalisation), chart),
                    "stiffness chart", col2, y2, col2_w, &page);
  }
  if (!s.ik_error_m[0].empty() || !s.ik_error_m[1].empty()) {
    GroupedBarChart profile;
    profile.title = "IK error per vertebra against the films" +
                    (s.ik_trial.empty() ? std::string() : " (" + s.ik_trial + ")");
    profile.y_label = "Mean 3D error (mm)";
    for (Level v = 0; v < kNumVertebrae; ++v) profile.categories.push_back(LevelName(v));
    for (int k = 0; k < 2; ++k) {
      if (s.ik_error_m[k].empty()) continue;
      BarSeries series{std::string(kSideNames[k]) + " bend", {}, colours::kSeries[k]};
      for (Level v = 0; v < kNumVertebrae; ++v) {
        const double e =
            v < static_cast<int>(s.ik_error_m[k].size()) ? s.ik_error_m[k][v] : std::nan("");
        series.values.push_back(std::isnan(e) ? e : units::MToMm(e));
      }
      profile.series.push_back(series);
    }
    y2 = PlaceChart(PlotGroupedBars(profile, chart), "IK error profile", col2, y2, col2_w, &page);
  }

  // Column 3: numbers and what is not known.
  const double col3 = col2 + col2_w + kGap_pt + 4.0, col3_w = W - kMargin_pt - col3;
  double y3 = top;
  if (s.avatar_marker_after_m) {
    y3 = DrawBlock(
        "Avatar (back-surface scan)",
        {"Radio-opaque marker error " +
         Format("%.1f", units::MToMm(s.avatar_marker_before_m.value_or(0.0))) +
         " mm after rigid registration, " + Format("%.1f", units::MToMm(*s.avatar_marker_after_m)) +
         " mm after the pose correction (mean distance to the X-ray markers)."},
        col3, y3, col3_w, &page);
  }
  if (s.ik_frames > 0) {
    y3 = DrawBlock("Motion (marker IK)",
                   {std::to_string(s.ik_frames_solved) + " of " + std::to_string(s.ik_frames) +
                    " frames solved" + (s.ik_trial.empty() ? "." : " in " + s.ik_trial + ".")},
                   col3, y3, col3_w, &page);
  }
  if (!s.named_effects.empty()) {
    y3 = DrawBlock("Missing effect",
                   {s.named_effects == "none"
                        ? "None named: adding an effect of the library does not shrink the "
                          "held-out gap beyond its calibrated penalty."
                        : "Named: " + s.named_effects + "."},
                   col3, y3, col3_w, &page);
  }
  if (s.personalisation) {
    std::vector<std::string> alphas;
    for (const SegmentFit& f : s.personalisation->segments) {
      if (!f.fitted) continue;
      alphas.push_back(
          SegmentAbbreviation(f.kind) + ": α = " + Format("%.2g", f.alpha) +
          // An interval past the fitting bounds says nothing beyond them.
          (f.alpha_low >= kAlphaAxisMin && f.alpha_high <= kAlphaAxisMax
               ? " (" + Format("%.2g", f.alpha_low) + "–" + Format("%.2g", f.alpha_high) + ")"
               : " (interval beyond 0.1–10)") +
          ", " + FlexibilityName(f.flexibility));
    }
    y3 = DrawBlock("Stiffness factors, 2 SD interval", alphas, col3, y3, col3_w, &page);
  }
  const std::vector<std::string> caveats = SummaryCaveats(s);
  DrawBlock("What is not known",
            caveats.empty() ? std::vector<std::string>{"Nothing flagged."} : caveats, col3, y3,
            col3_w, &page);
  return page;
}

}  // namespace spine
