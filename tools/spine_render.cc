// spine-render RESULT --view coronal|sagittal|axial|perspective --out FILE.png
//   [--frame N | --filmstrip N | --sequence N]
// Draws a saved result (spine-bend, spine-ik, spine-avatar or spine-score
// output) headless (OSMesa), to a PNG written whole or not at all.
#include <CLI/CLI.hpp>

#include <iostream>

#include "core/version.h"
#include "pipeline/render_step.h"
#include "tool_common.h"

int main(int argc, char** argv) {
  CLI::App app{
      "Draw a saved result as a PNG: a spine-bend result (bent over standing), a spine-ik output "
      "(one frame, or a filmstrip), a spine-avatar output (vertebra meshes and skin) or a "
      "spine-score output (predicted over reference). Headless: needs no display."};
  std::string result_path, view_name = "coronal", out_path;
  spine::RenderStepOptions options;
  bool no_labels = false;
  app.add_option("result", result_path,
                 "Output folder of spine-bend, spine-ik, spine-avatar or spine-score (or its "
                 "result.json / score.json)")
      ->required();
  app.add_option("--frame", options.frame,
                 "spine-ik output: the trial frame number to draw (default: the frame of largest "
                 "bending amplitude)");
  CLI::Option* filmstrip =
      app.add_option("--filmstrip", options.filmstrip_frames,
                     "spine-ik output: N solved frames evenly spaced over the trial, side by side")
          ->check(CLI::Range(2, 16));
  app.add_option("--sequence", options.sequence_frames,
                 "spine-ik output: N solved frames evenly spaced over the trial as numbered PNGs "
                 "(frame_0001.png ...) in the folder --out, one scale for all (an animation)")
      ->check(CLI::Range(2, 1000))
      ->excludes(filmstrip);
  app.add_option("--view", view_name, "View (docs/rendering.md)")
      ->check(CLI::IsMember({"coronal", "sagittal", "axial", "perspective"}))
      ->capture_default_str();
  app.add_option("--out", out_path,
                 "PNG file to write (whole or not at all); with --sequence, the folder")
      ->required();
  app.add_option("--width", options.width_px, "Image width, px")
      ->check(CLI::Range(16, 4096))
      ->capture_default_str();
  app.add_option("--height", options.height_px, "Image height, px")
      ->check(CLI::Range(16, 4096))
      ->capture_default_str();
  app.add_flag("--no-labels", no_labels, "Do not write the vertebra names");
  bool proxies = false;
  app.add_flag("--proxies", proxies,
               "Draw each vertebra as a cylinder and a box instead of its template mesh");
  spine::OutputPolicy policy;
  policy.tool = "spine-render";
  spine::tools::AddOverwriteFlag(app, &policy.overwrite);
  if (const auto exit_code = spine::tools::ParseCommandLine(app, argc, argv)) return *exit_code;
  return spine::tools::RunTool("spine-render", [&]() {
    options.view = *spine::ParseView(view_name);
    options.anatomical_meshes = !proxies;
    options.labels = !no_labels;
    const spine::RenderStepResult step =
        spine::RunRenderStep(result_path, options, out_path, policy);
    if (!step.render.ok()) {
      std::cerr << "spine-render: failed: " << step.render.message << "\n";
      return spine::tools::kExitFailure;
    }
    std::cerr << "spine-render: " << step.patient_id << " (" << step.kind
              << "): " << step.description << " -> " << out_path << "\n";
    return spine::tools::kExitOk;
  });
}
