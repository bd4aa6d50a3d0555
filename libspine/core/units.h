#pragma once
// pi and the unit conversions of libspine's edges. Everything inside
// libspine is SI (m, rad, N*m); files, flags and messages hold millimetres
// and degrees. Convert where a value enters or leaves: in readers and
// writers, in the tools' flags and messages, and where a domain states a
// published constant in the units it was published in.

#include <cstdio>
#include <string>

namespace spine::units {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kMetresPerMillimetre = 1e-3;
inline constexpr double kRadiansPerDegree = kPi / 180.0;

inline constexpr double MmToM(double mm) { return mm * kMetresPerMillimetre; }
inline constexpr double MToMm(double m) { return m / kMetresPerMillimetre; }
inline constexpr double DegToRad(double deg) { return deg * kRadiansPerDegree; }
inline constexpr double RadToDeg(double rad) { return rad / kRadiansPerDegree; }
/// A squared angle (e.g. a sum of squared angle differences), rad^2 -> deg^2.
inline constexpr double Rad2ToDeg2(double rad2) { return RadToDeg(RadToDeg(rad2)); }

/// An angle in radians as degrees for messages, 4 significant digits
/// ("68.75"): messages speak the user's units, files' degrees.
inline std::string FormatDegrees(double rad) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", RadToDeg(rad));
  return text;
}

}  // namespace spine::units
