#pragma once
// Scoliotic curve segments (Petit 2004, section 2.2).

#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>

#include "anatomy/level.h"

namespace spine {

/// The three spine segments of the 2004 paper. Their modulation factors are
/// alpha_1 (LT), alpha_2 (RT) and alpha_3 (LL).
enum class SegmentKind { kLeftThoracic = 0, kRightThoracic = 1, kLeftLumbar = 2 };
inline constexpr int kNumSegmentKinds = 3;

/// "left_thoracic", "right_thoracic", "left_lumbar".
std::string SegmentName(SegmentKind kind);
/// "LT", "RT", "LL".
std::string SegmentAbbreviation(SegmentKind kind);
std::optional<SegmentKind> ParseSegment(std::string_view name);

/// +1 when the curve is named convex to the patient's left (+Y): LT and LL;
/// -1 for RT. Signed Ferguson and Cobb angles are positive when the curve is
/// convex toward its named side.
int ConvexSide(SegmentKind kind);

/// One curve: end vertebrae and apex. Invariant: upper_end < apex < lower_end
/// (indices increase caudally).
struct CurveSegment {
  SegmentKind kind = SegmentKind::kRightThoracic;
  Level upper_end = 0;
  Level apex = 0;
  Level lower_end = 0;

  /// True if functional unit j (vertebrae j and j + 1) lies within the curve.
  bool ContainsJoint(int joint) const { return joint >= upper_end && joint + 1 <= lower_end; }

  /// True if unit j touches the vertebrae apex-1..apex+1 (|j + 1/2 - apex|
  /// <= 3/2): the up to four units an apex-concentrated stiffness profile
  /// singles out (the phantom's hidden effect and the discovery candidate).
  bool IsApexUnit(int joint) const { return std::abs(joint + 0.5 - apex) <= 1.5; }
  /// Units of the curve (upper_end .. lower_end - 1).
  int NumUnits() const { return lower_end - upper_end; }
  /// Units of the curve for which IsApexUnit holds.
  int NumApexUnits() const {
    int n = 0;
    for (int j = upper_end; j < lower_end; ++j) n += IsApexUnit(j);
    return n;
  }
};

/// Up to one segment of each kind; absent curves are nullopt.
using CurveSegments = std::array<std::optional<CurveSegment>, kNumSegmentKinds>;

}  // namespace spine
