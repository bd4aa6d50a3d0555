#include "io/internal/json_reader.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "core/error.h"
#include "io/internal/result_envelope.h"
#include "test_support.h"

namespace spine {
namespace {

using nlohmann::json;

// what() of the InputError thrown by `read`, or "" if none.
std::string ErrorOf(const std::function<void()>& read) {
  try {
    read();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(JsonReader, ParseErrorsNameTheFileTheLineAndNaN) {
  const std::string dir = testing::MakeTempDir("json_reader");
  const std::string path = dir + "/a.json";
  std::ofstream(path) << "{\n  \"p\": [1, NaN, 3]\n}\n";
  const std::string e = ErrorOf([&] { ParseJsonFile(path); });
  EXPECT_NE(e.find(path), std::string::npos) << e;
  EXPECT_NE(e.find("not valid JSON: line 2"), std::string::npos) << e;
  EXPECT_NE(e.find("NaN and Infinity are not valid values"), std::string::npos) << e;
  EXPECT_NE(ErrorOf([&] { ParseJsonFile(dir + "/none.json"); }).find("no such file"),
            std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(JsonReader, NestingBeyondTheLimitIsRefusedAtTheLimitAccepted) {
  const std::string dir = testing::MakeTempDir("json_depth");
  const std::string path = dir + "/a.json";
  const auto nested = [](int depth) { return std::string(depth, '[') + std::string(depth, ']'); };
  std::ofstream(path) << nested(kMaxJsonDepth);
  EXPECT_EQ(ErrorOf([&] { ParseJsonFile(path); }), "");
  std::ofstream(path) << "{\"a\": " << nested(kMaxJsonDepth) << "}";
  EXPECT_NE(ErrorOf([&] { ParseJsonFile(path); }).find("nested deeper than 64"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(JsonReader, AKeyGivenTwiceInOneObjectIsRefused) {
  const std::string dir = testing::MakeTempDir("json_keys");
  const std::string path = dir + "/a.json";
  std::ofstream(path) << R"({"a": {"T7": 1, "T8": 2}, "b": {"T7": 3}})";
  EXPECT_EQ(ErrorOf([&] { ParseJsonFile(path); }), "");
  std::ofstream(path) << R"({"a": {"T7": 1, "T8": 2, "T7": 3}})";
  EXPECT_EQ(ErrorOf([&] { ParseJsonFile(path); }),
            path + ": T7: key given twice in one object (which value is meant?)");
  std::filesystem::remove_all(dir);
}

TEST(JsonReader, IntegersBeyondIntAreRefused) {
  const JsonReader rd("f.json");
  const json doc = json::parse(R"([2147483647, -2147483648, 2147483648, -2147483649,
      18446744073709551615, 1e308])");
  EXPECT_EQ(rd.Integer(doc[0], "i"), 2147483647);
  EXPECT_EQ(rd.Integer(doc[1], "i"), -2147483647 - 1);
  for (int k : {2, 3, 4}) {
    EXPECT_NE(ErrorOf([&] { rd.Integer(doc[k], "i"); }).find("integer out of range"),
              std::string::npos)
        << k;
  }
  EXPECT_NE(ErrorOf([&] { rd.Integer(doc[5], "i"); }).find("expected an integer"),
            std::string::npos);
}

TEST(JsonReader, ErrorsNameTheFieldAndTheValue) {
  const JsonReader rd("f.json");
  const json doc = json::parse(R"({"a": [1, 2], "v": [1, null, 3], "n": "x",
      "list": [{"vertebra": "T3"}, {"vertebra": "T3"}], "format": "x", "format_version": 2})");
  EXPECT_NE(ErrorOf([&] { rd.Child(doc["a"], "b", "a"); }).find("expected an object, got [1,2]"),
            std::string::npos);
  EXPECT_EQ(ErrorOf([&] { rd.Child(doc, "b", ""); }), "f.json: b: missing");
  EXPECT_NE(ErrorOf([&] { rd.Vector<3>(doc["v"], "v"); }).find("expected 3 finite numbers"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { rd.Number(doc["n"], "n"); }).find("expected a number, got \"x\""),
            std::string::npos);
  std::array<bool, kNumVertebrae> seen{};
  EXPECT_EQ(rd.ListedVertebra(doc["list"][0], "list[0]", &seen), 2);
  EXPECT_NE(ErrorOf([&] {
              rd.ListedVertebra(doc["list"][1], "list[1]", &seen);
            }).find("list[1].vertebra: duplicate vertebra 'T3'"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { rd.Format(doc, "x", 1); }).find("format_version: expected 1, got 2"),
            std::string::npos);
}

TEST(ResultEnvelope, HoldsTheGivenFieldsAndTheProvenance) {
  json doc = ResultEnvelope("libspine-x", 1, "v");
  ASSERT_TRUE(doc.contains("provenance"));
  const json provenance = doc["provenance"];
  doc.erase("provenance");
  EXPECT_EQ(doc.dump(), R"({"format":"libspine-x","format_version":1,"program_version":"v"})");
  for (const char* key :
       {"tool", "program_version", "git_commit", "dependencies", "command_line", "inputs"}) {
    EXPECT_TRUE(provenance.contains(key)) << key;
  }
  for (const char* library : {"Simbody", "Ipopt", "PCL", "CGAL", "assimp"}) {
    EXPECT_FALSE(provenance["dependencies"][library].get<std::string>().empty()) << library;
  }
  doc = ResultEnvelope("libspine-x", 2, "v", "p", "ok");
  doc.erase("provenance");
  EXPECT_EQ(doc.dump(), R"({"format":"libspine-x","format_version":2,"patient_id":"p",)"
                        R"("program_version":"v","status":"ok"})");
  EXPECT_EQ(ResultEnvelope("libspine-x", 1, "v", std::nullopt, "failed").count("patient_id"), 0u);
}

}  // namespace
}  // namespace spine
