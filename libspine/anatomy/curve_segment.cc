#include "anatomy/curve_segment.h"

namespace spine {

std::string SegmentName(SegmentKind kind) {
  switch (kind) {
    case SegmentKind::kLeftThoracic:
      return "left_thoracic";
    case SegmentKind::kRightThoracic:
      return "right_thoracic";
    case SegmentKind::kLeftLumbar:
      return "left_lumbar";
  }
  return "";
}

std::string SegmentAbbreviation(SegmentKind kind) {
  switch (kind) {
    case SegmentKind::kLeftThoracic:
      return "LT";
    case SegmentKind::kRightThoracic:
      return "RT";
    case SegmentKind::kLeftLumbar:
      return "LL";
  }
  return "";
}

std::optional<SegmentKind> ParseSegment(std::string_view name) {
  for (int k = 0; k < kNumSegmentKinds; ++k) {
    const auto kind = static_cast<SegmentKind>(k);
    if (name == SegmentName(kind)) return kind;
  }
  return std::nullopt;
}

int ConvexSide(SegmentKind kind) { return kind == SegmentKind::kRightThoracic ? -1 : +1; }

}  // namespace spine
