// patient.json (io/patient_json.h ReadPatient) on arbitrary bytes, with no
// scan/ or bending/ folder beside it.
#include "fuzz_support.h"
#include "io/patient_json.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path file = spine::fuzz::ScratchDir() / "patient.json";
  spine::fuzz::WriteInput(file, data, size);
  spine::fuzz::ExpectOnlyInputError("fuzz_patient_json",
                                    [&] { spine::ReadPatient(file.string()); });
  return 0;
}
