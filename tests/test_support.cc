#include "test_support.h"

#include <filesystem>
#include <random>

#include "io/tables.h"

namespace spine::testing {

const StiffnessTable& Table1() {
  static const StiffnessTable table = LoadStiffnessTable(DefaultStiffnessTablePath());
  return table;
}

const MorphometryTable& Morphometry() {
  static const MorphometryTable table = LoadMorphometryTable(DefaultMorphometryPath());
  return table;
}

std::string SourceDir() { return LIBSPINE_SOURCE_DIR; }

std::string ExamplePatientDir() { return SourceDir() + "/share/examples/example01"; }

Patient StraightSpine() {
  ParametricSpineSpec spec;
  spec.id = "straight";
  return GenerateParametricSpine(spec, Morphometry());
}

std::string MakeTempDir(const std::string& stem) {
  std::mt19937_64 rng(std::random_device{}());
  const auto dir = std::filesystem::temp_directory_path() /
                   ("libspine-" + stem + "-" + std::to_string(rng() % 1000000000));
  std::filesystem::create_directories(dir);
  return dir.string();
}

}  // namespace spine::testing
