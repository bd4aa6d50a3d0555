#include "pipeline/manifest.h"

#include <cctype>
#include <filesystem>
#include <set>
#include <sstream>
#include <stdexcept>

#include "core/csv.h"
#include "core/error.h"

namespace spine {

bool IsSafePatientId(const std::string& id) {
  if (id.empty() || id.size() > 64) return false;
  if (!std::isalnum(static_cast<unsigned char>(id[0]))) return false;
  for (char c : id) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
    if (!ok) return false;
  }
  return id.find("..") == std::string::npos;
}

Manifest ReadManifest(const std::string& path) {
  const CsvTable csv = ReadCsv(path);
  const int id_col = csv.Column("patient_id");
  const int dir_col = csv.Column("patient_dir");
  int trials_col = -1;
  for (size_t i = 0; i < csv.header.size(); ++i) {
    if (csv.header[i] == "trials") trials_col = static_cast<int>(i);
  }
  const std::filesystem::path base = std::filesystem::absolute(path).parent_path();
  auto resolve = [&](const std::string& p) {
    const std::filesystem::path q(p);
    return (q.is_absolute() ? q : base / q).lexically_normal().string();
  };
  Manifest manifest;
  manifest.path = path;
  std::set<std::string> seen;
  // "line L, column C (name)" of a cell of row r.
  auto where = [&](size_t r, int column) {
    return "line " + std::to_string(csv.line_numbers[r]) + ", column " +
           std::to_string(column + 1) + " (" + csv.header[column] + ")";
  };
  for (size_t r = 0; r < csv.rows.size(); ++r) {
    ManifestEntry e;
    e.line = csv.line_numbers[r];
    e.patient_id = csv.rows[r][id_col];
    if (!IsSafePatientId(e.patient_id)) {
      throw InputError(
          path, where(r, id_col),
          "unsafe patient id '" + e.patient_id +
              "' (allowed: 1-64 of A-Z a-z 0-9 _ . -, starting with a letter or digit, no '..')");
    }
    if (!seen.insert(e.patient_id).second) {
      throw InputError(path, where(r, id_col), "duplicate patient id '" + e.patient_id + "'");
    }
    if (csv.rows[r][dir_col].empty()) throw InputError(path, where(r, dir_col), "empty");
    e.patient_dir = resolve(csv.rows[r][dir_col]);
    if (trials_col >= 0 && !csv.rows[r][trials_col].empty()) {
      std::stringstream list(csv.rows[r][trials_col]);
      std::string trial;
      while (std::getline(list, trial, ';')) {
        const size_t begin = trial.find_first_not_of(' ');
        if (begin == std::string::npos) continue;
        e.trials.push_back(resolve(trial.substr(begin, trial.find_last_not_of(' ') - begin + 1)));
      }
    }
    manifest.entries.push_back(std::move(e));
  }
  return manifest;
}

std::vector<ManifestEntry> ShardEntries(const Manifest& manifest, int index, int count) {
  if (count < 1 || index < 0 || index >= count) {
    throw std::invalid_argument("ShardEntries: shard " + std::to_string(index) + " of " +
                                std::to_string(count) + " (need 0 <= index < count)");
  }
  std::vector<ManifestEntry> out;
  for (size_t k = 0; k < manifest.entries.size(); ++k) {
    if (static_cast<int>(k % count) == index) out.push_back(manifest.entries[k]);
  }
  return out;
}

}  // namespace spine
