// Mesh files through assimp as libspine calls it (mesh/mesh_io.h ReadMesh),
// written as mesh.LIBSPINE_FUZZ_MESH_EXTENSION (the extension is part of
// assimp's format detection). A mesh it returns must be valid: faces index
// existing vertices, coordinates finite, at least one face.
#include <string>

#include "fuzz_support.h"
#include "mesh/mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path file =
      spine::fuzz::ScratchDir() / ("mesh." LIBSPINE_FUZZ_MESH_EXTENSION);
  spine::fuzz::WriteInput(file, data, size);
  spine::fuzz::ExpectOnlyInputError(LIBSPINE_FUZZ_HARNESS, [&] {
    constexpr double kFileUnit_m = 1e-3;  // millimetres, as CT meshes
    const spine::TriangleMesh mesh = spine::ReadMesh(file.string(), kFileUnit_m);
    std::string error;
    if (!mesh.IsValid(&error)) spine::fuzz::Fail(LIBSPINE_FUZZ_HARNESS, "invalid mesh: " + error);
    if (mesh.NumFaces() == 0) spine::fuzz::Fail(LIBSPINE_FUZZ_HARNESS, "a mesh without faces");
  });
  return 0;
}
