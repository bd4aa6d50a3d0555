#include "pipeline/render_step.h"

#include "io/tables.h"
#include "rendering/png_writer.h"
#include "rendering/spine_scene.h"

namespace spine {

RenderStepResult RunRenderStep(const std::string& result_json_path,
                               const RenderStepOptions& options, const std::string& out_png,
                               const OutputPolicy& policy) {
  RenderStepResult step;
  step.poses = ReadBendResultPoses(result_json_path);
  const std::string morphometry_path = DefaultMorphometryPath();
  const std::string target = CheckOutputFile(
      out_png, policy.WithInputs({result_json_path, step.poses.poses_csv_path, morphometry_path}));
  SpineSceneInput input;
  input.pose = step.poses.bent;
  input.overlay_pose = step.poses.standing;
  SpineSceneOptions scene_options;
  scene_options.primary.labels = options.labels && options.view != ViewKind::kAxial;
  const Scene scene = BuildSpineScene(input, LoadMorphometryTable(morphometry_path), scene_options);
  RenderOptions render_options;
  render_options.view.kind = options.view;
  render_options.view.width_px = options.width_px;
  render_options.view.height_px = options.height_px;
  step.render = RenderScene(scene, render_options);
  if (step.render.ok()) WritePng(step.render.image, target);
  return step;
}

}  // namespace spine
