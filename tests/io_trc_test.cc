#include "io/trc.h"

#include <sys/stat.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>

#include <gtest/gtest.h>

#include "core/error.h"
#include "io/marker_trial_stream.h"
#include "test_support.h"

namespace spine {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string OpenSimTrc() {
  return testing::SourceDir() + "/../shared/data/opensim-trc/subject01_synthetic_marker_data.trc";
}

class TempDir {
 public:
  TempDir() : path_(testing::MakeTempDir("trc")) {}
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string File(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// The InputError message of reading `text` as a TRC file, or "" if it reads.
std::string ReadError(const std::string& text) {
  TempDir dir;
  const std::string path = dir.File("bad.trc");
  std::ofstream(path) << text;
  try {
    ReadTrc(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const char* kHeader =
    "PathFileType\t4\t(X/Y/Z)\tx.trc\n"
    "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
    "100\t100\t2\t2\tmm\n"
    "Frame#\tTime\tA\t\t\tB\t\t\n"
    "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
    "\n";

TEST(Trc, ReadsTheOpenSimTestFile) {
  if (!std::filesystem::exists(OpenSimTrc())) GTEST_SKIP() << "absent: " << OpenSimTrc();
  const MarkerTrial trial = ReadTrc(OpenSimTrc());
  EXPECT_EQ(trial.num_markers(), 31);
  EXPECT_EQ(trial.num_frames(), 73);
  EXPECT_DOUBLE_EQ(trial.data_rate_Hz, 60.0);
  EXPECT_DOUBLE_EQ(trial.camera_rate_Hz, 60.0);
  EXPECT_EQ(trial.file_units, "m");
  EXPECT_EQ(trial.marker_names.front(), "Sternum");
  EXPECT_EQ(trial.marker_names[1], "R.Acromium");
  EXPECT_EQ(trial.header.at("OrigDataStartFrame"), "1");
  EXPECT_EQ(trial.frame_numbers.front(), 1);
  EXPECT_EQ(trial.frame_numbers.back(), 73);
  EXPECT_DOUBLE_EQ(trial.times_s.front(), 0.4);
  EXPECT_DOUBLE_EQ(trial.times_s.back(), 1.6);
  // Frame 1: Sternum 0.67076 1.3961 -0.025106 (metres in the file).
  EXPECT_DOUBLE_EQ(trial.p_m[0][0].x(), 0.67076);
  EXPECT_DOUBLE_EQ(trial.p_m[0][0].y(), 1.3961);
  EXPECT_DOUBLE_EQ(trial.p_m[0][0].z(), -0.025106);
  for (const auto& frame : trial.p_m) {
    for (const auto& p : frame) EXPECT_TRUE(p.allFinite());
  }
}

TEST(Trc, WriteThenReadRoundTrips) {
  MarkerTrial trial;
  trial.data_rate_Hz = 120.0;
  trial.camera_rate_Hz = 120.0;
  trial.marker_names = {"T1_mid", "T4_L", "L3_R"};
  for (int f = 0; f < 4; ++f) {
    trial.frame_numbers.push_back(10 + f);
    trial.times_s.push_back(f / 120.0);
    std::vector<Eigen::Vector3d> frame;
    for (int k = 0; k < 3; ++k)
      frame.emplace_back(0.1 * k + 1e-4 * f, -0.0523456789 * k, 1.234567891 + 0.01 * f);
    trial.p_m.push_back(frame);
  }
  trial.p_m[1][2] = Eigen::Vector3d::Constant(kNaN);  // trailing marker missing
  trial.p_m[2][0] = Eigen::Vector3d::Constant(kNaN);  // leading marker missing
  TempDir dir;
  for (TrcUnits units : {TrcUnits::kMillimetres, TrcUnits::kMetres}) {
    const std::string path = dir.File(units == TrcUnits::kMetres ? "m.trc" : "mm.trc");
    WriteTrc(path, trial, units);
    const MarkerTrial back = ReadTrc(path);
    EXPECT_EQ(back.file_units, units == TrcUnits::kMetres ? "m" : "mm");
    EXPECT_EQ(back.marker_names, trial.marker_names);
    EXPECT_EQ(back.frame_numbers, trial.frame_numbers);
    EXPECT_DOUBLE_EQ(back.data_rate_Hz, 120.0);
    ASSERT_EQ(back.num_frames(), trial.num_frames());
    for (int f = 0; f < trial.num_frames(); ++f) {
      EXPECT_NEAR(back.times_s[f], trial.times_s[f], 1e-9);  // 9 significant digits
      for (int k = 0; k < trial.num_markers(); ++k) {
        const Eigen::Vector3d& a = trial.p_m[f][k];
        const Eigen::Vector3d& b = back.p_m[f][k];
        if (!a.allFinite()) {
          EXPECT_TRUE(b.array().isNaN().all()) << f << " " << k;
        } else {
          // 9 significant digits.
          EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-8) << f << " " << k;
        }
      }
    }
  }
}

TEST(Trc, EmptyAndNaNCellsAreMissingMarkers) {
  TempDir dir;
  const std::string path = dir.File("gaps.trc");
  std::ofstream(path) << kHeader << "1\t0.00\t1\t2\t3\t\t\t\n"
                      << "2\t0.01\tNaN\tnan\tNaN\t4\t5\t6\n";
  const MarkerTrial trial = ReadTrc(path);
  ASSERT_EQ(trial.num_frames(), 2);
  EXPECT_TRUE(trial.p_m[0][0].isApprox(Eigen::Vector3d(1e-3, 2e-3, 3e-3)));
  EXPECT_TRUE(trial.p_m[0][1].array().isNaN().all());
  EXPECT_TRUE(trial.p_m[1][0].array().isNaN().all());
  EXPECT_TRUE(trial.p_m[1][1].isApprox(Eigen::Vector3d(4e-3, 5e-3, 6e-3)));
}

TEST(Trc, MalformedFilesNameTheLineAndColumn) {
  const std::string rows = "1\t0.00\t1\t2\t3\t4\t5\t6\n2\t0.01\t1\t2\t3\t4\t5\t6\n";
  EXPECT_EQ(ReadError(std::string(kHeader) + rows), "");

  const std::string bad_cell =
      ReadError(std::string(kHeader) + "1\t0.00\t1\t2\t3\t4\tx5\t6\n2\t0.01\t1\t2\t3\t4\t5\t6\n");
  EXPECT_NE(bad_cell.find("bad.trc"), std::string::npos) << bad_cell;
  EXPECT_NE(bad_cell.find("line 7, column 7 (B Y)"), std::string::npos) << bad_cell;
  EXPECT_NE(bad_cell.find("'x5'"), std::string::npos) << bad_cell;

  const std::string bad_time = ReadError(std::string(kHeader) + "1\tt\t1\t2\t3\t4\t5\t6\n");
  EXPECT_NE(bad_time.find("line 7, column 2 (Time)"), std::string::npos) << bad_time;

  const std::string too_long = ReadError(std::string(kHeader) + "1\t0\t1\t2\t3\t4\t5\t6\t7\n");
  EXPECT_NE(too_long.find("line 7, column 9"), std::string::npos) << too_long;

  std::string units = kHeader;
  units.replace(units.find("\tmm\n"), 4, "\tinch\n");
  const std::string bad_units = ReadError(units + rows);
  EXPECT_NE(bad_units.find("line 3, column 5 (Units)"), std::string::npos) << bad_units;
  EXPECT_NE(bad_units.find("'inch'"), std::string::npos) << bad_units;

  std::string count = kHeader;
  count.replace(count.find("\t2\t2\t"), 5, "\t2\t3\t");
  EXPECT_NE(ReadError(count + rows).find("NumMarkers is 3 but 2 marker names"), std::string::npos);

  const std::string frames = ReadError(std::string(kHeader) + "1\t0.00\t1\t2\t3\t4\t5\t6\n");
  EXPECT_NE(frames.find("NumFrames is 2 but the file has 1 data rows"), std::string::npos)
      << frames;

  EXPECT_NE(ReadError("PathFileType\t4\nDataRate\tNumFrames\tNumMarkers\tUnits\n60\t0\t0\tm\n")
                .find("truncated header"),
            std::string::npos);
  EXPECT_NE(ReadError("PathFileType\t4\nCameraRate\tNumFrames\tNumMarkers\tUnits\n60\t0\t0\tm\nFram"
                      "e#\tTime\n\t\n")
                .find("missing header key 'DataRate'"),
            std::string::npos);
  EXPECT_NE(ReadError("Hello\n\n\n\n\n").find("line 1, column 1"), std::string::npos);
  std::string duplicate = kHeader;
  duplicate.replace(duplicate.find("\tB\t"), 3, "\tA\t");
  EXPECT_NE(ReadError(duplicate + rows).find("duplicate marker name 'A'"), std::string::npos);
  EXPECT_NE(ReadError("").find("truncated header"), std::string::npos);
  TempDir dir;
  EXPECT_THROW(ReadTrc(dir.File("absent.trc")), InputError);
}

// Every frame of a TrcStream, one Next() at a time, as a trial.
MarkerTrial StreamedTrial(const std::string& path) {
  TrcStream stream(path);
  MarkerTrial trial = EmptyTrial(stream.header());
  for (MarkerTrialFrame frame; stream.Next(&frame);) {
    trial.frame_numbers.push_back(frame.frame_number);
    trial.times_s.push_back(frame.time_s);
    trial.p_m.push_back(frame.p_m);
  }
  MarkerTrialFrame after;
  EXPECT_FALSE(stream.Next(&after)) << "a stream goes on after its end";
  return trial;
}

// A reading of a well-formed TRC file independent of io/trc.cc: the names
// of line 4, the rate and units of line 3 (columns of line 2), each data row
// split at tabs and read with strtod; an empty or NaN cell is missing.
MarkerTrial IndependentRead(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, '\t');) {
      c.erase(0, c.find_first_not_of(' '));
      c.erase(c.find_last_not_of(' ') + 1);
      cells.push_back(c);
    }
    rows.push_back(cells);
  }
  MarkerTrial trial;
  std::string units;
  for (std::size_t k = 0; k < rows[1].size(); ++k) {
    if (rows[1][k] == "DataRate") trial.data_rate_Hz = std::strtod(rows[2][k].c_str(), nullptr);
    if (rows[1][k] == "Units") units = rows[2][k];
  }
  const double scale = units == "mm" ? 1e-3 : units == "cm" ? 1e-2 : 1.0;
  for (std::size_t c = 2; c < rows[3].size(); ++c)
    if (!rows[3][c].empty()) trial.marker_names.push_back(rows[3][c]);
  for (std::size_t r = 5; r < rows.size(); ++r) {
    const std::vector<std::string>& cells = rows[r];
    if (cells.empty() || cells[0].empty()) continue;
    trial.frame_numbers.push_back(std::atoi(cells[0].c_str()));
    trial.times_s.push_back(std::strtod(cells[1].c_str(), nullptr));
    std::vector<Eigen::Vector3d> frame;
    for (int m = 0; m < trial.num_markers(); ++m) {
      Eigen::Vector3d p;
      for (int a = 0; a < 3; ++a) {
        const std::size_t c = 2 + 3 * m + a;
        const std::string cell = c < cells.size() ? cells[c] : "";
        p[a] = cell.empty() || cell == "NaN" || cell == "nan"
                   ? kNaN
                   : scale * std::strtod(cell.c_str(), nullptr);
      }
      frame.push_back(p.allFinite() ? p : Eigen::Vector3d::Constant(kNaN));
    }
    trial.p_m.push_back(frame);
  }
  return trial;
}

// Same frames, numbers and positions to the bit (NaN where missing).
void ExpectSameFrames(const MarkerTrial& a, const MarkerTrial& b, const std::string& what) {
  EXPECT_EQ(a.marker_names, b.marker_names) << what;
  EXPECT_EQ(a.data_rate_Hz, b.data_rate_Hz) << what;
  EXPECT_EQ(a.frame_numbers, b.frame_numbers) << what;
  EXPECT_EQ(a.times_s, b.times_s) << what;
  ASSERT_EQ(a.num_frames(), b.num_frames()) << what;
  int missing = 0;
  for (int f = 0; f < a.num_frames(); ++f) {
    ASSERT_EQ(a.p_m[f].size(), b.p_m[f].size()) << what;
    for (std::size_t k = 0; k < a.p_m[f].size(); ++k) {
      if (!a.p_m[f][k].allFinite()) {
        ++missing;
        EXPECT_TRUE(a.p_m[f][k].array().isNaN().all() && b.p_m[f][k].array().isNaN().all())
            << what << " frame " << f << " marker " << k;
      } else {
        EXPECT_TRUE(a.p_m[f][k] == b.p_m[f][k]) << what << " frame " << f << " marker " << k;
      }
    }
  }
  ::testing::Test::RecordProperty(what + "_missing", missing);
}

// The streamed reader against ReadTrc and against a reading independent of
// io/trc.cc, on the bundled trial, OpenSim's test file (when ../shared is
// there) and a file with gaps, CRLF lines and blank lines.
TEST(Trc, AStreamReadsWhatReadTrcAndAnIndependentReadingRead) {
  TempDir dir;
  const std::string gaps = dir.File("gaps.trc");
  {
    std::string header = kHeader;
    header.replace(header.find("\t2\t2\t"), 5, "\t4\t2\t");
    std::ofstream(gaps) << header << "1\t0.00\t1\t2\t3\t\t\t\r\n"
                        << "\n"
                        << "2\t0.01\tNaN\tnan\tNaN\t4\t5\t6\n"
                        << "3\t0.02\t1.5\t-2\t3e1\n"
                        << "4\t0.03\t7\t8\t9\t10\t11\t12";  // no final line break
  }
  std::vector<std::string> files = {
      testing::SourceDir() + "/share/examples/phantom01/trials/lateral_bending.trc", gaps};
  if (std::filesystem::exists(OpenSimTrc())) {
    files.push_back(OpenSimTrc());
  } else {
    std::cerr << "absent, not compared: " << OpenSimTrc() << "\n";
  }
  for (const std::string& path : files) {
    const MarkerTrial whole = ReadTrc(path);
    const MarkerTrial streamed = StreamedTrial(path);
    ExpectSameFrames(streamed, whole, path);
    ExpectSameFrames(streamed, IndependentRead(path), path + " (independent)");
    EXPECT_EQ(streamed.header, whole.header) << path;
    EXPECT_EQ(streamed.file_units, whole.file_units) << path;
    EXPECT_EQ(streamed.camera_rate_Hz, whole.camera_rate_Hz) << path;
    EXPECT_EQ(TrcStream(path).header().num_frames, std::optional<int>(whole.num_frames()));
    ExpectSameFrames(ReadWholeTrial(*OpenMarkerTrialStream(path)), whole, path + " (factory)");
  }
  EXPECT_EQ(ReadTrc(files[0]).num_frames(), 401);
  EXPECT_EQ(ReadTrc(gaps).num_frames(), 4);
}

// A message from "bad.trc" on (the temporary folder differs between reads).
std::string FromFile(const std::string& message) {
  const auto at = message.find("bad.trc");
  return at == std::string::npos ? message : message.substr(at);
}

// The error of reading `text` as a stream and the frames it gave first.
struct StreamOutcome {
  int frames = 0;
  std::string error;  // "" if the whole file was read
};
StreamOutcome StreamError(const std::string& text) {
  TempDir dir;
  const std::string path = dir.File("bad.trc");
  std::ofstream(path) << text;
  StreamOutcome outcome;
  try {
    TrcStream stream(path);
    for (MarkerTrialFrame frame; stream.Next(&frame);) ++outcome.frames;
  } catch (const InputError& e) {
    outcome.error = e.what();
  }
  return outcome;
}

// A row's error is thrown when the row is reached, with ReadTrc's message
// (file, line, column); NumFrames when the file ends, after every row was
// checked and counted.
TEST(Trc, AStreamThrowsReadTrcsErrorsWhenItReachesThem) {
  const std::string row1 = "1\t0.00\t1\t2\t3\t4\t5\t6\n", row2 = "2\t0.01\t1\t2\t3\t4\t5\t6\n";
  const std::string bad_cell = std::string(kHeader) + row1 + "2\t0.01\t1\t2\tx\t4\t5\t6\n";
  const StreamOutcome cell = StreamError(bad_cell);
  EXPECT_EQ(cell.frames, 1);
  EXPECT_NE(cell.error.find("bad.trc: line 8, column 5 (A Z)"), std::string::npos) << cell.error;
  EXPECT_EQ(FromFile(cell.error), FromFile(ReadError(bad_cell)));

  const std::string three = std::string(kHeader) + row1 + row2 + "3\t0.02\t1\t2\t3\t4\t5\t6\n";
  const StreamOutcome extra = StreamError(three);
  EXPECT_EQ(extra.frames, 2);  // NumFrames 2: the third row is checked, not given
  EXPECT_NE(extra.error.find("line 3, column 3 (NumFrames): NumFrames is 2 but the file has 3"),
            std::string::npos)
      << extra.error;
  EXPECT_EQ(FromFile(extra.error), FromFile(ReadError(three)));
  const std::string bad_extra = std::string(kHeader) + row1 + row2 + "3\t0.02\ty\n";
  EXPECT_NE(StreamError(bad_extra).error.find("line 9, column 3 (A X)"), std::string::npos);
  EXPECT_EQ(FromFile(StreamError(bad_extra).error), FromFile(ReadError(bad_extra)));

  const std::string one = std::string(kHeader) + row1;
  EXPECT_EQ(StreamError(one).frames, 1);
  EXPECT_NE(StreamError(one).error.find("NumFrames is 2 but the file has 1 data rows"),
            std::string::npos);
  EXPECT_EQ(FromFile(StreamError(one).error), FromFile(ReadError(one)));
  const StreamOutcome none = StreamError(kHeader);
  EXPECT_EQ(none.frames, 0);
  EXPECT_NE(none.error.find("the trial holds no frames"), std::string::npos) << none.error;
  EXPECT_EQ(FromFile(none.error), FromFile(ReadError(kHeader)));

  // Header errors come from the constructor, with ReadTrc's messages.
  std::string units = kHeader;
  units.replace(units.find("\tmm\n"), 4, "\tinch\n");
  EXPECT_NE(StreamError(units + row1 + row2).error.find("line 3, column 5 (Units)"),
            std::string::npos);
  for (const std::string& text :
       {units + row1 + row2, std::string("Hello\n\n\n\n\n"), std::string(""),
        std::string("PathFileType\t4\nDataRate\tNumFrames\tNumMarkers\tUnits\n60\t0\t0\tm\n")}) {
    EXPECT_EQ(StreamError(text).frames, 0);
    EXPECT_FALSE(StreamError(text).error.empty());
    EXPECT_EQ(FromFile(StreamError(text).error), FromFile(ReadError(text)));
  }
}

// A file without line breaks cannot fill a streamed read's memory; a file
// above the stream's limit, a folder and a FIFO are refused before a byte
// is read.
TEST(Trc, AStreamRefusesAnOverlongLineAFileAboveItsLimitAndAFifo) {
  TempDir dir;
  const std::string path = dir.File("long_line.trc");
  {
    std::ofstream out(path);
    out << kHeader << "1\t0";
    const std::string chunk(1 << 20, '1');
    for (std::size_t i = 0; i <= kMaxTrcLineBytes >> 20; ++i) out << chunk;
    out << "\n";
  }
  try {
    TrcStream stream(path);
    MarkerTrialFrame frame;
    stream.Next(&frame);
    FAIL() << "a 17 MiB line was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("long_line.trc: line 7: longer than 16 MiB"),
              std::string::npos)
        << e.what();
  }
  const std::string small = dir.File("small.trc");
  std::ofstream(small) << kHeader << "1\t0.00\t1\t2\t3\t4\t5\t6\n2\t0.01\t1\t2\t3\t4\t5\t6\n";
  EXPECT_NO_THROW(TrcStream(small, 200));
  try {
    TrcStream stream(small, 100);
    FAIL() << "a file above the limit was opened";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("larger than"), std::string::npos) << e.what();
  }
  const std::string fifo = dir.File("fifo.trc");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  try {
    TrcStream stream(fifo);
    FAIL() << "a FIFO was opened";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("a FIFO"), std::string::npos) << e.what();
  }
  // The stream accepts more than the whole-trial limit of ReadTrc.
  EXPECT_GT(kMaxStreamedTrialFileBytes, kMaxTrialFileBytes);
}

TEST(Trc, OpenMarkerTrialStreamChoosesTheReaderByExtension) {
  TempDir dir;
  const std::string upper = dir.File("TRIAL.TRC");
  std::ofstream(upper) << kHeader << "1\t0.00\t1\t2\t3\t4\t5\t6\n2\t0.01\t1\t2\t3\t4\t5\t6\n";
  EXPECT_EQ(ReadWholeTrial(*OpenMarkerTrialStream(upper)).num_frames(), 2);
  // A .c3d name goes to the C3D reader (which refuses TRC bytes); any
  // other extension is refused by name.
  for (const std::string name : {"trial.c3d", "trial", "trial.csv"}) {
    const std::string path = dir.File(name);
    std::filesystem::copy_file(upper, path);
    try {
      OpenMarkerTrialStream(path);
      FAIL() << name << " was opened";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), path);
      const bool c3d = name == "trial.c3d";
      EXPECT_NE(std::string(e.what()).find(c3d ? "header" : "expected a .trc or .c3d file"),
                std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace spine
