#include "pipeline/render_step.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <stdexcept>

#include "anatomy/vertebral_frame.h"
#include "core/error.h"
#include "core/output_dir.h"
#include "core/units.h"
#include "io/avatar_file.h"
#include "io/bend_result_poses.h"
#include "io/internal/json_reader.h"
#include "io/patient_json.h"
#include "io/score_report.h"
#include "io/tables.h"
#include "mesh/mesh_io.h"
#include "metrics/curve_angles.h"
#include "rendering/png_writer.h"
#include "rendering/snapshots.h"
#include "rendering/spine_scene.h"

namespace spine {
namespace {

namespace fs = std::filesystem;

/// Meshes written by spine-avatar are in millimetres.
constexpr double kAvatarMeshUnit_m = 1e-3;
/// Most frames a filmstrip holds: beyond, each frame is too narrow to read.
constexpr int kMaxFilmstripFrames = 16;
constexpr int kMaxSequenceFrames = 1000;
constexpr int kMinImageSide_px = 16;
constexpr int kMaxImageSide_px = 4096;

// A result file as read: its path, document and format ("" if it names
// none).
struct ResultFile {
  fs::path file;
  nlohmann::json doc;
  std::string format;
};

ResultFile ResolveResult(const std::string& path) {
  const fs::path p(path);
  std::vector<fs::path> candidates;
  if (fs::is_directory(p)) {
    for (const char* name : {"result.json", "score.json"}) candidates.push_back(p / name);
  } else {
    candidates.push_back(p);
  }
  for (const fs::path& file : candidates) {
    if (!fs::is_regular_file(file)) continue;
    fs::path f = file;
    // avatar.json is the avatar; its result.json sits beside it.
    if (f.filename() == "avatar.json") f = f.parent_path() / "result.json";
    ResultFile r{f, ParseJsonFile(f.string()), ""};
    if (r.doc.is_object() && r.doc.contains("format") && r.doc["format"].is_string())
      r.format = r.doc["format"].get<std::string>();
    return r;
  }
  throw InputError(path, "", "not a result: no result.json or score.json in it");
}

// `extent`: none frames the scene automatically.
RenderResult Render(const Scene& scene, const RenderStepOptions& o, int width_px,
                    const std::optional<ViewExtent>& extent = std::nullopt) {
  RenderOptions render_options;
  render_options.view.kind = o.view;
  render_options.view.width_px = width_px;
  render_options.view.height_px = o.height_px;
  render_options.view.extent = extent;
  return RenderScene(scene, render_options);
}

SpineSceneOptions SceneOptions(const RenderStepOptions& o) {
  SpineSceneOptions scene_options;
  scene_options.primary.labels = o.labels && o.view != ViewKind::kAxial;
  return scene_options;
}

// The solved frames to draw of the spine-ik output `result_path` (read one
// frame at a time: twice for a filmstrip, to count the solved frames
// first), and the frame rule.
std::vector<IkPoseFrame> PickIkFrames(const std::string& result_path, const Patient& patient,
                                      const RenderStepOptions& o, IkTrialPosesInfo* info,
                                      std::string* rule) {
  if (o.filmstrip_frames > 1) {
    int solved = 0;
    *info = ForEachIkTrialPose(result_path, [&](const IkPoseFrame& f) { solved += f.converged; });
    if (solved == 0) throw InputError(info->file, "status", "no frame of the trial was solved");
    const int n = std::min(o.filmstrip_frames, solved);
    const std::vector<long> ranks = EvenlySpaced(solved, n);  // among the solved frames
    std::vector<IkPoseFrame> picked;
    long rank = 0;
    size_t next = 0;
    ForEachIkTrialPose(result_path, [&](const IkPoseFrame& f) {
      if (!f.converged) return;
      for (; next < ranks.size() && ranks[next] == rank; ++next) picked.push_back(f);
      ++rank;
    });
    *rule = std::to_string(n) + " solved frames evenly spaced over the trial";
    return picked;
  }
  if (o.frame) {
    const IkPoseFrame f = FindSolvedIkFrame(result_path, *o.frame, info);
    *rule = "frame " + std::to_string(*o.frame) + ", given by --frame";
    return {f};
  }
  std::optional<IkPoseFrame> best;
  double best_rad = -1.0;
  *info = ForEachIkTrialPose(result_path, [&](const IkPoseFrame& f) {
    if (!f.converged) return;
    const double a = std::abs(CalcBendingAmplitude(f.pose, patient.pelvis));
    if (a > best_rad) {
      best_rad = a;
      best = f;
    }
  });
  if (!best) throw InputError(info->file, "status", "no frame of the trial was solved");
  char text[120];
  std::snprintf(text, sizeof text, "frame %d, the largest bending amplitude (%.1f deg)",
                best->frame_number, units::RadToDeg(best_rad));
  *rule = text;
  return {*best};
}

}  // namespace

bool RenderStepOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  for (int side : {width_px, height_px}) {
    if (side < kMinImageSide_px || side > kMaxImageSide_px)
      return fail("image sides must be 16..4096 px, got " + std::to_string(side));
  }
  if (filmstrip_frames < 0 || filmstrip_frames > kMaxFilmstripFrames)
    return fail("a filmstrip holds 2..16 frames, got " + std::to_string(filmstrip_frames));
  if (filmstrip_frames > 1 && width_px / filmstrip_frames < kMinImageSide_px)
    return fail("filmstrip frames would be narrower than 16 px");
  if (sequence_frames < 0 || sequence_frames > kMaxSequenceFrames)
    return fail("a sequence holds 2..1000 frames, got " + std::to_string(sequence_frames));
  if (sequence_frames > 0 && filmstrip_frames > 0)
    return fail("a filmstrip or a sequence, not both");
  return true;
}

RenderStepResult RunRenderStep(const std::string& result_path, const RenderStepOptions& o,
                               const std::string& out_png, const OutputPolicy& policy) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument("RenderStepOptions: " + error);
  const ResultFile result = ResolveResult(result_path);
  const fs::path& file = result.file;
  const std::string& format = result.format;
  const std::string morphometry_path = DefaultMorphometryPath();
  const MorphometryTable morphometry = LoadMorphometryTable(morphometry_path);
  // The vertebrae drawn (made only for the results that draw a spine).
  const auto templates_for = [&]() {
    return o.anatomical_meshes ? MakeAnatomicalMeshes(morphometry, std::nullopt).vertebrae_V
                               : VertebraTemplates();
  };
  RenderStepResult step;
  std::vector<std::string> inputs = {result_path, morphometry_path};
  if (format == "libspine-bend-result") {
    const BendResultPoses poses = ReadBendResultPoses(file.string());
    step.kind = "bend-result";
    step.patient_id = poses.patient_id;
    step.description = poses.side + " bend over the standing spine";
    inputs.push_back(poses.poses_csv_path);
    const std::string target = CheckOutputFile(out_png, policy.WithInputs(inputs));
    // The scene of spine-bend --snapshot: title, legend, construction lines.
    BendSnapshotScene scene;
    scene.patient_id = poses.patient_id;
    scene.side = poses.side;
    scene.standing = poses.standing;
    scene.bent = poses.bent;
    scene.pelvis = poses.pelvis;
    scene.amplitude_rad = poses.amplitude_rad;
    scene.target_amplitude_rad = poses.target_amplitude_rad;
    scene.standing_amplitude_rad = poses.standing_amplitude_rad;
    scene.segments = poses.segments;
    scene.bent_ferguson_rad = poses.bent_ferguson_rad;
    BendSnapshotOptions snapshot;
    snapshot.anatomical_meshes = o.anatomical_meshes;
    snapshot.views = {o.view};
    snapshot.labels = SceneOptions(o).primary.labels;
    snapshot.width_px = o.width_px;
    snapshot.height_px = o.height_px;
    if (!snapshot.IsValid(&error)) throw std::invalid_argument("a bending snapshot: " + error);
    try {
      step.render.image = RenderBendSnapshotImages(scene, morphometry, snapshot).front();
      step.render.status = RenderStatus::kOk;
    } catch (const InputError&) {
      throw;
    } catch (const std::runtime_error& e) {  // the render failed
      step.render.status = RenderStatus::kNoContext;
      step.render.message = e.what();
      return step;
    }
    WritePng(step.render.image, target);
    return step;
  }
  if (format == "libspine-ik-result") {
    // The patient the avatar was built on: its standing spine is drawn
    // under each frame (the IK result names the avatar it drove).
    const JsonReader rd(file.string());
    const std::string avatar_file =
        (file.parent_path() / rd.String(rd.Child(result.doc, "avatar", ""), "avatar")).string();
    const AvatarFile avatar = ReadAvatarFile(avatar_file);
    const Patient patient = ReadPatient(avatar.patient_path);
    const std::string poses_csv = (file.parent_path() / "poses.csv").string();
    inputs.insert(inputs.end(), {poses_csv, avatar_file, avatar.patient_path});
    const bool sequence = o.sequence_frames > 1;
    std::optional<OutputDirectory> folder;
    std::string target;
    if (sequence) {
      folder.emplace(out_png, policy.WithInputs(inputs));
    } else {
      target = CheckOutputFile(out_png, policy.WithInputs(inputs));
    }
    IkTrialPosesInfo trial;
    RenderStepOptions picked = o;
    if (sequence) picked.filmstrip_frames = o.sequence_frames;
    const std::vector<IkPoseFrame> frames =
        PickIkFrames(file.string(), patient, picked, &trial, &step.description);
    step.kind = sequence ? "ik-sequence" : frames.size() > 1 ? "ik-filmstrip" : "ik-frame";
    step.patient_id = trial.patient_id;
    SpinePose standing;
    for (Level v = 0; v < kNumVertebrae; ++v)
      standing.X_G_V[v] = CalcVertebralFrame(patient.vertebrae[v]);
    std::vector<TrialFrame> trial_frames;
    for (const IkPoseFrame& f : frames) trial_frames.push_back({f.frame_number, f.time_s, f.pose});
    TrialFramesOptions frame_options;
    frame_options.view = o.view;
    frame_options.width_px =
        frames.size() > 1 && !sequence ? o.width_px / static_cast<int>(frames.size()) : o.width_px;
    frame_options.height_px = o.height_px;
    frame_options.labels = SceneOptions(o).primary.labels;
    frame_options.anatomical_meshes = o.anatomical_meshes;
    std::vector<RgbaImage> images;
    step.render = RenderTrialFrames(trial_frames, standing, morphometry, frame_options,
                                    [&](size_t k, const RgbaImage& image) {
                                      if (sequence) {
                                        char name[32];
                                        std::snprintf(name, sizeof name, "frame_%04zu.png", k + 1);
                                        folder->WriteFile(name, EncodePng(image));
                                      } else {
                                        images.push_back(image);
                                      }
                                    });
    if (!step.render.ok()) return step;
    if (sequence) {
      folder->Commit();
      return step;
    }
    step.render.image = TileSideBySide(images);
    WritePng(step.render.image, target);
    return step;
  }
  if (format == "libspine-avatar-result") {
    const fs::path folder = file.parent_path();
    const AvatarFile avatar = ReadAvatarFile((folder / "avatar.json").string());
    step.kind = "avatar";
    step.patient_id = avatar.patient_id;
    step.description = "patient-specific vertebra meshes and the pose-corrected skin, frame G";
    const std::string target = CheckOutputFile(out_png, policy.WithInputs(inputs));
    Scene scene;
    for (Level v = 0; v < kNumVertebrae; ++v) {
      const TriangleMesh mesh =
          ReadMesh((folder / "meshes" / (LevelName(v) + ".stl")).string(), kAvatarMeshUnit_m);
      scene.meshes.push_back(
          {LevelName(v), mesh.vertices_m, mesh.faces, colours::kBone, Shading::kFlat, true});
    }
    const TriangleMesh skin = ReadMesh((folder / "skin_G.ply").string(), kAvatarMeshUnit_m);
    scene.meshes.push_back(
        {"skin", skin.vertices_m, skin.faces, colours::kSkin, Shading::kSmooth, true});
    step.render = Render(scene, o, o.width_px);
    if (step.render.ok()) WritePng(step.render.image, target);
    return step;
  }
  if (format == "libspine-score") {
    const nlohmann::json& doc = result.doc;
    const JsonReader rd(file.string());
    using nlohmann::json;
    const json& prediction = rd.Object(rd.Child(doc, "prediction", ""), "prediction");
    const json& reference = rd.Object(rd.Child(doc, "reference", ""), "reference");
    const std::string side = rd.String(rd.Child(reference, "side", "reference"), "reference.side");
    // Paths in score.json are relative to its folder (docs/outputs.md).
    auto resolve = [&](const json& node, const std::string& at) {
      const fs::path p(rd.String(rd.Child(node, "path", at), at + ".path"));
      return (p.is_absolute() ? p : file.parent_path() / p).lexically_normal().string();
    };
    const std::string prediction_path = resolve(prediction, "prediction");
    const std::string reference_path = resolve(reference, "reference");
    step.kind = "score";
    step.patient_id =
        rd.String(rd.Child(prediction, "patient_id", "prediction"), "prediction.patient_id");
    SpinePose predicted;
    if (prediction.contains("frame") && prediction["frame"].is_number_integer()) {
      // An IK frame: poses.csv of the spine-ik output.
      const int frame = prediction["frame"].get<int>();
      std::optional<SpinePose> pose;
      ForEachIkTrialPose(fs::path(prediction_path).parent_path().string(),
                         [&](const IkPoseFrame& f) {
                           if (!pose && f.frame_number == frame) pose = f.pose;
                         });
      if (!pose)
        throw InputError(file.string(), "prediction.frame", "no frame " + std::to_string(frame));
      predicted = *pose;
    } else {
      predicted = ReadScorePoses(prediction_path, side).pose;
    }
    const ScorePoses ref = ReadScorePoses(reference_path, side);
    inputs.insert(inputs.end(), {prediction_path, reference_path});
    const std::string target = CheckOutputFile(out_png, policy.WithInputs(inputs));
    step.description = "predicted (bone) over reference (blue), " + side + " film";
    SpineSceneInput input;
    input.pose = predicted;
    input.overlay_pose = ref.pose;
    step.render = Render(BuildSpineScene(input, morphometry, SceneOptions(o), templates_for()), o,
                         o.width_px);
    if (step.render.ok()) WritePng(step.render.image, target);
    return step;
  }
  throw InputError(file.string(), "format",
                   "'" + format +
                       "' is not drawn by spine-render (it draws spine-bend, spine-ik, "
                       "spine-avatar and spine-score outputs)");
}

}  // namespace spine
