#pragma once
// sensitivity.json of `spine-personalize --sensitivity N`.
#include <string>

#include "personalisation/sensitivity_study.h"

namespace spine {

/// Spreads in degrees (Ferguson) and dimensionless (alpha), with the paper's
/// values beside them (Petit 2004, section 3.2).
std::string SensitivityResultToJson(const SensitivityResult& result,
                                    const SensitivityOptions& options);

}  // namespace spine
