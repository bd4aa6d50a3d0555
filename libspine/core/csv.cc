#include "core/csv.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace spine {
namespace {
std::string Trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return "";
  const auto end = s.find_last_not_of(" \t\r");
  return s.substr(begin, end - begin + 1);
}

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream stream(line);
  std::string cell;
  while (std::getline(stream, cell, ',')) cells.push_back(Trim(cell));
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}
}  // namespace

int CsvTable::Column(const std::string& name) const {
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<int>(i);
  }
  throw InputError(path, "header", "missing column '" + name + "'");
}

double CsvTable::Number(int row, int column) const {
  const std::string& cell = rows[row][column];
  const std::string where =
      "line " + std::to_string(line_numbers[row]) + ", column '" + header[column] + "'";
  try {
    size_t used = 0;
    const double value = std::stod(cell, &used);
    if (used != cell.size() || !std::isfinite(value)) throw std::invalid_argument(cell);
    return value;
  } catch (const std::exception&) {
    throw InputError(path, where, "expected a finite number, got '" + cell + "'");
  }
}

CsvTable ReadCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "cannot open file for reading");
  CsvTable table;
  table.path = path;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    const std::string trimmed = Trim(line);
    if (trimmed.empty() || trimmed[0] == '#') continue;
    std::vector<std::string> cells = Split(trimmed);
    if (table.header.empty()) {
      table.header = std::move(cells);
      continue;
    }
    if (cells.size() != table.header.size()) {
      throw InputError(path, "line " + std::to_string(line_number),
                       "expected " + std::to_string(table.header.size()) + " cells, got " +
                           std::to_string(cells.size()));
    }
    table.rows.push_back(std::move(cells));
    table.line_numbers.push_back(line_number);
  }
  if (table.header.empty()) throw InputError(path, "", "no header row");
  return table;
}

}  // namespace spine
