#pragma once
// A seeded, platform-independent random source (phantoms, the sensitivity
// study): mt19937_64 (fully specified by the standard) with our own uniform
// and normal transforms (std::normal_distribution is implementation-defined),
// so the same seed gives the same numbers everywhere.

#include <cmath>
#include <cstdint>
#include <random>

#include "core/units.h"

namespace spine {

class SeededRandom {
 public:
  explicit SeededRandom(uint64_t seed) : engine_(seed) {}
  /// Uniform in [0, 1).
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Standard normal, Box-Muller (one value per call; the pair's second is dropped).
  double Normal() {
    const double u1 = 1.0 - Uniform();  // (0, 1]
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * units::kPi * u2);
  }
  double Normal(double mean, double sd) { return mean + sd * Normal(); }
  /// Integer in [lo, hi].
  int Integer(int lo, int hi) { return lo + static_cast<int>(Uniform() * (hi - lo + 1)); }

 private:
  std::mt19937_64 engine_;
};

}  // namespace spine
