// The CSV reader (core/csv.h) on arbitrary text: it parses or throws
// InputError; every cell read as a number parses or throws InputError; a
// table it returns, written back through CsvRow, reads back the same.
#include <string>

#include "core/csv.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  spine::fuzz::ExpectOnlyInputError("fuzz_csv", [&] {
    const spine::CsvTable table = spine::ParseCsv(text, "input.csv");
    for (int r = 0; r < static_cast<int>(table.rows.size()); ++r) {
      for (int c = 0; c < static_cast<int>(table.header.size()); ++c) {
        try {
          table.Number(r, c);
        } catch (const spine::InputError&) {
        }
      }
    }
    std::string written = spine::CsvRow(table.header, table.separator);
    for (const auto& row : table.rows) written += spine::CsvRow(row, table.separator);
    const spine::CsvTable again = spine::ParseCsv(written, "written.csv");
    if (again.header != table.header || again.rows != table.rows) {
      spine::fuzz::Fail("fuzz_csv",
                        "the table written by CsvRow reads back differently:\n" + written);
    }
  });
  return 0;
}
