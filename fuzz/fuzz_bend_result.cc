// A saved bend result (io/bend_result_poses.h ReadBendResultPoses), as
// spine-render reads it: the input is result.json; poses.csv beside it is
// absent, so the reader stops after the standing pose.
#include "fuzz_support.h"
#include "io/bend_result_poses.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path file = spine::fuzz::ScratchDir() / "result.json";
  spine::fuzz::WriteInput(file, data, size);
  spine::fuzz::ExpectOnlyInputError("fuzz_bend_result",
                                    [&] { spine::ReadBendResultPoses(file.string()); });
  return 0;
}
