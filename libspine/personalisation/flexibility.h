#pragma once
// Flexibility classes of a spine segment from its frontal modulation factor
// (Petit 2004, section 3.1).

#include <string>

namespace spine {

enum class Flexibility { kFlexible, kNominal, kRigid };

/// Thresholds of the paper: flexible alpha < 0.8, nominal 0.8 <= alpha <= 1.2,
/// rigid alpha > 1.2.
inline constexpr double kFlexibleBelow = 0.8;
inline constexpr double kRigidAbove = 1.2;

Flexibility ClassifyFlexibility(double alpha);
/// "flexible", "nominal", "rigid".
std::string FlexibilityName(Flexibility f);

}  // namespace spine
