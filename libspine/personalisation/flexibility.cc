#include "personalisation/flexibility.h"

namespace spine {

Flexibility ClassifyFlexibility(double alpha) {
  if (alpha < kFlexibleBelow) return Flexibility::kFlexible;
  if (alpha > kRigidAbove) return Flexibility::kRigid;
  return Flexibility::kNominal;
}

std::string FlexibilityName(Flexibility f) {
  switch (f) {
    case Flexibility::kFlexible:
      return "flexible";
    case Flexibility::kNominal:
      return "nominal";
    case Flexibility::kRigid:
      return "rigid";
  }
  return "";
}

}  // namespace spine
