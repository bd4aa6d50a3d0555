#pragma once
// Shared fixtures of the tests: tables, example and synthetic patients.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "anatomy/morphometry.h"
#include "anatomy/parametric_spine.h"
#include "anatomy/patient.h"
#include "discovery/cohort_fit.h"
#include "ik/avatar_model.h"
#include "ik/avatar_stiffness.h"
#include "ik/ik_frame.h"
#include "model/stiffness_matrix.h"
#include "phantom/phantom_patient.h"

namespace spine::testing {

const StiffnessTable& Table1();
const MorphometryTable& Morphometry();
std::string SourceDir();
/// share/examples/example01 (the bundled example patient folder).
std::string ExamplePatientDir();
/// The bundled example patient, read once.
const Patient& ExamplePatient();
/// The avatar's joint stiffness (2023 paper, Table 1), read once.
const AvatarStiffnessTable& AvatarTable();
/// A pose away from the avatar's reference: every joint rotated (up to ~3
/// degrees) and translated (up to ~0.5 mm), a 15-degree left bend, the
/// pelvis moved.
AvatarPose KnownAvatarPose(const AvatarModel& model);
/// The model's markers at `pose` (m, G), plus Gaussian noise of SD
/// noise_sd_m per axis when positive (seeded, reproducible).
MarkerFrame MarkersAt(const AvatarModel& model, const AvatarPose& pose, double noise_sd_m = 0.0,
                      unsigned seed = 7);
/// The largest distance between the vertebral body origins of a and b, m.
double MaxVertebraPositionError(const AvatarBodyFrames& a, const AvatarBodyFrames& b);
/// A straight, symmetric spine (no curves, no sagittal profile).
Patient StraightSpine();

/// Phantoms of `seeds` with `effects` hidden at the phantom's default sizes
/// times scales[i], with their radiograph markers and models (Table 1, the
/// default morphometry).
struct PhantomCohort {
  std::vector<Phantom> phantoms;
  std::vector<SpineModel> models;
  /// Each member with a builder of its model (for its own search).
  std::vector<CohortMember> Members() const;
};
PhantomCohort MakePhantomCohort(const std::vector<uint64_t>& seeds,
                                const std::vector<std::vector<HiddenEffect>>& effects,
                                const std::vector<double>& scales);
/// Count, mean and sample SD of a stream of values (cohort statistics).
class RunningStat {
 public:
  void Add(double v) {
    sum_ += v;
    sum2_ += v * v;
    ++n_;
  }
  int count() const { return n_; }
  double Mean() const { return n_ ? sum_ / n_ : 0.0; }
  double Sd() const {
    return n_ > 1 ? std::sqrt(std::max(0.0, (sum2_ - sum_ * sum_ / n_) / (n_ - 1))) : 0.0;
  }

 private:
  double sum_ = 0.0, sum2_ = 0.0;
  int n_ = 0;
};

/// A tool's exit code and what it wrote to stderr.
struct ToolRun {
  int exit_code;
  std::string stderr_text;
};

/// Runs `tool args` in the folder `dir` (a shell command line: quote what
/// needs it), stdout discarded; its exit code and stderr.
ToolRun RunToolIn(const std::string& dir, const std::string& tool, const std::string& args);

/// The whole file's bytes ("" if it cannot be opened).
std::string Slurp(const std::filesystem::path& path);

/// What `sha256sum` prints for `path` (64 hex digits): a digest computed
/// outside libspine, to check the provenance against.
std::string Sha256sumOf(const std::string& path);

/// Reads every .csv file under `root` with the project's own reader
/// (ReadCsv: every row as many cells as the header, quotes closed) and
/// returns how many were read; a file it cannot read fails the test with its
/// message. The CSVs libspine writes must read back with its reader.
int ExpectEveryCsvReadsBack(const std::string& root);

/// A fresh temporary folder, removed by the caller.
std::string MakeTempDir(const std::string& stem);

}  // namespace spine::testing
