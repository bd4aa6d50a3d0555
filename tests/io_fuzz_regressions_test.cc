// Inputs the JSON reader fuzzers (fuzz/) crashed on before the readers
// bounded the nesting (kMaxJsonDepth): JSON nested deeper than the stack
// allows overflowed it in nlohmann's serializer, through the readers' error
// messages. Each reader must refuse them with an InputError naming the file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "core/error.h"
#include "io/avatar_file.h"
#include "io/bend_result_poses.h"
#include "io/patient_json.h"
#include "io/score_report.h"
#include "test_support.h"

namespace spine {
namespace {

namespace fs = std::filesystem;

/// Nesting that overflows an 8 MiB stack in nlohmann's serializer without
/// sanitizers (about 87,000 levels do); the fuzzers' reproducers crash at
/// far less under AddressSanitizer.
constexpr int kOverflowingDepth = 200000;

/// A value nested `depth` arrays deep.
std::string NestedArrays(int depth) { return std::string(depth, '[') + std::string(depth, ']'); }

/// Expects `read(path)` to throw InputError naming `path`, for the text
/// `text` written to `path`.
void ExpectRefused(const std::string& path, const std::string& text,
                   const std::function<void(const std::string&)>& read) {
  std::ofstream(path, std::ios::binary) << text;
  try {
    read(path);
    ADD_FAILURE() << path << ": accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
  }
}

/// Every reproducer under tests/data/fuzz_regressions/HARNESS/, read by `read`.
void ExpectReproducersRefused(const std::string& harness,
                              const std::function<void(const std::string&)>& read) {
  const fs::path dir = fs::path(testing::SourceDir()) / "tests/data/fuzz_regressions" / harness;
  if (!fs::exists(dir)) return;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string scratch = testing::MakeTempDir("fuzz_regression");
    std::ifstream in(entry.path(), std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ExpectRefused(scratch + "/input.json", text, read);
    fs::remove_all(scratch);
  }
}

TEST(IoFuzzRegressions, DeeplyNestedPatientJsonIsRefused) {
  ExpectReproducersRefused("patient_json", [](const std::string& p) { ReadPatient(p); });
  const std::string dir = testing::MakeTempDir("deep_patient");
  ExpectRefused(dir + "/patient.json", "{\"format\": " + NestedArrays(kOverflowingDepth) + "}",
                [](const std::string& p) { ReadPatient(p); });
  fs::remove_all(dir);
}

TEST(IoFuzzRegressions, DeeplyNestedAvatarAndMarkersAreRefused) {
  ExpectReproducersRefused("avatar", [](const std::string& p) { ReadAvatarFile(p); });
  ExpectReproducersRefused("scan_markers", [](const std::string& p) { ReadScanMarkers(p); });
  const std::string dir = testing::MakeTempDir("deep_avatar");
  ExpectRefused(dir + "/avatar.json", "{\"format\": " + NestedArrays(kOverflowingDepth) + "}",
                [](const std::string& p) { ReadAvatarFile(p); });
  ExpectRefused(dir + "/markers.json", "{\"format\": " + NestedArrays(kOverflowingDepth) + "}",
                [](const std::string& p) { ReadScanMarkers(p); });
  fs::remove_all(dir);
}

TEST(IoFuzzRegressions, DeeplyNestedBendResultAndScorePosesAreRefused) {
  const std::string dir = testing::MakeTempDir("deep_result");
  ExpectRefused(dir + "/result.json", "{\"format\": " + NestedArrays(kOverflowingDepth) + "}",
                [](const std::string& p) { ReadBendResultPoses(p); });
  ExpectRefused(dir + "/result.json",
                "{\"units\": {\"length\": " + NestedArrays(kOverflowingDepth) + "}}",
                [](const std::string& p) { ReadScorePoses(p, "left"); });
  fs::remove_all(dir);
}

}  // namespace
}  // namespace spine
