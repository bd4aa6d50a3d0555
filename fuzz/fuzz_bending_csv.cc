// A bending film CSV beside a valid patient.json (the phantom example's,
// which has both bending sides and scan/markers.json), read through
// ReadPatient, the only entry: the input is LIBSPINE_FUZZ_BENDING_FILE
// (bending/left_reconstruction.csv or bending/left_xray_markers.csv).
#include "fuzz_support.h"
#include "io/patient_json.h"

namespace {

const std::filesystem::path& PatientDir() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path example = LIBSPINE_FUZZ_EXAMPLE_DIR;
    const std::filesystem::path d = spine::fuzz::ScratchDir() / "patient";
    spine::fuzz::CopyFixture(example / "patient.json", d / "patient.json");
    spine::fuzz::CopyFixture(example / "scan" / "markers.json", d / "scan" / "markers.json");
    std::filesystem::create_directories(d / "bending");
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  spine::fuzz::WriteInput(PatientDir() / LIBSPINE_FUZZ_BENDING_FILE, data, size);
  spine::fuzz::ExpectOnlyInputError(LIBSPINE_FUZZ_HARNESS,
                                    [&] { spine::ReadPatient(PatientDir().string()); });
  return 0;
}
