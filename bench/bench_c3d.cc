// Writes a synthetic C3D trial for bench/bench_trial.sh and the fuzz seeds:
// MARKERS markers on a body swaying at 0.5 Hz, FRAMES frames at RATE Hz,
// every marker missing in one frame in 200 (a gap), through WriteC3d.
// Usage: bench_c3d OUT.c3d [MARKERS=60] [FRAMES=60000] [RATE=100]
//                  [intel|dec|mips] [float|integer]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>

#include "core/units.h"
#include "io/c3d.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: bench_c3d OUT.c3d [MARKERS] [FRAMES] [RATE] [intel|dec|mips] "
                 "[float|integer]\n");
    return 2;
  }
  const int markers = argc > 2 ? std::atoi(argv[2]) : 60;
  const int frames = argc > 3 ? std::atoi(argv[3]) : 60000;
  const double rate_Hz = argc > 4 ? std::atof(argv[4]) : 100.0;
  const std::string processor = argc > 5 ? argv[5] : "intel";
  const bool integer = argc > 6 && std::string(argv[6]) == "integer";
  constexpr int kGapPeriod_frames = 200;
  constexpr double kSway_Hz = 0.5;

  spine::MarkerTrial trial;
  trial.data_rate_Hz = rate_Hz;
  trial.camera_rate_Hz = rate_Hz;
  for (int k = 0; k < markers; ++k) trial.marker_names.push_back("M" + std::to_string(k + 1));
  trial.p_m.reserve(frames);
  for (int f = 0; f < frames; ++f) {
    const double t_s = f / rate_Hz;
    trial.frame_numbers.push_back(f + 1);
    trial.times_s.push_back(t_s);
    const double sway_m = 0.05 * std::sin(2.0 * spine::units::kPi * kSway_Hz * t_s);
    std::vector<Eigen::Vector3d> p(markers);
    for (int k = 0; k < markers; ++k) {
      // A 6 x 10 grid on the back, 5 cm apart, 1 m above the floor.
      p[k] = Eigen::Vector3d(sway_m + 0.05 * (k % 6), 0.3 + 0.01 * std::cos(0.1 * k),
                             1.0 + 0.05 * (k / 6));
      if ((f + 7 * k) % kGapPeriod_frames == 0) {
        p[k].setConstant(std::numeric_limits<double>::quiet_NaN());
      }
    }
    trial.p_m.push_back(std::move(p));
  }
  spine::C3dWriteOptions options;
  options.processor = processor == "dec"    ? spine::C3dProcessor::kDec
                      : processor == "mips" ? spine::C3dProcessor::kMips
                                            : spine::C3dProcessor::kIntel;
  options.integer = integer;
  spine::WriteC3d(argv[1], trial, options);
  return 0;
}
