#pragma once
// truth/truth.json of a phantom patient (docs/phantom.md). Fitting tools
// never read it; scoring and tests do.
#include <functional>
#include <string>

#include "core/output_policy.h"
#include "phantom/phantom_patient.h"

namespace spine {

/// The hidden truth, mm and degrees like every file.
std::string PhantomTruthToJson(const PhantomTruth& truth, const std::string& program_version);

/// Writes PATIENT_DIR/patient.json and PATIENT_DIR/truth/{truth.json,
/// exact_patient.json} whole or not at all. `extra`, if set, is called with
/// the staging folder before it is renamed into place, to add more files
/// (the scan and the marker trials) under the same guarantee. `policy` says
/// what PATIENT_DIR may replace (default: only a missing or empty folder).
void WritePhantom(const Phantom& phantom, const std::string& patient_dir,
                  const std::string& program_version,
                  const std::function<void(const std::string& staging_dir)>& extra = nullptr,
                  const OutputPolicy& policy = OutputPolicy());

}  // namespace spine
