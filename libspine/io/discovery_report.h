#pragma once
// result.json of `spine-discover` (docs/discovery.md).
#include <string>

#include "discovery/discover.h"

namespace spine {

std::string DiscoveryResultToJson(const std::string& patient_id, const DiscoveryResult& result,
                                  const std::string& program_version);

/// residuals.csv: side, kind, observable, unit, held-out residual before and after.
std::string DiscoveryResidualsCsv(const DiscoveryResult& result);

}  // namespace spine
