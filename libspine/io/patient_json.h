#pragma once
// The patient file format (docs/formats.md): PATIENT_DIR/patient.json,
// millimetres and degrees, global X-ray frame (X anterior, Y left, Z up).

#include <string>

#include "anatomy/patient.h"

namespace spine {

inline constexpr const char* kPatientFormatName = "libspine-patient";
inline constexpr int kPatientFormatVersion = 1;

/// Reads PATIENT_DIR/patient.json (or a .json file given directly) and
/// converts to SI. Validates completeness, finiteness, scale plausibility
/// (catching metres where millimetres are expected) and segment ordering.
/// @throws InputError naming the file, the field and the bad value.
Patient ReadPatient(const std::string& patient_dir_or_file);

/// Serialises a patient in the same format (mm, degrees), pretty-printed.
std::string PatientToJson(const Patient& patient);

}  // namespace spine
