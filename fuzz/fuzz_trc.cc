// TRC marker trajectories (io/trc.h ReadTrc) on arbitrary bytes; a trial it
// returns has one time and one position per marker in every frame.
#include "fuzz_support.h"
#include "io/trc.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path file = spine::fuzz::ScratchDir() / "trial.trc";
  spine::fuzz::WriteInput(file, data, size);
  spine::fuzz::ExpectOnlyInputError("fuzz_trc", [&] {
    const spine::MarkerTrial trial = spine::ReadTrc(file.string());
    if (trial.times_s.size() != trial.p_m.size()) spine::fuzz::Fail("fuzz_trc", "sizes differ");
    for (const auto& frame : trial.p_m) {
      if (static_cast<int>(frame.size()) != trial.num_markers())
        spine::fuzz::Fail("fuzz_trc", "a frame has another number of markers");
    }
  });
  return 0;
}
