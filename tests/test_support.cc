#include "test_support.h"

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

#include "core/csv.h"
#include "core/error.h"
#include "core/rotation.h"
#include "io/patient_json.h"
#include "io/tables.h"
#include "phantom/marker_trial.h"
#include "testing/synthetic_motion.h"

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

const Patient& ExamplePatient() {
  static const Patient patient = ReadPatient(ExamplePatientDir());
  return patient;
}

const AvatarStiffnessTable& AvatarTable() {
  static const AvatarStiffnessTable table = LoadAvatarStiffnessTable(DefaultAvatarStiffnessPath());
  return table;
}

MarkerFrame MarkersAt(const AvatarModel& model, const AvatarPose& pose, double noise_sd_m,
                      unsigned seed) {
  MarkerFrame frame = model.CalcMarkerPositions(model.CalcBodyFrames(pose));
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_sd_m > 0.0 ? noise_sd_m : 1.0);
  if (noise_sd_m > 0.0) {
    for (auto& p : frame) p += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  }
  return frame;
}

double MaxVertebraPositionError(const AvatarBodyFrames& a, const AvatarBodyFrames& b) {
  double worst = 0.0;
  for (int v = 0; v < kNumVertebrae; ++v)
    worst = std::max(worst, (a[v].translation() - b[v].translation()).norm());
  return worst;
}

AvatarPose KnownAvatarPose(const AvatarModel& model) {
  AvatarPose pose = LateralBendingPose(model, 0.26);
  for (int j = 0; j < kNumAvatarJoints; ++j) {
    pose.r_F_rad[j] += Eigen::Vector3d(0.02 * std::sin(1.3 * j), 0.03 * std::cos(0.7 * j),
                                       -0.025 * std::sin(2.1 * j + 0.4));
    pose.d_F_m[j] = Eigen::Vector3d(0.5e-3 * std::cos(j), -0.3e-3 * std::sin(3.0 * j),
                                    0.2e-3 * std::cos(2.0 * j));
  }
  pose.X_G_P.linear() = ExpSO3(Eigen::Vector3d(0.05, -0.08, 0.2)) * pose.X_G_P.linear();
  pose.X_G_P.translation() += Eigen::Vector3d(0.02, -0.015, 0.01);
  return pose;
}

Patient StraightSpine() {
  ParametricSpineSpec spec;
  spec.id = "straight";
  return GenerateParametricSpine(spec, Morphometry());
}

std::string Slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

ToolRun RunToolIn(const std::string& dir, const std::string& tool, const std::string& args) {
  const std::string err = dir + "/stderr.txt";
  const std::string cmd =
      "cd '" + dir + "' && " + tool + " " + args + " 2> '" + err + "' > /dev/null";
  const int status = std::system(cmd.c_str());
  return {WEXITSTATUS(status), Slurp(err)};
}

std::string Sha256sumOf(const std::string& path) {
  FILE* pipe = ::popen(("sha256sum '" + path + "'").c_str(), "r");
  if (pipe == nullptr) return "";
  char digest[65] = {};
  const std::size_t read = std::fread(digest, 1, 64, pipe);
  ::pclose(pipe);
  return read == 64 ? std::string(digest) : std::string();
}

int ExpectEveryCsvReadsBack(const std::string& root) {
  int read = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(root)) {
    if (!e.is_regular_file() || e.path().extension() != ".csv") continue;
    try {
      const CsvTable table = ReadCsv(e.path().string());
      EXPECT_FALSE(table.header.empty()) << e.path();
      ++read;
    } catch (const InputError& error) {
      ADD_FAILURE() << "written CSV does not read back: " << error.what();
    }
  }
  return read;
}

std::string MakeTempDir(const std::string& stem) {
  std::mt19937_64 rng(std::random_device{}());
  const auto dir = std::filesystem::temp_directory_path() /
                   ("libspine-" + stem + "-" + std::to_string(rng() % 1000000000));
  std::filesystem::create_directories(dir);
  return dir.string();
}

std::vector<CohortMember> PhantomCohort::Members() const {
  std::vector<CohortMember> m;
  const ModelBuilder build = [](const Patient& p, const ModelOptions& mo) {
    return BuildSpineModel(p, Table1(), Morphometry(), mo);
  };
  for (size_t i = 0; i < phantoms.size(); ++i)
    m.push_back({&models[i], &phantoms[i].patient, build});
  return m;
}

PhantomCohort MakePhantomCohort(const std::vector<uint64_t>& seeds,
                                const std::vector<std::vector<HiddenEffect>>& effects,
                                const std::vector<double>& scales) {
  PhantomCohort c;
  c.phantoms.reserve(seeds.size());
  c.models.reserve(seeds.size());
  for (size_t i = 0; i < seeds.size(); ++i) {
    PhantomOptions o;
    o.seed = seeds[i];
    o.effects = effects[i];
    o = ScaleHiddenEffectSizes(o, scales[i]);
    c.phantoms.push_back(MakePhantom(o, Table1(), Morphometry()));
    AddRadiographMarkers(Morphometry(), &c.phantoms.back());
    c.models.push_back(BuildSpineModel(c.phantoms.back().patient, Table1(), Morphometry()));
  }
  return c;
}

}  // namespace spine::testing
