#include "io/sensitivity_report.h"

#include <nlohmann/json.hpp>

#include "core/units.h"

namespace spine {
namespace {
using nlohmann::json;
json SpreadJson(const std::optional<Spread>& s, double scale) {
  if (!s) return nullptr;
  return {{"mean", s->mean * scale},
          {"sd", s->sd * scale},
          {"max_deviation", s->max_deviation * scale},
          {"runs", s->count}};
}
}  // namespace

std::string SensitivityResultToJson(const SensitivityResult& r, const SensitivityOptions& options) {
  const double deg = units::RadToDeg(1.0);
  json doc;
  doc["format"] = "libspine-sensitivity";
  doc["runs"] = r.runs;
  doc["failed_runs"] = r.failed_runs;
  doc["joint_offset_sd_mm"] = units::MToMm(options.joint_offset_sd_m);
  doc["seed"] = options.seed;
  doc["pooled_ferguson_sd_before_deg"] = r.pooled_sd_before_rad * deg;
  doc["pooled_ferguson_sd_after_deg"] = r.pooled_sd_after_rad * deg;
  doc["paper"] = {
      {"pooled_ferguson_sd_before_deg", 0.13},
      {"pooled_ferguson_sd_after_deg", 0.33},
      {"max_ferguson_deviation_deg", 1.1},
      {"alpha_sd", {{"left_thoracic", 0.02}, {"right_thoracic", 0.03}, {"left_lumbar", 0.01}}},
      {"max_alpha_deviation", 0.05}};
  json sides = json::object();
  for (int s = 0; s < 2; ++s) {
    json segs = json::object();
    for (int k = 0; k < kNumSegmentKinds; ++k) {
      if (!r.ferguson_before_rad[s][k]) continue;
      segs[SegmentName(static_cast<SegmentKind>(k))] = {
          {"ferguson_before_deg", SpreadJson(r.ferguson_before_rad[s][k], deg)},
          {"ferguson_after_deg", SpreadJson(r.ferguson_after_rad[s][k], deg)}};
    }
    sides[s == 0 ? "left" : "right"] = segs;
  }
  doc["sides"] = sides;
  json alpha = json::object();
  for (int k = 0; k < kNumSegmentKinds; ++k) {
    if (r.alpha[k]) alpha[SegmentName(static_cast<SegmentKind>(k))] = SpreadJson(r.alpha[k], 1.0);
  }
  doc["alpha"] = alpha;
  return doc.dump(2) + "\n";
}

}  // namespace spine
