#pragma once
// The avatar file avatar.json (format `libspine-avatar` version 1, written by
// spine-avatar, read by spine-ik) and the scan markers file scan/markers.json
// (format `libspine-markers` version 1). mm and degrees in the files, SI in
// the structs. See docs/avatar.md.

#include <string>
#include <vector>

#include "ik/avatar_builder.h"
#include "ik/avatar_model.h"
#include "ik/marker_ik.h"

namespace spine {

inline constexpr const char* kAvatarFormatName = "libspine-avatar";
inline constexpr int kAvatarFormatVersion = 1;

/// What spine-ik needs to rebuild the avatar: where the patient and the
/// stiffness table are, the markers as weighted body points, the IK options.
struct AvatarFile {
  std::string patient_id;
  /// The patient folder and the Table 1 CSV. In avatar.json relative to
  /// its folder (as spine-avatar writes them; absolute paths are read as
  /// they are); ReadAvatarFile returns them resolved.
  std::string patient_path;
  std::string stiffness_path;
  AvatarOptions avatar_options;
  std::vector<AvatarMarker> markers;
  MarkerIkOptions ik_options;
};

std::string AvatarFileToJson(const AvatarFile& avatar, const std::string& program_version);

/// @throws InputError naming the file, the field and the value.
AvatarFile ReadAvatarFile(const std::string& path);

/// The avatar model of the file: reads the patient and the stiffness table.
/// @throws InputError on a bad patient, table or marker.
AvatarModel MakeAvatarModel(const AvatarFile& avatar);

/// Reads scan/markers.json: every marker with `xray_G_mm` and `scan_S_mm`.
/// @throws InputError naming the file, the field and the value.
ScanMarkerSet ReadScanMarkers(const std::string& path);

}  // namespace spine
