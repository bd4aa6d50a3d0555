#include "core/csv.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <deque>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <utility>

#include "core/error.h"
#include "core/input_file.h"
#include "core/line_reader.h"

namespace spine {
namespace {

/// The separators a spreadsheet writes: ',' (English locales), ';' (locales
/// with a decimal comma) and tab ("text" exports).
constexpr char kSeparators[] = {',', ';', '\t'};
constexpr char kQuote = '"';
/// The UTF-8 encoding of U+FEFF, which Excel puts first in "CSV UTF-8".
constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";
/// UTF-16 byte order marks (little and big endian): Excel's "Unicode text".
constexpr std::string_view kUtf16LeBom = "\xFF\xFE";
constexpr std::string_view kUtf16BeBom = "\xFE\xFF";

std::string Where(int line, int column) {
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

std::string SeparatorName(char separator) {
  return separator == '\t' ? std::string("tab") : "'" + std::string(1, separator) + "'";
}

bool IsLineEnd(char c) { return c == '\n' || c == '\r'; }

/// Blanks trimmed around a cell: spaces, and tabs unless tab separates.
bool IsBlank(char c, char separator) { return c == ' ' || (c == '\t' && separator != '\t'); }

/// Text of the CSV with a cursor on it: the byte offset and its 1-based line.
class Parser {
 public:
  /// `text` starts on line `first_line` of the file `path`.
  Parser(const std::string& text, const std::string& path, int first_line = 1)
      : text_(text), path_(path), line_(first_line) {}

  CsvTable Parse() {
    CsvTable table;
    table.path = path_;
    if (!ParseHeader(&table)) throw InputError(path_, "", "no header row");
    ParseRows(table, [&](std::vector<std::string>&& cells, int line) {
      table.rows.push_back(std::move(cells));
      table.line_numbers.push_back(line);
    });
    return table;
  }

  /// Reads the byte order marks (at the start of the file) and the header
  /// row into `table` (header, header_line, separator); false if the text
  /// holds no header (only blank, comment or empty rows).
  bool ParseHeader(CsvTable* table) {
    // Byte order marks exist only at the start of the file (a text that
    // starts further on, e.g. a stream's record after comment lines, has
    // none: those bytes are data there).
    const bool file_start = i_ == 0 && line_ == 1;
    if (file_start && (StartsWith(kUtf16LeBom) || StartsWith(kUtf16BeBom))) {
      Fail(1, 1, "UTF-16 text (a spreadsheet's \"Unicode text\"): save it as CSV UTF-8");
    }
    // Some tools add a BOM to a file that has one: an invisible prefix of
    // the first column's name otherwise.
    while (file_start && text_.compare(i_, kUtf8Bom.size(), kUtf8Bom) == 0) i_ += kUtf8Bom.size();
    std::vector<std::string> cells;
    char separator = '\0';
    int row_line = 0;
    if (!NextRecord(&separator, &cells, &row_line)) return false;
    CheckHeader(cells, row_line);
    table->header = std::move(cells);
    table->header_line = row_line;
    table->separator = separator;
    return true;
  }

  /// Reads every remaining row as a data row of `table`'s header: `row`
  /// gets its cells and the line where it starts. Blank, comment and empty
  /// rows are skipped; a row with another number of cells is refused.
  template <typename Row>
  void ParseRows(const CsvTable& table, Row&& row) {
    std::vector<std::string> cells;
    char separator = table.separator;
    int row_line = 0;
    while (NextRecord(&separator, &cells, &row_line)) {
      if (cells.size() != table.header.size()) {
        const size_t column = std::min(cells.size(), table.header.size()) + 1;
        Fail(row_line, static_cast<int>(column),
             "expected " + std::to_string(table.header.size()) + " cells (as the header on line " +
                 std::to_string(table.header_line) + ", separator " +
                 SeparatorName(table.separator) + "), got " + std::to_string(cells.size()));
      }
      row(std::move(cells), row_line);
      cells = {};
    }
  }

 private:
  [[noreturn]] void Fail(int line, int column, const std::string& problem) const {
    throw InputError(path_, Where(line, column), problem);
  }

  /// The next record from i_ that is not a blank or comment line or a row
  /// of empty unquoted cells (a spreadsheet's ",,,"): its cells and the line
  /// where it starts; false at the end of the text. `*separator` '\0' is
  /// detected from the record (the header) and set.
  bool NextRecord(char* separator, std::vector<std::string>* cells, int* row_line) {
    const bool detect = *separator == '\0';
    while (i_ < text_.size()) {
      if (SkipBlankOrCommentLine(detect ? '\0' : *separator)) continue;
      if (detect) *separator = DetectSeparator();
      *row_line = line_;
      const bool any_quoted = ParseRecord(*separator, cells);
      const bool all_empty =
          std::all_of(cells->begin(), cells->end(), [](const std::string& c) { return c.empty(); });
      if (all_empty && !any_quoted) continue;
      return true;
    }
    return false;
  }

  bool StartsWith(std::string_view prefix) const {
    return text_.compare(0, prefix.size(), prefix) == 0;
  }

  /// At a line start: skips a blank or '#' comment line and returns true;
  /// else leaves i_ where it is. `separator` is '\0' before the header.
  bool SkipBlankOrCommentLine(char separator) {
    size_t j = i_;
    while (j < text_.size() && IsBlank(text_[j], separator == '\0' ? ',' : separator)) ++j;
    if (j < text_.size() && !IsLineEnd(text_[j]) && text_[j] != '#') return false;
    while (j < text_.size() && !IsLineEnd(text_[j])) ++j;
    i_ = j;
    ConsumeLineEnd();
    return true;
  }

  /// Moves past one line end at i_ (LF, CRLF or CR) if there is one.
  void ConsumeLineEnd() {
    if (i_ >= text_.size()) return;
    if (text_[i_] == '\r') {
      ++i_;
      if (i_ < text_.size() && text_[i_] == '\n') ++i_;
    } else if (text_[i_] == '\n') {
      ++i_;
    } else {
      return;
    }
    ++line_;
  }

  /// The separator of the record starting at i_ (the header): the candidate
  /// that splits it outside quotes into the most cells, ',' if none splits
  /// it; InputError if two split it into the same largest number.
  char DetectSeparator() const {
    size_t counts[std::size(kSeparators)] = {};
    bool quoted = false;
    for (size_t j = i_; j < text_.size(); ++j) {
      const char c = text_[j];
      if (c == kQuote) quoted = !quoted;
      if (quoted) continue;
      if (IsLineEnd(c)) break;
      for (size_t k = 0; k < std::size(kSeparators); ++k) counts[k] += c == kSeparators[k];
    }
    size_t best = 0;
    for (size_t k = 1; k < std::size(kSeparators); ++k) {
      if (counts[k] > counts[best]) best = k;
    }
    if (counts[best] == 0) return ',';
    for (size_t k = 0; k < std::size(kSeparators); ++k) {
      if (k != best && counts[k] == counts[best]) {
        throw InputError(path_, "line " + std::to_string(line_) + " (header)",
                         "ambiguous separator: the header splits into " +
                             std::to_string(counts[best] + 1) + " cells with both " +
                             SeparatorName(kSeparators[std::min(k, best)]) + " and " +
                             SeparatorName(kSeparators[std::max(k, best)]) +
                             " (write it with one separator, or quote the names)");
      }
    }
    return kSeparators[best];
  }

  /// Reads one record from i_ through its line end into `cells`; returns
  /// whether any cell was quoted.
  bool ParseRecord(char separator, std::vector<std::string>* cells) {
    cells->clear();
    bool any_quoted = false;
    while (true) {
      const int column = static_cast<int>(cells->size()) + 1;
      while (i_ < text_.size() && IsBlank(text_[i_], separator)) ++i_;
      std::string cell;
      if (i_ < text_.size() && text_[i_] == kQuote) {
        any_quoted = true;
        ParseQuoted(separator, column, &cell);
      } else {
        const size_t begin = i_;
        while (i_ < text_.size() && text_[i_] != separator && !IsLineEnd(text_[i_])) {
          if (text_[i_] == kQuote) {
            Fail(line_, column,
                 "a '\"' inside an unquoted cell (quote the whole cell and write the quote "
                 "twice: \"a \"\"b\"\"\")");
          }
          if (text_[i_] == '\0') Fail(line_, column, "a NUL byte: not a text file");
          ++i_;
        }
        size_t end = i_;
        while (end > begin && IsBlank(text_[end - 1], separator)) --end;
        cell.assign(text_, begin, end - begin);
      }
      cells->push_back(std::move(cell));
      if (i_ < text_.size() && text_[i_] == separator) {
        ++i_;
        continue;
      }
      ConsumeLineEnd();
      return any_quoted;
    }
  }

  /// Reads a quoted cell from its opening quote at i_ through the blanks
  /// after its closing quote; line breaks inside it become '\n'.
  void ParseQuoted(char separator, int column, std::string* cell) {
    const int open_line = line_;
    ++i_;
    while (true) {
      if (i_ >= text_.size()) {
        Fail(open_line, column, "the quote opened here is never closed");
      }
      const char c = text_[i_];
      if (c == kQuote) {
        if (i_ + 1 < text_.size() && text_[i_ + 1] == kQuote) {
          cell->push_back(kQuote);
          i_ += 2;
          continue;
        }
        ++i_;
        break;
      }
      if (IsLineEnd(c)) {
        ConsumeLineEnd();
        cell->push_back('\n');
        continue;
      }
      if (c == '\0') Fail(line_, column, "a NUL byte: not a text file");
      cell->push_back(c);
      ++i_;
    }
    while (i_ < text_.size() && IsBlank(text_[i_], separator)) ++i_;
    if (i_ < text_.size() && text_[i_] != separator && !IsLineEnd(text_[i_])) {
      Fail(line_, column,
           "text after the closing quote of a quoted cell (a quote inside a quoted cell is "
           "written twice: \"\")");
    }
  }

  void CheckHeader(const std::vector<std::string>& header, int line) const {
    for (size_t c = 0; c < header.size(); ++c) {
      if (header[c].empty()) continue;
      for (size_t first = 0; first < c; ++first) {
        if (header[first] == header[c]) {
          Fail(line, static_cast<int>(c) + 1,
               "column name '" + header[c] + "' repeated (also column " +
                   std::to_string(first + 1) + ")");
        }
      }
    }
  }

  const std::string& text_;
  const std::string& path_;
  size_t i_ = 0;
  int line_ = 1;
};

}  // namespace

int CsvTable::Column(const std::string& name) const {
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<int>(i);
  }
  std::string present;
  for (const std::string& h : header) present += (present.empty() ? "'" : ", '") + h + "'";
  throw InputError(path, "line " + std::to_string(header_line) + " (header)",
                   "missing column '" + name + "' (columns: " + present + ", separator " +
                       SeparatorName(separator) + ")");
}

namespace {

// A cell as a finite double (CsvTable::Number, CsvStream::Number).
double CellNumber(const CsvTable& table, const std::string& cell, int line, int column) {
  const std::string where = Where(line, column + 1) + " (" + table.header.at(column) + ")";
  std::string text = cell;
  // A decimal comma, as spreadsheets in locales that separate cells by ';'
  // write numbers: one ',' and no '.'.
  if (table.separator == ';' && std::count(text.begin(), text.end(), ',') == 1 &&
      text.find('.') == std::string::npos) {
    std::replace(text.begin(), text.end(), ',', '.');
  }
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (begin != end && *begin == '+') ++begin;
  double value = 0.0;
  const std::from_chars_result r = std::from_chars(begin, end, value);
  if (r.ec == std::errc::result_out_of_range) {
    throw InputError(table.path, where, "number out of range, got '" + cell + "'");
  }
  if (r.ec != std::errc() || r.ptr != end || begin == end || !std::isfinite(value)) {
    throw InputError(table.path, where, "expected a finite number, got '" + cell + "'");
  }
  return value;
}

}  // namespace

double CsvTable::Number(int row, int column) const {
  return CellNumber(*this, rows.at(row).at(column), line_numbers.at(row), column);
}

struct CsvStream::Impl {
  Impl(const std::string& path, std::uintmax_t max_bytes)
      : lines(path, max_bytes, static_cast<std::size_t>(max_bytes), "CSV") {
    table.path = path;
  }

  LineReader lines;
  CsvTable table;  // the header, no rows
  std::deque<std::pair<std::vector<std::string>, int>> pending;
  bool have_header = false;

  // The next logical record's text (its lines, each with a line end) and
  // its first line: a blank or comment line alone, else lines joined until
  // the record's quotes balance (a quoted cell may span lines). False at
  // the end of the file.
  bool ReadChunk(std::string* chunk, int* first_line) {
    std::string line;
    if (!lines.Next(&line)) return false;
    *first_line = lines.line_number();
    *chunk = line;
    chunk->push_back('\n');
    const char separator = have_header ? table.separator : ',';
    size_t j = 0;
    while (j < line.size() && IsBlank(line[j], separator)) ++j;
    if (j == line.size() || line[j] == '#' || IsLineEnd(line[j])) return true;
    size_t quotes = static_cast<size_t>(std::count(line.begin(), line.end(), kQuote));
    while (quotes % 2 == 1 && lines.Next(&line)) {
      *chunk += line;
      chunk->push_back('\n');
      quotes += static_cast<size_t>(std::count(line.begin(), line.end(), kQuote));
    }
    return true;
  }

  // Queues the rows `parser` holds after where it stands.
  void QueueRows(Parser* parser) {
    parser->ParseRows(table, [&](std::vector<std::string>&& row, int row_line) {
      pending.emplace_back(std::move(row), row_line);
    });
  }
};

CsvStream::CsvStream(const std::string& path, std::uintmax_t max_bytes) {
  CheckInputFile(path, max_bytes);
  impl_ = std::make_unique<Impl>(path, max_bytes);
  Impl& m = *impl_;
  std::string chunk;
  int first_line = 0;
  while (!m.have_header && m.ReadChunk(&chunk, &first_line)) {
    Parser parser(chunk, path, first_line);
    m.have_header = parser.ParseHeader(&m.table);
    // Rows after the header in the same chunk (lines that end in CR alone
    // are one chunk).
    if (m.have_header) m.QueueRows(&parser);
  }
  if (!m.have_header) throw InputError(path, "", "no header row");
}

CsvStream::~CsvStream() = default;

const CsvTable& CsvStream::table() const { return impl_->table; }

bool CsvStream::Next(std::vector<std::string>* cells, int* line) {
  Impl& m = *impl_;
  std::string chunk;
  int first_line = 0;
  while (m.pending.empty() && m.ReadChunk(&chunk, &first_line)) {
    Parser parser(chunk, m.table.path, first_line);
    m.QueueRows(&parser);
  }
  if (m.pending.empty()) return false;
  *cells = std::move(m.pending.front().first);
  *line = m.pending.front().second;
  m.pending.pop_front();
  return true;
}

double CsvStream::Number(const std::vector<std::string>& cells, int line, int column) const {
  return CellNumber(impl_->table, cells.at(column), line, column);
}

CsvTable ParseCsv(const std::string& text, const std::string& path) {
  return Parser(text, path).Parse();
}

CsvTable ReadCsv(const std::string& path) {
  return ParseCsv(ReadInputFile(path, kMaxTableFileBytes), path);
}

std::string CsvCell(const std::string& value) {
  if (value.find('\0') != std::string::npos) {
    throw std::invalid_argument("CsvCell: a NUL byte cannot be written in a CSV cell");
  }
  // Every candidate separator, not only the table's: a header cell holding
  // another one would change which separator the reader detects.
  const bool needs_quotes =
      value.find_first_of(std::string{',', ';', '\t', kQuote, '\n', '\r'}) != std::string::npos ||
      value.compare(0, kUtf8Bom.size(), kUtf8Bom) == 0 ||
      (!value.empty() && (value.front() == '#' || value.front() == ' ' || value.front() == '\t' ||
                          value.back() == ' ' || value.back() == '\t'));
  if (!needs_quotes) return value;
  std::string out(1, kQuote);
  for (char c : value) {
    if (c == kQuote) out.push_back(kQuote);
    out.push_back(c);
  }
  out.push_back(kQuote);
  return out;
}

std::string CsvRow(const std::vector<std::string>& cells, char separator) {
  if (cells.empty()) throw std::invalid_argument("CsvRow: a row has at least one cell");
  const bool all_empty =
      std::all_of(cells.begin(), cells.end(), [](const std::string& c) { return c.empty(); });
  std::string out;
  for (size_t c = 0; c < cells.size(); ++c) {
    if (c > 0) out.push_back(separator);
    out += all_empty && c == 0 ? std::string(2, kQuote) : CsvCell(cells[c]);
  }
  out.push_back('\n');
  return out;
}

}  // namespace spine
