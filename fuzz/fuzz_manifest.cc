// Batch manifests (pipeline/manifest.h ReadManifest) on arbitrary bytes,
// then sharded in two.
#include "fuzz_support.h"
#include "pipeline/manifest.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path file = spine::fuzz::ScratchDir() / "manifest.csv";
  spine::fuzz::WriteInput(file, data, size);
  spine::fuzz::ExpectOnlyInputError("fuzz_manifest", [&] {
    const spine::Manifest m = spine::ReadManifest(file.string());
    const size_t shards = spine::ShardEntries(m, 0, 2).size() + spine::ShardEntries(m, 1, 2).size();
    if (shards != m.entries.size()) spine::fuzz::Fail("fuzz_manifest", "shards lose entries");
  });
  return 0;
}
