#pragma once
// Unit conversions at the input/output edge. Files hold millimetres and
// degrees; everything inside libspine is SI (m, rad). Convert only in io/.

namespace spine::units {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kMetresPerMillimetre = 1e-3;
inline constexpr double kRadiansPerDegree = kPi / 180.0;

inline constexpr double MmToM(double mm) { return mm * kMetresPerMillimetre; }
inline constexpr double MToMm(double m) { return m / kMetresPerMillimetre; }
inline constexpr double DegToRad(double deg) { return deg * kRadiansPerDegree; }
inline constexpr double RadToDeg(double rad) { return rad / kRadiansPerDegree; }

}  // namespace spine::units
