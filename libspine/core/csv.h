#pragma once
// A small strict CSV reader for libspine's data tables: '#' comment lines,
// one header row, comma-separated numeric or text cells, no quoting.

#include <string>
#include <vector>

namespace spine {

struct CsvTable {
  std::string path;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<int> line_numbers;  ///< 1-based file line of each row

  /// Column index of `name`; throws InputError naming the file if absent.
  int Column(const std::string& name) const;
  /// Cell as a finite double; throws InputError "path:line: column: ...".
  double Number(int row, int column) const;
};

/// Reads a CSV file; throws InputError if it cannot be read, has no header,
/// or a row has a different number of cells than the header.
CsvTable ReadCsv(const std::string& path);

}  // namespace spine
