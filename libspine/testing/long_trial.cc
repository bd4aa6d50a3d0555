#include "testing/long_trial.h"

#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace spine::testing {
namespace {

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, '\t');) cells.push_back(cell);
  return cells;
}

std::string Join(const std::vector<std::string>& cells) {
  std::string line;
  for (std::size_t i = 0; i < cells.size(); ++i) line += (i ? "\t" : "") + cells[i];
  return line;
}

}  // namespace

void WriteBackAndForthTrc(const std::string& source_path, int num_frames,
                          const std::string& out_path) {
  std::ifstream in(source_path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + source_path);
  std::vector<std::string> header, rows;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (header.size() < 5) {
      header.push_back(line);
    } else if (line.find_first_not_of(" \t") != std::string::npos) {
      // Everything after Frame# and Time.
      const std::size_t second_tab = line.find('\t', line.find('\t') + 1);
      if (second_tab == std::string::npos) throw std::runtime_error("short row in " + source_path);
      rows.push_back(line.substr(second_tab));
    }
  }
  if (header.size() < 5 || rows.empty())
    throw std::runtime_error(source_path + ": no TRC header or no data rows");
  const std::vector<std::string> keys = Split(header[1]);
  std::vector<std::string> values = Split(header[2]);
  double rate_Hz = 0.0;
  bool has_frames = false;
  for (std::size_t k = 0; k < keys.size() && k < values.size(); ++k) {
    if (keys[k] == "DataRate") rate_Hz = std::stod(values[k]);
    if (keys[k] == "NumFrames" || keys[k] == "OrigNumFrames") {
      values[k] = std::to_string(num_frames);
      has_frames = true;
    }
  }
  if (!(rate_Hz > 0.0) || !has_frames)
    throw std::runtime_error(source_path + ": no DataRate or NumFrames in the header");
  header[2] = Join(values);

  std::ofstream out(out_path, std::ios::binary);
  for (const std::string& line : header) out << line << '\n';
  out << '\n';
  const int n = static_cast<int>(rows.size());
  const int period = n > 1 ? 2 * (n - 1) : 1;
  char time[32];
  for (int f = 0; f < num_frames; ++f) {
    const int phase = f % period;
    const int row = phase < n ? phase : period - phase;
    std::snprintf(time, sizeof time, "%.9g", f / rate_Hz);
    out << f + 1 << '\t' << time << rows[row] << '\n';
  }
  out.close();
  if (!out) throw std::runtime_error("cannot write " + out_path);
}

}  // namespace spine::testing
