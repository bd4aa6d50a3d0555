#include "ik/avatar_stiffness.h"

#include "core/csv.h"
#include "core/error.h"
#include "core/share_directory.h"

namespace spine {
namespace {
constexpr double kNewtonsPerKilonewton = 1e3;
}  // namespace

std::string SpinalRegionName(SpinalRegion region) {
  return region == SpinalRegion::kThoracic ? "thoracic" : "lumbar";
}

std::string DefaultAvatarStiffnessPath() {
  return ShareDirectory() + "/avatar/mdpi2023_table1_joint_stiffness.csv";
}

AvatarStiffnessTable LoadAvatarStiffnessTable(const std::string& path) {
  const CsvTable csv = ReadCsv(path);
  const int region_col = csv.Column("region");
  const int shear = csv.Column("shear_kN_per_m");
  const int compression = csv.Column("compression_kN_per_m");
  const int flexion = csv.Column("flexion_extension_Nm_per_rad");
  const int axial = csv.Column("axial_rotation_Nm_per_rad");
  const int lateral = csv.Column("lateral_bending_Nm_per_rad");
  AvatarStiffnessTable table;
  bool seen[2] = {false, false};
  for (size_t row = 0; row < csv.rows.size(); ++row) {
    const int r = static_cast<int>(row);
    const std::string where = "line " + std::to_string(csv.line_numbers[row]);
    const std::string& name = csv.rows[row][region_col];
    SpinalRegion region;
    if (name == "thoracic") {
      region = SpinalRegion::kThoracic;
    } else if (name == "lumbar") {
      region = SpinalRegion::kLumbar;
    } else {
      throw InputError(path, where + ", column 'region'",
                       "unknown region '" + name + "' (expected thoracic or lumbar)");
    }
    const int k = static_cast<int>(region);
    if (seen[k])
      throw InputError(path, where + ", column 'region'", "duplicate region '" + name + "'");
    seen[k] = true;
    auto positive = [&](int column, double scale) {
      const double value = csv.Number(r, column);
      if (!(value > 0.0)) {
        throw InputError(path, where + ", column '" + csv.header[column] + "'",
                         "stiffness must be positive, got " + csv.rows[row][column]);
      }
      return scale * value;
    };
    AvatarJointStiffness& s = region == SpinalRegion::kThoracic ? table.thoracic : table.lumbar;
    s.shear_N_per_m = positive(shear, kNewtonsPerKilonewton);
    s.compression_N_per_m = positive(compression, kNewtonsPerKilonewton);
    s.flexion_extension_Nm_per_rad = positive(flexion, 1.0);
    s.axial_rotation_Nm_per_rad = positive(axial, 1.0);
    s.lateral_bending_Nm_per_rad = positive(lateral, 1.0);
  }
  if (!seen[0]) throw InputError(path, "region", "missing row 'thoracic'");
  if (!seen[1]) throw InputError(path, "region", "missing row 'lumbar'");
  return table;
}

}  // namespace spine
