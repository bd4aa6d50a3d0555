#pragma once
// The surface scan, the radio-opaque markers and the lateral-bending marker
// trial of a phantom patient, written into its folder (docs/formats.md,
// "Phantom scan and marker trial"). mm and degrees like every file.

#include <string>

#include "phantom/marker_protocol.h"
#include "phantom/marker_trial.h"

namespace spine {

/// The markers file scan/markers.json (what a patient folder holds).
std::string PhantomMarkersToJson(const PhantomScan& scan, const std::string& patient_id);
/// truth/scan_truth.json: X_SG, the pose change, the exact markers, the skin.
std::string PhantomScanTruthToJson(const PhantomScan& scan, const std::string& program_version);
/// truth/lateral_bending_poses.csv: true vertebra poses per frame.
std::string TrialPosesToCsv(const PhantomMarkerTrial& trial);

/// Writes into PATIENT_DIR (created if absent; call after WritePhantom):
///   scan/back_surface_S.ply, scan/markers.json, trials/lateral_bending.trc,
///   truth/skin_G.ply, truth/scan_truth.json, truth/lateral_bending_poses.csv,
///   truth/lateral_bending_truth.json.
/// @throws InputError or std::runtime_error if a file cannot be written.
void WritePhantomScan(const PhantomScan& scan, const PhantomMarkerTrial& trial,
                      const std::string& patient_id, const std::string& patient_dir,
                      const std::string& program_version);

}  // namespace spine
