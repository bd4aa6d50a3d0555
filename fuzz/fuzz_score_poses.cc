// What spine-score reads as prediction or reference (io/score_report.h
// ReadScorePoses: a bend result.json or a phantom truth.json), left side.
#include "fuzz_support.h"
#include "io/score_report.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path file = spine::fuzz::ScratchDir() / "poses.json";
  spine::fuzz::WriteInput(file, data, size);
  spine::fuzz::ExpectOnlyInputError("fuzz_score_poses",
                                    [&] { spine::ReadScorePoses(file.string(), "left"); });
  return 0;
}
