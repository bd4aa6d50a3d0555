#include "core/csv.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "core/error.h"
#include "pipeline/manifest.h"
#include "test_support.h"

namespace spine {
namespace {

namespace fs = std::filesystem;

using Rows = std::vector<std::vector<std::string>>;

/// what() of the InputError that parsing `text` throws ("" if none).
std::string ParseError(const std::string& text) {
  try {
    ParseCsv(text, "t.csv");
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "t.csv");
    return e.what();
  }
  return "";
}

TEST(Csv, ReadsCommentsBlankLinesAndNumbers) {
  const CsvTable t = ParseCsv(
      "# a comment, with a comma\n\nlevel, x_mm ,y_mm\n  \nT1,1.5, -2e3\n"
      "# another\nT2,+4,0.25\n",
      "t.csv");
  EXPECT_EQ(t.separator, ',');
  EXPECT_EQ(t.header, (std::vector<std::string>{"level", "x_mm", "y_mm"}));
  EXPECT_EQ(t.header_line, 3);
  EXPECT_EQ(t.rows, (Rows{{"T1", "1.5", "-2e3"}, {"T2", "+4", "0.25"}}));
  EXPECT_EQ(t.line_numbers, (std::vector<int>{5, 7}));
  EXPECT_EQ(t.Number(0, 1), 1.5);
  EXPECT_EQ(t.Number(0, 2), -2000.0);
  EXPECT_EQ(t.Number(1, 1), 4.0);
  EXPECT_EQ(t.Column("y_mm"), 2);
}

TEST(Csv, StripsTheUtf8BomAndReadsCrlfAndCrLineEnds) {
  const CsvTable crlf = ParseCsv("\xEF\xBB\xBFmarker,x_mm\r\nM1,12.5\r\n\r\nM2,-3\r\n", "t.csv");
  EXPECT_EQ(crlf.header, (std::vector<std::string>{"marker", "x_mm"}));
  EXPECT_EQ(crlf.rows, (Rows{{"M1", "12.5"}, {"M2", "-3"}}));
  EXPECT_EQ(crlf.line_numbers, (std::vector<int>{2, 4}));
  EXPECT_EQ(crlf.Number(1, 1), -3.0);
  const CsvTable cr = ParseCsv("marker,x_mm\rM1,7\r", "t.csv");  // classic Mac OS
  EXPECT_EQ(cr.rows, (Rows{{"M1", "7"}}));
  EXPECT_EQ(cr.line_numbers, (std::vector<int>{2}));
}

TEST(Csv, DetectsSemicolonWithDecimalCommasAndTab) {
  const CsvTable semi = ParseCsv("vertebra;x_mm;y_mm\nT1;12,5;-0,25\nT2;3;1.5\n", "t.csv");
  EXPECT_EQ(semi.separator, ';');
  EXPECT_EQ(semi.rows, (Rows{{"T1", "12,5", "-0,25"}, {"T2", "3", "1.5"}}));
  EXPECT_EQ(semi.Number(0, 1), 12.5);
  EXPECT_EQ(semi.Number(0, 2), -0.25);
  EXPECT_EQ(semi.Number(1, 2), 1.5);

  const CsvTable tab = ParseCsv("vertebra\tx_mm\tname\nT1\t2.5\t a b \nT2\t\t\n", "t.csv");
  EXPECT_EQ(tab.separator, '\t');
  EXPECT_EQ(tab.rows, (Rows{{"T1", "2.5", "a b"}, {"T2", "", ""}}));
  EXPECT_EQ(tab.Number(0, 1), 2.5);

  // A comma table keeps "12,5" as two cells; a decimal comma there is refused.
  const CsvTable comma = ParseCsv("a,b\n\"12,5\",1\n", "t.csv");
  EXPECT_EQ(comma.separator, ',');
  EXPECT_THROW(comma.Number(0, 0), InputError);
  // One column: no separator to detect.
  EXPECT_EQ(ParseCsv("id\np1\n", "t.csv").rows, (Rows{{"p1"}}));
}

TEST(Csv, QuotedCellsHoldSeparatorsDoubledQuotesAndLineBreaks) {
  const std::string text =
      "id,note,x_mm\n"
      "p1,\"a, b\",1\n"
      "p2, \"say \"\"hi\"\"\" ,2\n"
      "p3,\"two\r\nlines\nand three\",3\n"
      "\"p4\",\"\",4\n";
  const CsvTable t = ParseCsv(text, "t.csv");
  EXPECT_EQ(t.rows, (Rows{{"p1", "a, b", "1"},
                          {"p2", "say \"hi\"", "2"},
                          {"p3", "two\nlines\nand three", "3"},
                          {"p4", "", "4"}}));
  EXPECT_EQ(t.line_numbers, (std::vector<int>{2, 3, 4, 7}));
  EXPECT_EQ(t.Number(3, 2), 4.0);
  // Quoted header names, spaces inside quotes kept.
  const CsvTable h = ParseCsv("\"a;b\";\" c \"\n1;2\n", "t.csv");
  EXPECT_EQ(h.separator, ';');
  EXPECT_EQ(h.header, (std::vector<std::string>{"a;b", " c "}));
}

TEST(Csv, UnterminatedQuoteNamesTheLineWhereItOpened) {
  const std::string e = ParseError("id,note\np1,ok\np2,\"never closed\np3,x\np4,y\n");
  EXPECT_NE(e.find("t.csv: line 3, column 2: the quote opened here is never closed"),
            std::string::npos)
      << e;
}

TEST(Csv, WrongCellCountNamesLineAndColumn) {
  const std::string more = ParseError("a,b,c\n1,2,3\n\n1,2,3,4\n");
  EXPECT_NE(more.find("t.csv: line 4, column 4: expected 3 cells (as the header on line 1, "
                      "separator ','), got 4"),
            std::string::npos)
      << more;
  const std::string fewer = ParseError("a;b;c\r\n1;2\r\n");
  EXPECT_NE(fewer.find("t.csv: line 2, column 3: expected 3 cells"), std::string::npos) << fewer;
  EXPECT_NE(fewer.find("separator ';'"), std::string::npos) << fewer;
}

TEST(Csv, RefusesBrokenQuotingAmbiguousHeadersAndBinaryText) {
  EXPECT_NE(ParseError("a,b\n1,x\"y\n").find("line 2, column 2: a '\"' inside an unquoted cell"),
            std::string::npos);
  EXPECT_NE(ParseError("a,b\n\"x\"y,1\n").find("line 2, column 1: text after the closing quote"),
            std::string::npos);
  const std::string ambiguous = ParseError("# c\na,b;c\n1,2\n");
  EXPECT_NE(ambiguous.find("t.csv: line 2 (header): ambiguous separator: the header splits "
                           "into 2 cells with both ',' and ';'"),
            std::string::npos)
      << ambiguous;
  EXPECT_NE(ParseError(std::string("a,b\n1,\0\n", 8)).find("NUL"), std::string::npos);
  EXPECT_NE(ParseError(std::string("\xFF\xFE"
                                   "a\0,\0b\0",
                                   8))
                .find("UTF-16"),
            std::string::npos);
  EXPECT_NE(ParseError("x,y,x\n").find("line 1, column 3: column name 'x' repeated (also "
                                       "column 1)"),
            std::string::npos);
  EXPECT_NE(ParseError("# only comments\n\n").find("no header row"), std::string::npos);
}

TEST(Csv, SkipsRowsOfEmptyCellsAsSpreadsheetsWriteThem) {
  const CsvTable t = ParseCsv(";;\nid;x_mm;\np1;1,5;\n;;\n ; ; \np2;2;\n", "t.csv");
  EXPECT_EQ(t.header, (std::vector<std::string>{"id", "x_mm", ""}));
  EXPECT_EQ(t.rows, (Rows{{"p1", "1,5", ""}, {"p2", "2", ""}}));
  EXPECT_EQ(t.line_numbers, (std::vector<int>{3, 6}));
  // A quoted empty cell makes a row.
  EXPECT_EQ(ParseCsv("a,b\n\"\",\n", "t.csv").rows, (Rows{{"", ""}}));
}

TEST(Csv, NumberAndColumnErrorsNameLineColumnAndName) {
  const CsvTable t = ParseCsv("vertebra,x_mm,y_mm\nT1,1,abc\nT2,1e999,nan\nT3,,1\n", "t.csv");
  auto error = [&](int row, int column) -> std::string {
    try {
      t.Number(row, column);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(error(0, 2), "t.csv: line 2, column 3 (y_mm): expected a finite number, got 'abc'");
  EXPECT_EQ(error(1, 1), "t.csv: line 3, column 2 (x_mm): number out of range, got '1e999'");
  EXPECT_EQ(error(1, 2), "t.csv: line 3, column 3 (y_mm): expected a finite number, got 'nan'");
  EXPECT_EQ(error(2, 1), "t.csv: line 4, column 2 (x_mm): expected a finite number, got ''");
  try {
    t.Column("z_mm");
    ADD_FAILURE() << "no error for a missing column";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "t.csv: line 1 (header): missing column 'z_mm' (columns: 'vertebra', 'x_mm', "
              "'y_mm', separator ',')");
  }
}

TEST(Csv, WrittenCellsReadBackWithEverySeparator) {
  const std::vector<std::string> cells = {
      "plain",           "a,b",      "a;b", "tab\there", "say \"hi\"", "two\nlines",
      "# not a comment", " padded ", "",    "12,5"};
  for (char separator : {',', ';', '\t'}) {
    const std::string text = CsvRow(cells, separator) + CsvRow(cells, separator) +
                             CsvRow(std::vector<std::string>(cells.size()), separator);
    const CsvTable t = ParseCsv(text, "t.csv");
    EXPECT_EQ(t.separator, separator);
    EXPECT_EQ(t.header, cells);
    EXPECT_EQ(t.rows, (Rows{cells, std::vector<std::string>(cells.size())})) << text;
  }
  EXPECT_EQ(CsvCell("1.5"), "1.5");
  EXPECT_EQ(CsvCell("a,b"), "\"a,b\"");
  EXPECT_EQ(CsvCell("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_THROW(CsvCell(std::string("a\0b", 3)), std::invalid_argument);
}

TEST(Csv, RepeatedBomsAreStrippedAndACellStartingWithOneIsQuoted) {
  const std::string bom = "\xEF\xBB\xBF";
  const CsvTable t = ParseCsv(bom + bom + "vertebra;x_mm\r\nT1;1\r\n", "t.csv");
  EXPECT_EQ(t.header, (std::vector<std::string>{"vertebra", "x_mm"}));
  EXPECT_EQ(CsvCell(bom + "x"), "\"" + bom + "x\"");
  EXPECT_EQ(ParseCsv(CsvRow({bom + "x", "y"}), "t.csv").header,
            (std::vector<std::string>{bom + "x", "y"}));
}

// The inputs the CSV fuzzer (fuzz/fuzz_csv.cc) once failed on: each parses
// or is refused with InputError, and a table read writes back through CsvRow
// to the same table.
TEST(Csv, FuzzRegressionsParseOrAreRefusedAndRoundTrip) {
  const fs::path dir = fs::path(testing::SourceDir()) / "tests/data/fuzz_regressions/csv";
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    ++files;
    std::ifstream in(entry.path(), std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    try {
      const CsvTable t = ParseCsv(text, entry.path().string());
      std::string written = CsvRow(t.header, t.separator);
      for (const auto& row : t.rows) written += CsvRow(row, t.separator);
      const CsvTable again = ParseCsv(written, "written.csv");
      EXPECT_EQ(again.header, t.header) << entry.path();
      EXPECT_EQ(again.rows, t.rows) << entry.path();
    } catch (const InputError&) {
    }
  }
  EXPECT_GE(files, 1);
}

TEST(Csv, ReadCsvReadsAFileAndNamesItInErrors) {
  const std::string dir = testing::MakeTempDir("csv");
  const std::string path = dir + "/t.csv";
  std::ofstream(path, std::ios::binary) << "\xEF\xBB\xBF"
                                           "a;b\r\n1;\"2\r\n3\"\r\n";
  const CsvTable t = ReadCsv(path);
  EXPECT_EQ(t.path, path);
  EXPECT_EQ(t.rows, (Rows{{"1", "2\n3"}}));
  std::ofstream(path, std::ios::binary) << "a;b\r\n1;2;3\r\n";
  try {
    ReadCsv(path);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.field(), "line 2, column 3");
  }
  EXPECT_THROW(ReadCsv(dir + "/missing.csv"), InputError);
  fs::remove_all(dir);
}

// A manifest as Excel in a French locale saves it ("CSV UTF-8 (délimité par
// des points-virgules)"): BOM, ';', CRLF, cells quoted where they hold ';'.
TEST(Csv, ReadManifestReadsAFrenchExcelManifest) {
  const std::string dir = testing::MakeTempDir("manifest");
  const std::string path = dir + "/manifest.csv";
  std::ofstream(path, std::ios::binary) << "\xEF\xBB\xBF"
                                           "patient_id;patient_dir;trials\r\n"
                                           "p001;cohort/p001;\"trials/a.trc; trials/b.trc\"\r\n"
                                           "\"p002\";\"/data/spine/dossier n\xC2\xB0"
                                           "2\";\r\n"
                                           ";;\r\n";
  const Manifest m = ReadManifest(path);
  ASSERT_EQ(m.entries.size(), 2u);
  const fs::path base = fs::absolute(dir);
  EXPECT_EQ(m.entries[0].patient_id, "p001");
  EXPECT_EQ(m.entries[0].patient_dir, (base / "cohort/p001").lexically_normal().string());
  EXPECT_EQ(m.entries[0].trials,
            (std::vector<std::string>{(base / "trials/a.trc").lexically_normal().string(),
                                      (base / "trials/b.trc").lexically_normal().string()}));
  EXPECT_EQ(m.entries[0].line, 2);
  EXPECT_EQ(m.entries[1].patient_id, "p002");
  EXPECT_EQ(m.entries[1].patient_dir,
            "/data/spine/dossier n\xC2\xB0"
            "2");
  EXPECT_TRUE(m.entries[1].trials.empty());
  EXPECT_EQ(m.entries[1].line, 3);

  std::ofstream(path, std::ios::binary) << "patient_id;patient_dir\r\np1;a\r\n\"../up\";b\r\n";
  try {
    ReadManifest(path);
    ADD_FAILURE() << "unsafe id accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "line 3, column 1 (patient_id)");
  }
  fs::remove_all(dir);
}

// The stream reads what ParseCsv reads: the same header, separator, rows
// and lines, or the same error, for every text of the tests above (and a
// quoted cell spanning lines, comments with quotes, CR line ends).
void ExpectStreamReadsAsParseCsv(const std::string& text) {
  SCOPED_TRACE(::testing::PrintToString(text));
  const std::string dir = testing::MakeTempDir("csvstream");
  const std::string path = dir + "/t.csv";
  {
    std::ofstream out(path, std::ios::binary);
    out << text;
  }
  std::string parse_error, stream_error;
  CsvTable whole;
  try {
    whole = ParseCsv(text, path);
  } catch (const InputError& e) {
    parse_error = e.what();
  }
  CsvTable streamed;
  try {
    CsvStream stream(path, 1 << 20);
    streamed = stream.table();
    std::vector<std::string> cells;
    int line = 0;
    while (stream.Next(&cells, &line)) {
      streamed.rows.push_back(cells);
      streamed.line_numbers.push_back(line);
      for (int c = 0; c < static_cast<int>(cells.size()); ++c) {
        // Numbers and their errors as the table's.
        std::string a, b;
        try {
          a = std::to_string(stream.Number(cells, line, c));
        } catch (const InputError& e) {
          a = e.what();
        }
        try {
          b = std::to_string(
              CsvTable(streamed).Number(static_cast<int>(streamed.rows.size()) - 1, c));
        } catch (const InputError& e) {
          b = e.what();
        }
        EXPECT_EQ(a, b);
      }
    }
  } catch (const InputError& e) {
    stream_error = e.what();
  }
  EXPECT_EQ(stream_error, parse_error);
  if (parse_error.empty() && stream_error.empty()) {
    EXPECT_EQ(streamed.header, whole.header);
    EXPECT_EQ(streamed.separator, whole.separator);
    EXPECT_EQ(streamed.header_line, whole.header_line);
    EXPECT_EQ(streamed.rows, whole.rows);
    EXPECT_EQ(streamed.line_numbers, whole.line_numbers);
  }
  fs::remove_all(dir);
}

TEST(CsvStream, ReadsWhatParseCsvReadsRowByRow) {
  for (const std::string& text : std::vector<std::string>{
           "# a comment, with a comma\n\nlevel, x_mm ,y_mm\n  \nT1,1.5, -2e3\n# "
           "another\nT2,+4,0.25\n",
           "\xEF\xBB\xBFmarker,x_mm\r\nM1,12.5\r\n\r\nM2,-3\r\n",
           "marker,x_mm\rM1,7\r",
           "vertebra;x_mm;y_mm\nT1;12,5;-0,25\nT2;3;1.5\n",
           "vertebra\tx_mm\tname\nT1\t2.5\t a b \nT2\t\t\n",
           "a,b\n\"12,5\",1\n",
           "id\np1\n",
           "id,note,x_mm\np1,\"a, b\",1\np2, \"say \"\"hi\"\"\" ,2\np3,\"two\r\nlines\nand "
           "three\",3\n\"p4\",\"\",4\n",
           "\"a;b\";\" c \"\n1;2\n",
           "id,note\np1,ok\np2,\"never closed\np3,x\np4,y\n",
           "a,b,c\n1,2,3\n\n1,2,3,4\n",
           "a;b;c\r\n1;2\r\n",
           "a,b\n1,x\"y\n",
           "a,b\n\"x\"y,1\n",
           "# c\na,b;c\n1,2\n",
           std::string("a,b\n1,\0\n", 8),
           std::string("\xFF\xFE"
                       "a\0,\0b\0",
                       8),
           "x,y,x\n",
           "# only comments\n\n",
           "",
           ";;\nid;x_mm;\np1;1,5;\n;;\n ; ; \np2;2;\n",
           "a,b\n\"\",\n",
           "# it's \"odd\n\"h,1\",h2\nx,\"multi\nline # not a comment\",\n",
           "a,b\nx,\"q\"\"\n\"\"q\"\n# \"\ny,z",
           "\"a\nb\",c\n1,2\n3,\"4\n\n5\"\n",
           // Byte-order-mark bytes after the start of the file are data
           // (fuzz_csv: the stream took them for a UTF-16 file).
           "# a comment\n\xFF\xFEmech,x\n1,2\n",
           "# a comment\n\xEF\xBB\xBFid,x\np1,2\n",
           "a,b\n1,nan\n2,1e999\n3,abc\n",
       }) {
    ExpectStreamReadsAsParseCsv(text);
  }
}

// A file larger than the stream's limit is refused before it is read.
TEST(CsvStream, RefusesAFileBeyondItsLimit) {
  const std::string dir = testing::MakeTempDir("csvstream");
  const std::string path = dir + "/big.csv";
  {
    std::ofstream out(path);
    out << "a,b\n";
    for (int i = 0; i < 1000; ++i) out << i << "," << i << "\n";
  }
  EXPECT_THROW(CsvStream(path, 100), InputError);
  CsvStream ok(path, 1 << 20);
  std::vector<std::string> cells;
  int line = 0, rows = 0;
  while (ok.Next(&cells, &line)) ++rows;
  EXPECT_EQ(rows, 1000);
  EXPECT_EQ(line, 1001);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace spine
