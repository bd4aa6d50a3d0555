// spine-render RESULT_JSON --view coronal|sagittal|axial|perspective --out FILE.png
// Renders the bent spine of a spine-bend result with the standing spine
// overlaid, headless (OSMesa), to a PNG written whole or not at all.
#include <CLI/CLI.hpp>

#include <iostream>

#include "core/version.h"
#include "pipeline/render_step.h"
#include "tool_common.h"

int main(int argc, char** argv) {
  CLI::App app{
      "Render the bent spine of a spine-bend result (result.json and poses.csv beside it) "
      "with the standing spine overlaid, as a PNG. Headless: needs no display."};
  std::string result_path, view_name = "coronal", out_path;
  spine::RenderStepOptions options;
  bool no_labels = false;
  app.add_option("result", result_path, "result.json written by spine-bend")->required();
  app.add_option("--view", view_name, "View (docs/rendering.md)")
      ->check(CLI::IsMember({"coronal", "sagittal", "axial", "perspective"}))
      ->capture_default_str();
  app.add_option("--out", out_path, "PNG file to write (whole or not at all)")->required();
  app.add_option("--width", options.width_px, "Image width, px")
      ->check(CLI::Range(16, 4096))
      ->capture_default_str();
  app.add_option("--height", options.height_px, "Image height, px")
      ->check(CLI::Range(16, 4096))
      ->capture_default_str();
  app.add_flag("--no-labels", no_labels, "Do not write the vertebra names");
  spine::OutputPolicy policy;
  policy.tool = "spine-render";
  spine::tools::AddOverwriteFlag(app, &policy.overwrite);
  if (const auto exit_code = spine::tools::ParseCommandLine(app, argc, argv)) return *exit_code;
  return spine::tools::RunTool("spine-render", [&]() {
    options.view = *spine::ParseView(view_name);
    options.labels = !no_labels;
    const spine::RenderStepResult step =
        spine::RunRenderStep(result_path, options, out_path, policy);
    if (!step.render.ok()) {
      std::cerr << "spine-render: failed: " << step.render.message << "\n";
      return spine::tools::kExitFailure;
    }
    std::cerr << "spine-render: " << step.poses.patient_id << " " << step.poses.side << ": "
              << step.render.message << " -> " << out_path << "\n";
    return spine::tools::kExitOk;
  });
}
