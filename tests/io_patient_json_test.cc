#include "io/patient_json.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include <nlohmann/json.hpp>

#include "core/csv.h"
#include "core/error.h"
#include "core/units.h"
#include "test_support.h"

namespace spine {
namespace {

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Writes `text` as DIR/patient.json and returns the error message of reading
// it, or "" if it was accepted.
// The error message of reading the patient folder `dir`, or "" if accepted.
std::string ReadError(const std::string& dir) {
  try {
    ReadPatient(dir);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string ErrorOf(const std::string& text) {
  const std::string dir = testing::MakeTempDir("patient");
  std::ofstream(dir + "/patient.json") << text;
  const std::string message = ReadError(dir);
  std::filesystem::remove_all(dir);
  return message;
}

std::string Example() { return ReadText(testing::ExamplePatientDir() + "/patient.json"); }

TEST(PatientJson, ExampleLoadsInSI) {
  const Patient p = ReadPatient(testing::ExamplePatientDir());
  EXPECT_EQ(p.id, "example01");
  // T1 to L5 about 0.4 m in metres, not millimetres.
  const double span =
      (p.vertebrae[0].superior_endplate_centre - p.vertebrae[16].inferior_endplate_centre).norm();
  EXPECT_GT(span, 0.3);
  EXPECT_LT(span, 0.6);
  ASSERT_TRUE(p.left_bending.has_value());
  EXPECT_NEAR(p.left_bending->amplitude_rad, 18.0 * spine::units::kPi / 180.0, 1e-12);
  ASSERT_TRUE(p.segments[1].has_value());
}

TEST(PatientJson, RoundTripIsExact) {
  const Patient p = ReadPatient(testing::ExamplePatientDir());
  const std::string text = PatientToJson(p);
  EXPECT_EQ(ErrorOf(text), "");
  const std::string dir = testing::MakeTempDir("roundtrip");
  std::ofstream(dir + "/patient.json") << text;
  const Patient q = ReadPatient(dir);
  std::filesystem::remove_all(dir);
  EXPECT_EQ(PatientToJson(q), text);
}

TEST(PatientJson, MissingLandmarkIsNamed) {
  nlohmann::json doc = nlohmann::json::parse(Example());
  doc["vertebrae"]["T7"].erase("pedicle_left_superior");
  const std::string e = ErrorOf(doc.dump());
  EXPECT_NE(e.find("vertebrae.T7.pedicle_left_superior: missing"), std::string::npos) << e;
}

TEST(PatientJson, NullAndNaNAreRefused) {
  nlohmann::json doc = nlohmann::json::parse(Example());
  doc["vertebrae"]["T4"]["superior_endplate_centre"][1] = nullptr;
  std::string e = ErrorOf(doc.dump());
  EXPECT_NE(e.find("vertebrae.T4.superior_endplate_centre"), std::string::npos) << e;
  EXPECT_NE(e.find("null"), std::string::npos) << e;
  const std::string with_nan = std::regex_replace(
      Example(), std::regex("\"superior_endplate_centre\": \\[\\s*[-0-9.e]+"),
      "\"superior_endplate_centre\": [NaN", std::regex_constants::format_first_only);
  e = ErrorOf(with_nan);
  EXPECT_NE(e.find("not valid JSON"), std::string::npos) << e;
  EXPECT_NE(e.find("NaN"), std::string::npos) << e;
}

TEST(PatientJson, MetresWhereMillimetresAreExpectedAreDetected) {
  Patient p = ReadPatient(testing::ExamplePatientDir());
  for (auto& v : p.vertebrae) {
    for (Eigen::Vector3d* q :
         {&v.superior_endplate_centre, &v.inferior_endplate_centre, &v.pedicle_left_superior,
          &v.pedicle_left_inferior, &v.pedicle_right_superior, &v.pedicle_right_inferior}) {
      *q *= 1e-3;  // written out as "mm", the numbers are now metres
    }
  }
  const std::string e = ErrorOf(PatientToJson(p));
  EXPECT_NE(e.find("implausible vertebral body height"), std::string::npos) << e;
  EXPECT_NE(e.find("units"), std::string::npos) << e;
}

TEST(PatientJson, AmplitudeBeyondTheModelsLimitIsRefusedByTheReader) {
  // One limit for the reader and the simulation (kMaxBendingAmplitude_rad,
  // 68.75 degrees): a 75 degree film is bad input, not a failed solve.
  const std::string text = Example();
  const size_t at = text.find("\"amplitude\"");
  ASSERT_NE(at, std::string::npos);
  const size_t value = text.find_first_of("-0123456789", at);
  const size_t end = text.find_first_not_of("-0123456789.", value);
  const auto with = [&](const std::string& amplitude) {
    return text.substr(0, value) + amplitude + text.substr(end);
  };
  EXPECT_EQ(ErrorOf(with("68")), "");
  const std::string e = ErrorOf(with("75"));
  EXPECT_NE(e.find("amplitude: implausible bending amplitude 75"), std::string::npos) << e;
  EXPECT_NE(e.find("68.75"), std::string::npos) << e;
}

TEST(PatientJson, APatientIdWithControlCharactersIsRefusedAndNeverEchoedRaw) {
  const std::string e = ErrorOf(
      std::regex_replace(Example(), std::regex("\"example01\""), "\"ex\\u001b[2Jample\\n01\""));
  EXPECT_NE(e.find("patient_id: expected 1 to 128 bytes without control characters"),
            std::string::npos)
      << e;
  EXPECT_EQ(e.find('\x1b'), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  EXPECT_EQ(EscapeControlCharacters("a\x1b[2Jb\n\xc3\xa9"), "a\\x1b[2Jb\\x0a\xc3\xa9");
}

TEST(PatientJson, UnknownVertebraAndUnitsAreNamed) {
  std::string e = ErrorOf(std::regex_replace(Example(), std::regex("\"T7\":"), "\"T13\":"));
  EXPECT_NE(e.find("vertebrae.T13"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown vertebra"), std::string::npos) << e;
  e = ErrorOf(std::regex_replace(Example(), std::regex("\"length\": \"mm\""), "\"length\": \"m\""));
  EXPECT_NE(e.find("units.length"), std::string::npos) << e;
  e = ErrorOf(std::regex_replace(Example(), std::regex("\"apex\": \"T8\""), "\"apex\": \"T4\""));
  EXPECT_NE(e.find("segments.right_thoracic"), std::string::npos) << e;
}

// The bending 3D reconstructions beside patient.json are read in SI and
// match the phantom's own poses; bad cells are named by file, line and
// column.
std::string PhantomDir() { return testing::SourceDir() + "/share/examples/phantom01"; }

TEST(PatientJson, BendingReconstructionIsReadBesidePatientJson) {
  const Patient p = ReadPatient(PhantomDir());
  ASSERT_TRUE(p.left_bending && p.right_bending);
  for (Level v = 0; v < kNumVertebrae; ++v) {
    ASSERT_TRUE(p.left_bending->reconstruction_X_G_V[v]) << LevelName(v);
    ASSERT_TRUE(p.right_bending->reconstruction_X_G_V[v]) << LevelName(v);
  }
  // Row T1 of left_reconstruction.csv, converted by hand (mm -> m, and the
  // Cardan angles rebuilt as Rx Ry Rz).
  const Eigen::Isometry3d& X = *p.left_bending->reconstruction_X_G_V[0];
  const CsvTable t = ReadCsv(PhantomDir() + "/bending/left_reconstruction.csv");
  EXPECT_NEAR(X.translation().x(), 1e-3 * t.Number(0, 1), 1e-15);
  EXPECT_NEAR(X.translation().z(), 1e-3 * t.Number(0, 3), 1e-15);
  const double d = spine::units::kPi / 180.0;
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(d * t.Number(0, 4), Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(d * t.Number(0, 5), Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(d * t.Number(0, 6), Eigen::Vector3d::UnitZ()))
                                .toRotationMatrix();
  EXPECT_LT((X.linear() - R).cwiseAbs().maxCoeff(), 1e-12);
  // A patient folder without the files has none.
  EXPECT_FALSE(ReadPatient(testing::ExamplePatientDir()).left_bending->reconstruction_X_G_V[0]);
}

// The markers of scan/markers.json (X-ray positions) and of the bending
// radiographs are read; a marker not seen (empty cells) is absent.
TEST(PatientJson, RadiographMarkersAreReadBesidePatientJson) {
  const Patient p = ReadPatient(PhantomDir());
  EXPECT_EQ(p.standing_markers_G_m.size(), 18u);
  const CsvTable left = ReadCsv(PhantomDir() + "/bending/left_xray_markers.csv");
  int seen = 0;
  for (size_t r = 0; r < left.rows.size(); ++r) {
    const std::string& name = left.rows[r][0];
    if (left.rows[r][1].empty()) {
      EXPECT_FALSE(p.left_bending->markers_G_m.count(name)) << name;
      continue;
    }
    ++seen;
    ASSERT_TRUE(p.left_bending->markers_G_m.count(name)) << name;
    EXPECT_NEAR(p.left_bending->markers_G_m.at(name).y(),
                1e-3 * left.Number(static_cast<int>(r), 2), 1e-15);
  }
  EXPECT_EQ(static_cast<int>(p.left_bending->markers_G_m.size()), seen);
  EXPECT_GT(seen, 12);
}

TEST(PatientJson, BadBendingMarkersAreNamed) {
  const std::string dir = testing::MakeTempDir("xray_markers");
  std::filesystem::copy(PhantomDir() + "/patient.json", dir + "/patient.json");
  std::filesystem::create_directories(dir + "/scan");
  std::filesystem::copy(PhantomDir() + "/scan/markers.json", dir + "/scan/markers.json");
  std::filesystem::create_directory(dir + "/bending");
  const std::string csv = ReadText(PhantomDir() + "/bending/left_xray_markers.csv");
  auto error_of = [&](const std::string& text) {
    std::ofstream(dir + "/bending/left_xray_markers.csv") << text;
    return ReadError(dir);
  };
  EXPECT_EQ(error_of(csv), "");
  std::string e = error_of(csv + "T1_L,1,2,3\n");
  EXPECT_NE(e.find("left_xray_markers.csv"), std::string::npos) << e;
  EXPECT_NE(e.find("'T1_L' given twice"), std::string::npos) << e;
  e = error_of("marker,x_mm,y_mm,z_mm\nT1_L,-0.04,0.115,0.29\n");  // metres
  EXPECT_NE(e.find("T1_L"), std::string::npos) << e;
  EXPECT_NE(e.find("wrong unit"), std::string::npos) << e;
  e = error_of("marker,x_mm,y_mm,z_mm\nT1_L,-40,x,290\n");
  EXPECT_NE(e.find("y_mm"), std::string::npos) << e;
  std::filesystem::remove_all(dir);
}

TEST(PatientJson, BadBendingReconstructionIsNamed) {
  const std::string dir = testing::MakeTempDir("reconstruction");
  std::filesystem::copy(PhantomDir() + "/patient.json", dir + "/patient.json");
  std::filesystem::create_directory(dir + "/bending");
  const std::string csv = ReadText(PhantomDir() + "/bending/left_reconstruction.csv");
  auto error_of = [&](const std::string& text) {
    std::ofstream(dir + "/bending/left_reconstruction.csv") << text;
    return ReadError(dir);
  };
  EXPECT_EQ(error_of(csv), "");
  std::string e = error_of(std::regex_replace(csv, std::regex("\nT7,[^,]*,"), "\nT7,abc,"));
  EXPECT_NE(e.find("left_reconstruction.csv"), std::string::npos) << e;
  EXPECT_NE(e.find("x_mm"), std::string::npos) << e;
  EXPECT_NE(e.find("abc"), std::string::npos) << e;
  e = error_of(std::regex_replace(csv, std::regex("\nT7,"), "\nT13,"));
  EXPECT_NE(e.find("unknown vertebra 'T13'"), std::string::npos) << e;
  // Positions in metres: every vertebra ~0.3 m away from where it stands.
  std::string metres =
      "vertebra,x_mm,y_mm,z_mm,rot_x_deg,rot_y_deg,rot_z_deg\nT1,0.011,0.075,0.295,0,0,0\n";
  e = error_of(metres);
  EXPECT_NE(e.find("T1"), std::string::npos) << e;
  EXPECT_NE(e.find("wrong unit"), std::string::npos) << e;
  std::filesystem::remove_all(dir);
}

TEST(PatientJson, UnreadableFile) {
  try {
    ReadPatient("/nonexistent/patient");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/patient/patient.json"), std::string::npos);
  }
}

}  // namespace
}  // namespace spine
