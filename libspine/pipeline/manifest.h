#pragma once
// Batch manifests (docs/batch.md): CSV as ReadCsv reads it (core/csv.h:
// ',', ';' or tab separated, quoted cells, as spreadsheets write it) with
// columns patient_id, patient_dir and optionally trials (TRC files separated
// by ';', spaces around each trimmed; quoted in a ';' manifest). Relative
// paths are relative to the manifest's folder.

#include <string>
#include <vector>

namespace spine {

struct ManifestEntry {
  std::string patient_id;
  std::string patient_dir;          ///< absolute
  std::vector<std::string> trials;  ///< absolute
  int line = 0;                     ///< in the manifest file
};

struct Manifest {
  std::string path;
  std::vector<ManifestEntry> entries;
};

/// True if `id` is a safe patient id: 1..64 characters of [A-Za-z0-9_.-],
/// starting with a letter or digit (so never "..", an absolute path or a
/// path with separators).
bool IsSafePatientId(const std::string& id);

/// Reads a manifest. Throws InputError naming file, line, column and value
/// for an unsafe or duplicate id, a missing column or an empty path.
Manifest ReadManifest(const std::string& path);

/// Entries of shard `index` of `count` (0-based index): entry k belongs to
/// shard k mod count. Disjoint, and together they cover the manifest.
/// @throws std::invalid_argument unless 0 <= index < count.
std::vector<ManifestEntry> ShardEntries(const Manifest& manifest, int index, int count);

}  // namespace spine
