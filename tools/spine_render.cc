// spine-render RESULT_JSON --view coronal|sagittal|axial|perspective --out FILE.png
// Renders the bent spine of a spine-bend result with the standing spine
// overlaid, headless (OSMesa), to a PNG written whole or not at all.
#include <CLI/CLI.hpp>

#include <iostream>

#include "core/version.h"
#include "io/bend_result_poses.h"
#include "io/tables.h"
#include "rendering/offscreen_renderer.h"
#include "rendering/png_writer.h"
#include "rendering/spine_scene.h"
#include "tool_common.h"

int main(int argc, char** argv) {
  CLI::App app{
      "Render the bent spine of a spine-bend result (result.json and poses.csv beside it) "
      "with the standing spine overlaid, as a PNG. Headless: needs no display."};
  app.set_version_flag("--version", spine::Version());
  std::string result_path, view_name = "coronal", out_path;
  int width_px = 768, height_px = 1024;
  bool no_labels = false;
  app.add_option("result", result_path, "result.json written by spine-bend")->required();
  app.add_option("--view", view_name, "View (docs/rendering.md)")
      ->check(CLI::IsMember({"coronal", "sagittal", "axial", "perspective"}))
      ->capture_default_str();
  app.add_option("--out", out_path, "PNG file to write (whole or not at all)")->required();
  app.add_option("--width", width_px, "Image width, px")
      ->check(CLI::Range(16, 4096))
      ->capture_default_str();
  app.add_option("--height", height_px, "Image height, px")
      ->check(CLI::Range(16, 4096))
      ->capture_default_str();
  app.add_flag("--no-labels", no_labels, "Do not write the vertebra names");
  if (const auto exit_code = spine::tools::ParseCommandLine(app, argc, argv)) return *exit_code;
  return spine::tools::RunTool("spine-render", [&]() {
    const spine::BendResultPoses poses = spine::ReadBendResultPoses(result_path);
    const spine::ViewKind view = *spine::ParseView(view_name);
    spine::SpineSceneInput input;
    input.pose = poses.bent;
    input.overlay_pose = poses.standing;
    spine::SpineSceneOptions scene_options;
    // Labels would pile up on one another seen from above.
    scene_options.primary.labels = !no_labels && view != spine::ViewKind::kAxial;
    const spine::Scene scene = spine::BuildSpineScene(
        input, spine::LoadMorphometryTable(spine::DefaultMorphometryPath()), scene_options);
    spine::RenderOptions options;
    options.view.kind = view;
    options.view.width_px = width_px;
    options.view.height_px = height_px;
    const spine::RenderResult render = spine::RenderScene(scene, options);
    if (!render.ok()) {
      std::cerr << "spine-render: failed: " << render.message << "\n";
      return spine::tools::kExitFailure;
    }
    spine::WritePng(render.image, out_path);
    std::cerr << "spine-render: " << poses.patient_id << " " << poses.side << ": " << render.message
              << " -> " << out_path << "\n";
    return spine::tools::kExitOk;
  });
}
