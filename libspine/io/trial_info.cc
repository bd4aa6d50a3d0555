#include "io/trial_info.h"

#include <cstdio>
#include <filesystem>
#include <sstream>

#include <nlohmann/json.hpp>

#include "io/internal/result_envelope.h"

#include "core/version.h"
#include "io/trc.h"

namespace spine {
namespace {

using nlohmann::json;

std::string Number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}

std::string Plural(int n, const std::string& word) {
  return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
}

}  // namespace

std::vector<MarkerGaps> CountMarkerGaps(const MarkerTrial& trial) {
  std::vector<MarkerGaps> out(trial.num_markers());
  for (int k = 0; k < trial.num_markers(); ++k) {
    MarkerGaps& g = out[k];
    g.marker = trial.marker_names[k];
    int run = 0;
    for (int f = 0; f < trial.num_frames(); ++f) {
      if (trial.p_m[f][k].allFinite()) {
        run = 0;
        continue;
      }
      ++g.missing_frames;
      if (run++ == 0) ++g.gaps;
      g.longest_gap_frames = std::max(g.longest_gap_frames, run);
    }
  }
  return out;
}

TrialInfo ReadTrialInfo(const std::string& path) {
  TrialInfo info;
  info.path = path;
  info.format = MarkerTrialFormatOf(path);
  MarkerTrial trial;
  if (info.format == MarkerTrialFormat::kC3d) {
    C3dFile file = ReadC3dFile(path);
    info.warnings = file.info.warnings;
    info.c3d = std::move(file.info);
    trial = std::move(file.trial);
  } else {
    trial = ReadTrc(path);
  }
  info.marker_names = trial.marker_names;
  info.num_frames = trial.num_frames();
  if (!trial.frame_numbers.empty()) {
    info.first_frame = trial.frame_numbers.front();
    info.last_frame = trial.frame_numbers.back();
  }
  info.rate_Hz = trial.data_rate_Hz;
  info.units = trial.file_units;
  info.gaps = CountMarkerGaps(trial);
  return info;
}

std::string TrialInfoText(const TrialInfo& info) {
  std::ostringstream out;
  out << "file: " << std::filesystem::path(info.path).filename().string() << "\n";
  out << "format: " << MarkerTrialFormatName(info.format);
  if (info.c3d) {
    const C3dInfo& c = *info.c3d;
    out << ", " << C3dProcessorName(c.processor) << ", " << (c.float_data ? "float" : "integer")
        << " data (POINT:SCALE " << Number(c.point_scale) << ")";
  }
  out << "\n";
  out << "markers: " << info.marker_names.size() << "\n";
  out << "frames: " << info.num_frames << " (" << info.first_frame << " to " << info.last_frame
      << ")\n";
  out << "rate: " << Number(info.rate_Hz) << " Hz (" << Number(info.num_frames / info.rate_Hz)
      << " s)\n";
  out << "units: " << info.units << "\n";
  if (info.c3d) {
    const C3dInfo& c = *info.c3d;
    out << "analog: " << Plural(c.analog_channels, "channel") << ", "
        << Plural(c.analog_samples_per_frame, "sample") << " per frame";
    if (c.analog_rate_Hz > 0.0) out << " (" << Number(c.analog_rate_Hz) << " Hz)";
    out << ", not read\n";
  }
  int with_gaps = 0;
  for (const MarkerGaps& g : info.gaps) with_gaps += g.missing_frames > 0;
  out << "gaps: " << with_gaps << " of " << Plural(static_cast<int>(info.gaps.size()), "marker")
      << " missing in some frames\n";
  for (const MarkerGaps& g : info.gaps) {
    if (g.missing_frames == 0) continue;
    out << "  " << g.marker << ": " << Plural(g.missing_frames, "frame") << " missing in "
        << Plural(g.gaps, "gap") << " (longest " << g.longest_gap_frames << ")\n";
  }
  out << "warnings: " << (info.warnings.empty() ? "none" : std::to_string(info.warnings.size()))
      << "\n";
  for (const std::string& w : info.warnings) out << "  " << w << "\n";
  return out.str();
}

std::string TrialInfoJson(const TrialInfo& info) {
  json doc = ResultEnvelope("libspine-trial-info", 1, Version());
  doc["file"] = info.path;
  doc["format"] = MarkerTrialFormatName(info.format);
  doc["markers"] = info.marker_names.size();
  doc["marker_names"] = info.marker_names;
  doc["frames"] = info.num_frames;
  doc["first_frame"] = info.first_frame;
  doc["last_frame"] = info.last_frame;
  doc["rate_Hz"] = info.rate_Hz;
  doc["units"] = info.units;
  if (info.c3d) {
    const C3dInfo& c = *info.c3d;
    doc["c3d"] = {{"processor", C3dProcessorName(c.processor)},
                  {"data", c.float_data ? "float" : "integer"},
                  {"point_scale", c.point_scale},
                  {"analog_channels", c.analog_channels},
                  {"analog_samples_per_frame", c.analog_samples_per_frame},
                  {"analog_rate_Hz", c.analog_rate_Hz},
                  {"max_interpolation_gap", c.max_interpolation_gap},
                  {"parameter_block", c.parameter_block},
                  {"parameter_blocks", c.parameter_blocks},
                  {"data_start_block", c.data_start_block}};
  }
  json gaps = json::array();
  for (const MarkerGaps& g : info.gaps) {
    gaps.push_back({{"marker", g.marker},
                    {"missing_frames", g.missing_frames},
                    {"gaps", g.gaps},
                    {"longest_gap_frames", g.longest_gap_frames}});
  }
  doc["gaps"] = gaps;
  doc["warnings"] = info.warnings;
  return doc.dump(2) + "\n";
}

}  // namespace spine
