#pragma once
// The cohort search as a pipeline step: `spine-discover --cohort MANIFEST`
// and spine-batch's cohort step (docs/discovery.md, "Across a cohort").
#include <string>

#include "core/output_policy.h"
#include "discovery/cohort_discover.h"

namespace spine {

/// Reads the manifest's patient folders (each PATIENT_DIR/patient.json,
/// Table 1 and the default morphometry), runs DiscoverCohortEffects and
/// writes OUT/cohort.json, candidates.csv, patients.csv, residuals.csv and,
/// with `snapshot`, the cohort's residual charts (residuals, and
/// marker_residuals when the films carry markers) and a forest plot per
/// fitted candidate (forest_NAME). A patient whose folder cannot be read or
/// that lacks a bending side is left out and named in `excluded` with the
/// reason; the cohort goes on without it.
/// @throws InputError for an unreadable manifest, fewer than two usable
/// patients, or if `out_dir` may not be written under `policy`.
CohortDiscoveryResult RunCohortDiscoverStep(const std::string& manifest_path,
                                            const CohortDiscoveryOptions& options,
                                            const std::string& out_dir, const OutputPolicy& policy,
                                            bool snapshot);

}  // namespace spine
