#include "io/tables.h"

#include "core/csv.h"
#include "core/error.h"
#include "core/share_directory.h"
#include "core/units.h"

namespace spine {

std::string DefaultStiffnessTablePath() {
  return ShareDirectory() + "/stiffness/petit2004_table1.csv";
}

std::string DefaultMorphometryPath() {
  return ShareDirectory() + "/anatomy/vertebral_dimensions.csv";
}

StiffnessTable LoadStiffnessTable(const std::string& path) {
  const CsvTable csv = ReadCsv(path);
  const int unit = csv.Column("functional_unit");
  const int cols[5] = {csv.Column("Kxx_Nm_per_rad"), csv.Column("Kyy_Nm_per_rad"),
                       csv.Column("Kzz_Nm_per_rad"), csv.Column("Kxz_Nm_per_rad"),
                       csv.Column("Kzx_Nm_per_rad")};
  StiffnessTable table;
  std::array<bool, kNumJoints> seen{};
  for (size_t row = 0; row < csv.rows.size(); ++row) {
    const std::string& name = csv.rows[row][unit];
    const std::string where = "line " + std::to_string(csv.line_numbers[row]);
    const auto joint = ParseJoint(name);
    if (!joint) throw InputError(path, where + ", functional_unit", "unknown unit '" + name + "'");
    if (seen[*joint])
      throw InputError(path, where + ", functional_unit", "duplicate '" + name + "'");
    seen[*joint] = true;
    StiffnessCoefficients& k = table[*joint];
    const int r = static_cast<int>(row);
    k.Kxx = csv.Number(r, cols[0]);
    k.Kyy = csv.Number(r, cols[1]);
    k.Kzz = csv.Number(r, cols[2]);
    k.Kxz = csv.Number(r, cols[3]);
    k.Kzx = csv.Number(r, cols[4]);
    for (double principal : {k.Kxx, k.Kyy, k.Kzz}) {
      if (!(principal > 0.0)) {
        throw InputError(path, where,
                         "principal stiffness must be positive, got " + std::to_string(principal));
      }
    }
  }
  for (int j = 0; j < kNumJoints; ++j) {
    if (!seen[j]) throw InputError(path, "functional_unit", "missing unit " + JointName(j));
  }
  return table;
}

MorphometryTable LoadMorphometryTable(const std::string& path) {
  const CsvTable csv = ReadCsv(path);
  const int level_col = csv.Column("level");
  const char* names[6] = {"body_height_mm",       "endplate_depth_mm",  "endplate_width_mm",
                          "disc_height_below_mm", "pedicle_spacing_mm", "pedicle_height_mm"};
  int cols[6];
  for (int i = 0; i < 6; ++i) cols[i] = csv.Column(names[i]);
  MorphometryTable table;
  std::array<bool, kNumVertebrae> seen{};
  for (size_t row = 0; row < csv.rows.size(); ++row) {
    const std::string& name = csv.rows[row][level_col];
    const std::string where = "line " + std::to_string(csv.line_numbers[row]);
    const auto level = ParseLevel(name);
    if (!level) throw InputError(path, where + ", level", "unknown vertebra '" + name + "'");
    if (seen[*level]) throw InputError(path, where + ", level", "duplicate '" + name + "'");
    seen[*level] = true;
    double mm[6];
    for (int i = 0; i < 6; ++i) {
      mm[i] = csv.Number(static_cast<int>(row), cols[i]);
      // Disc below L5 is the L5-S1 disc; all dimensions are within 0..100 mm.
      if (!(mm[i] >= 0.0 && mm[i] <= 100.0)) {
        throw InputError(path, where + ", column '" + names[i] + "'",
                         "implausible value " + std::to_string(mm[i]) + " mm (expected 0..100)");
      }
    }
    VertebraDimensions& d = table[*level];
    d.body_height_m = units::MmToM(mm[0]);
    d.endplate_depth_m = units::MmToM(mm[1]);
    d.endplate_width_m = units::MmToM(mm[2]);
    d.disc_height_below_m = units::MmToM(mm[3]);
    d.pedicle_spacing_m = units::MmToM(mm[4]);
    d.pedicle_height_m = units::MmToM(mm[5]);
  }
  for (Level v = 0; v < kNumVertebrae; ++v) {
    if (!seen[v]) throw InputError(path, "level", "missing vertebra " + LevelName(v));
  }
  return table;
}

}  // namespace spine
