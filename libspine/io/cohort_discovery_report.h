#pragma once
// Outputs of `spine-discover --cohort` (docs/discovery.md, "Across a
// cohort"; formats in docs/formats.md).
#include <string>

#include "discovery/cohort_discover.h"

namespace spine {

/// cohort.json: status, message, the named effect, every candidate's shared
/// estimate, held-out gain and pooled per-patient estimates, and each
/// patient's held-out gap before and after.
std::string CohortDiscoveryResultToJson(const std::string& cohort_name,
                                        const CohortDiscoveryResult& result,
                                        const std::string& program_version);

/// candidates.csv: one row per candidate (first parameter; SDs include the
/// overdispersion), empty cells where a number was not computed.
std::string CohortCandidatesCsv(const CohortDiscoveryResult& result);

/// patients.csv: per patient its held-out gap before and after and, for the
/// named effect, its own and shrunken estimates and held-out gain.
std::string CohortPatientsCsv(const CohortDiscoveryResult& result);

/// residuals.csv: patient, side, kind, observable, unit, held-out residual
/// before and after.
std::string CohortResidualsCsv(const CohortDiscoveryResult& result);

}  // namespace spine
