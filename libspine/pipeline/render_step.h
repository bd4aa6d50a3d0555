#pragma once
// The render step: a spine-bend result's bent spine with the standing spine
// overlaid, rendered headless to a PNG file written whole or not at all.
// spine-render calls it.

#include <string>

#include "core/output_policy.h"
#include "io/bend_result_poses.h"
#include "rendering/camera.h"
#include "rendering/offscreen_renderer.h"

namespace spine {

struct RenderStepOptions {
  ViewKind view = ViewKind::kCoronal;
  int width_px = 768;
  int height_px = 1024;
  bool labels = true;  ///< vertebra names (never in the axial view, where they pile up)
};

struct RenderStepResult {
  BendResultPoses poses;
  RenderResult render;  ///< nothing is written unless render.ok()
};

/// Reads RESULT_JSON and poses.csv beside it, checks `out_png` against
/// `policy` (both files and the morphometry table are inputs), renders and
/// writes the PNG. @throws InputError naming the file, field and value of
/// bad input, or why `out_png` may not be written.
RenderStepResult RunRenderStep(const std::string& result_json_path,
                               const RenderStepOptions& options, const std::string& out_png,
                               const OutputPolicy& policy);

}  // namespace spine
