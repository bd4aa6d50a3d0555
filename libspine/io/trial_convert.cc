#include "io/trial_convert.h"

#include <cctype>
#include <filesystem>
#include <stdexcept>
#include <utility>

#include "core/atomic_file.h"
#include "core/error.h"

namespace spine {
namespace {

constexpr const char* kAxesFlag = "--axes";
constexpr const char kAxisNames[3] = {'x', 'y', 'z'};

}  // namespace

AxisMap ParseAxisMap(const std::string& text) {
  std::string s;
  for (const char c : text) {
    if (c != ' ') s += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  AxisMap axes;
  std::array<bool, 3> used = {false, false, false};
  std::size_t pos = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t comma = s.find(',', pos);
    if ((i < 2) != (comma != std::string::npos)) {
      throw InputError(kAxesFlag, "",
                       "'" + text + "': expected three axes separated by commas, e.g. x,-z,y");
    }
    std::string item = s.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    pos = comma + 1;
    int sign = 1;
    if (!item.empty() && (item[0] == '-' || item[0] == '+')) {
      sign = item[0] == '-' ? -1 : 1;
      item.erase(0, 1);
    }
    if (item.size() != 1 || item[0] < 'x' || item[0] > 'z') {
      throw InputError(kAxesFlag, "",
                       "'" + text + "': axis " + std::to_string(i + 1) + " is '" + item +
                           "', expected x, y or z with an optional sign");
    }
    const int a = item[0] - 'x';
    if (used[a]) {
      throw InputError(kAxesFlag, "",
                       "'" + text + "': input axis " + item +
                           " is used twice (each of x, y, z "
                           "must appear once)");
    }
    used[a] = true;
    axes.axis[i] = a;
    axes.sign[i] = sign;
  }
  return axes;
}

std::string AxisMapText(const AxisMap& axes) {
  std::string s;
  for (int i = 0; i < 3; ++i) {
    if (i) s += ',';
    if (axes.sign[i] < 0) s += '-';
    s += kAxisNames[axes.axis[i]];
  }
  return s;
}

MarkerTrial Reoriented(MarkerTrial trial, const AxisMap& axes) {
  const AxisMap identity;
  if (axes.axis == identity.axis && axes.sign == identity.sign) return trial;
  for (auto& frame : trial.p_m) {
    for (Eigen::Vector3d& p : frame) {
      const Eigen::Vector3d in = p;
      for (int i = 0; i < 3; ++i) p[i] = axes.sign[i] * in[axes.axis[i]];
    }
  }
  return trial;
}

TrialConvertResult ConvertMarkerTrial(const std::string& in, const std::string& out,
                                      const TrialConvertOptions& options,
                                      const OutputPolicy& policy) {
  TrialConvertResult result;
  result.input_format = MarkerTrialFormatOf(in);
  result.output_format = MarkerTrialFormatOf(out);
  const std::string target = CheckOutputFile(out, policy.WithInputs({in}));
  MarkerTrial trial;
  if (result.input_format == MarkerTrialFormat::kC3d) {
    C3dFile file = ReadC3dFile(in);
    result.warnings = std::move(file.info.warnings);
    trial = std::move(file.trial);
  } else {
    trial = ReadMarkerTrial(in);
  }
  trial = Reoriented(std::move(trial), options.axes);
  const TrcUnits units =
      options.units ? *options.units
                    : (trial.file_units == "m" ? TrcUnits::kMetres : TrcUnits::kMillimetres);
  result.output_units = units == TrcUnits::kMetres ? "m" : "mm";
  result.num_frames = trial.num_frames();
  result.num_markers = trial.num_markers();
  std::string bytes;
  try {
    if (result.output_format == MarkerTrialFormat::kC3d) {
      C3dWriteOptions c3d = options.c3d;
      c3d.units = result.output_units;
      bytes = C3dBytes(trial, c3d);
    } else {
      bytes = TrcText(trial, units, std::filesystem::path(out).filename().string());
    }
  } catch (const std::invalid_argument& e) {
    throw InputError(in, "",
                     std::string("cannot be written as ") +
                         MarkerTrialFormatName(result.output_format) + ": " + e.what());
  }
  WriteFileAtomically(target, bytes);
  return result;
}

}  // namespace spine
