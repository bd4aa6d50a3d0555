#include "pipeline/score_step.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "core/error.h"
#include "core/output_dir.h"
#include "core/units.h"
#include "core/version.h"
#include "io/patient_json.h"
#include "io/score_report.h"
#include "io/tables.h"
#include "mesh/vertebra_template.h"
#include "metrics/curve_angles.h"
#include "rendering/snapshots.h"

namespace spine {
namespace {

// The IK frame scored against a film of `reference.side`: `frame` if
// given, else the converged frame whose bending amplitude toward that side
// (T1-L5 line against the patient's standing iliac-crest line, frontal
// projection) is closest to the film's measured amplitude.
// The trial is read one frame at a time (ForEachIkTrialPose).
ScorePoses SelectIkFrame(const std::string& trial_path, const ScorePoses& reference,
                         std::optional<int> frame) {
  ScorePoses out;
  out.kind = "ik-frame";
  out.side = reference.side;
  char text[200];
  if (frame) {
    IkTrialPosesInfo info;
    const IkPoseFrame f = FindSolvedIkFrame(trial_path, *frame, &info);
    out.frame = *frame;
    out.pose = f.pose;
    out.path = info.file;
    out.patient_id = info.patient_id;
    std::snprintf(text, sizeof text, "frame %d (t = %.3f s), given by --frame", *frame, f.time_s);
    out.frame_rule = text;
    return out;
  }
  if (reference.patient_dir.empty()) {
    throw InputError("--frame", "",
                     "missing: an IK prediction against " + reference.kind +
                         " needs --frame N (no bending film to match its amplitude to)");
  }
  const Patient patient = ReadPatient(reference.patient_dir);
  const Side side = reference.side == "left" ? Side::kLeft : Side::kRight;
  if (!patient.bending(side)) {
    throw InputError(reference.patient_dir, "bending." + reference.side,
                     "missing: no film amplitude to match an IK frame to (give --frame N)");
  }
  const double film_rad = patient.bending(side)->amplitude_rad;
  std::optional<IkPoseFrame> best;
  int solved = 0;
  double best_rad = 0.0;
  const IkTrialPosesInfo info = ForEachIkTrialPose(trial_path, [&](const IkPoseFrame& f) {
    if (!f.converged) return;
    ++solved;
    const double a = SideSign(side) * CalcBendingAmplitude(f.pose, patient.pelvis);
    if (!best || std::abs(a - film_rad) < std::abs(best_rad - film_rad)) {
      best = f;
      best_rad = a;
    }
  });
  out.path = info.file;
  out.patient_id = info.patient_id;
  if (!best) throw InputError(trial_path, "frames", "no frame of the trial was solved");
  out.frame = best->frame_number;
  out.pose = best->pose;
  std::snprintf(text, sizeof text,
                "frame %d (t = %.3f s): its amplitude %.2f deg toward the %s is the closest of "
                "%d solved frames to the film's %.2f deg (the film has no time stamp)",
                out.frame, best->time_s, units::RadToDeg(best_rad), reference.side.c_str(), solved,
                units::RadToDeg(film_rad));
  out.frame_rule = text;
  return out;
}

}  // namespace

ScoreTemplates MakeScoreTemplates(const ScoreStepOptions& options) {
  ScoreTemplates t;
  t.morphometry_path =
      options.morphometry_path.empty() ? DefaultMorphometryPath() : options.morphometry_path;
  const MorphometryTable morphometry = LoadMorphometryTable(t.morphometry_path);
  TemplateMeshOptions mesh_options;
  mesh_options.grid_spacing_m = options.mesh_spacing_m;
  for (Level v = 0; v < kNumVertebrae; ++v) {
    t.meshes_V[v] = GenerateVertebraTemplate(v, morphometry[v], mesh_options);
    t.com_V[v] = CalcMeshCentreOfMass_V(t.meshes_V[v]);
  }
  return t;
}

ScoreStepResult RunScoreStep(const std::string& prediction_path, const std::string& reference_path,
                             const ScoreStepOptions& options, const std::string& out_dir,
                             const OutputPolicy& policy) {
  return RunScoreStep(prediction_path, reference_path, options, MakeScoreTemplates(options),
                      out_dir, policy);
}

ScoreStepResult RunScoreStep(const std::string& prediction_path, const std::string& reference_path,
                             const ScoreStepOptions& options, const ScoreTemplates& templates,
                             const std::string& out_dir, const OutputPolicy& policy) {
  std::vector<std::string> inputs = {prediction_path, reference_path, templates.morphometry_path};
  // A reconstruction is read with its patient folder: never an output in it.
  if (std::filesystem::path(reference_path).extension() == ".csv")
    inputs.push_back(std::filesystem::path(reference_path).parent_path().parent_path().string());
  OutputDirectory out(out_dir, policy.WithInputs(inputs));
  ScoreStepResult step;
  if (IsIkResult(prediction_path)) {
    step.reference = ReadScorePoses(reference_path, options.side);
    step.prediction = SelectIkFrame(prediction_path, step.reference, options.ik_frame);
  } else {
    if (options.ik_frame) throw InputError("--frame", "", "only for an IK prediction (spine-ik)");
    step.prediction = ReadScorePoses(prediction_path, options.side);
    step.reference = ReadScorePoses(reference_path, step.prediction.side);
  }
  SpineScoreOptions score_options;
  score_options.point_to_surface = options.point_to_surface;
  step.score = ScoreSpinePose(step.prediction.pose, step.reference.pose, templates.meshes_V,
                              templates.com_V, score_options);
  if (step.score.status != ScoreStatus::kOk) return step;
  out.WriteFile("score.json", ScoreToJson(step.score, step.prediction, step.reference, Version()));
  out.WriteFile("vertebrae.csv", ScoreToCsv(step.score));
  out.WriteFile("table.md", ScoreToMarkdown(step.score, step.prediction, step.reference));
  if (options.snapshot) {
    for (const NamedFile& png :
         RenderPositionPlots(step.prediction.pose, step.reference.pose, "predicted", "reference")) {
      out.WriteFile(png.file_name, png.bytes);
    }
    for (const NamedFile& f :
         RenderScoreProfilePlots(step.score, ", " + step.prediction.side + " film"))
      out.WriteFile(f.file_name, f.bytes);
  }
  out.Commit();
  return step;
}

}  // namespace spine
