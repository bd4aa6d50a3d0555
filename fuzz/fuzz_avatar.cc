// avatar.json (io/avatar_file.h ReadAvatarFile) on arbitrary bytes.
#include "fuzz_support.h"
#include "io/avatar_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path file = spine::fuzz::ScratchDir() / "avatar.json";
  spine::fuzz::WriteInput(file, data, size);
  spine::fuzz::ExpectOnlyInputError("fuzz_avatar", [&] { spine::ReadAvatarFile(file.string()); });
  return 0;
}
