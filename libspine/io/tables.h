#pragma once
// Loaders of the data tables in share/ (units converted to SI here).

#include <string>

#include "anatomy/morphometry.h"
#include "core/share_directory.h"
#include "model/stiffness_matrix.h"

namespace spine {

/// share/stiffness/petit2004_table1.csv: Table 1 of Petit et al. 2004.
std::string DefaultStiffnessTablePath();
/// share/anatomy/vertebral_dimensions.csv.
std::string DefaultMorphometryPath();

/// Reads a stiffness table with columns functional_unit, Kxx_Nm_per_rad,
/// Kyy_Nm_per_rad, Kzz_Nm_per_rad, Kxz_Nm_per_rad, Kzx_Nm_per_rad and one
/// row per functional unit T1-T2 .. L4-L5. Throws InputError on a missing
/// unit, a duplicate, a non-numeric or a non-positive principal stiffness.
StiffnessTable LoadStiffnessTable(const std::string& path);

/// Reads per-level dimensions (columns in mm, see the file's header) for
/// T1..L5. Throws InputError on a missing level or implausible value.
MorphometryTable LoadMorphometryTable(const std::string& path);

}  // namespace spine
