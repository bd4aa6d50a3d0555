#include "io/patient_json.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "test_support.h"

namespace spine {
namespace {

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Writes `text` as DIR/patient.json and returns the error message of reading
// it, or "" if it was accepted.
std::string ErrorOf(const std::string& text) {
  const std::string dir = testing::MakeTempDir("patient");
  std::ofstream(dir + "/patient.json") << text;
  std::string message;
  try {
    ReadPatient(dir);
  } catch (const InputError& e) {
    message = e.what();
  }
  std::filesystem::remove_all(dir);
  return message;
}

std::string Example() { return ReadText(testing::ExamplePatientDir() + "/patient.json"); }

TEST(PatientJson, ExampleLoadsInSI) {
  const Patient p = ReadPatient(testing::ExamplePatientDir());
  EXPECT_EQ(p.id, "example01");
  // T1 to L5 about 0.4 m in metres, not millimetres.
  const double span = (p.vertebrae[0].superior_endplate_centre - p.vertebrae[16].inferior_endplate_centre).norm();
  EXPECT_GT(span, 0.3);
  EXPECT_LT(span, 0.6);
  ASSERT_TRUE(p.left_bending.has_value());
  EXPECT_NEAR(p.left_bending->amplitude_rad, 18.0 * M_PI / 180.0, 1e-12);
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
    for (Eigen::Vector3d* q : {&v.superior_endplate_centre, &v.inferior_endplate_centre, &v.pedicle_left_superior,
                               &v.pedicle_left_inferior, &v.pedicle_right_superior, &v.pedicle_right_inferior}) {
      *q *= 1e-3;  // written out as "mm", the numbers are now metres
    }
  }
  const std::string e = ErrorOf(PatientToJson(p));
  EXPECT_NE(e.find("implausible vertebral body height"), std::string::npos) << e;
  EXPECT_NE(e.find("units"), std::string::npos) << e;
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
