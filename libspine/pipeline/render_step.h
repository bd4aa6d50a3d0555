#pragma once
// The render step: any saved result drawn headless to a PNG file written
// whole or not at all (docs/rendering.md). spine-render calls it.
//  - a spine-bend result: the bent spine over the standing one;
//  - a spine-ik output: one frame over the avatar's reference (standing)
//    spine, or a filmstrip of N frames side by side;
//  - a spine-avatar output: the patient-specific vertebra meshes and the
//    pose-corrected skin, in the X-ray frame G;
//  - a spine-score output: the predicted spine over the reference one.

#include <optional>
#include <string>

#include "core/output_policy.h"
#include "rendering/camera.h"
#include "rendering/offscreen_renderer.h"

namespace spine {

struct RenderStepOptions {
  ViewKind view = ViewKind::kCoronal;
  int width_px = 768;
  int height_px = 1024;
  bool labels = true;  ///< vertebra names (never in the axial view, where they pile up)
  /// Template vertebrae (MakeAnatomicalMeshes: body, pedicles, processes)
  /// instead of the proxies (a cylinder and a box per vertebra).
  bool anatomical_meshes = true;
  /// spine-ik output: the trial frame number to draw; none: the solved
  /// frame of largest bending amplitude (either side).
  std::optional<int> frame;
  /// spine-ik output: N > 1 draws N solved frames evenly spaced over the
  /// trial side by side, each width_px / N wide (a filmstrip).
  int filmstrip_frames = 0;
  /// spine-ik output: N > 1 draws N solved frames evenly spaced over the
  /// trial, each a whole image, as numbered PNGs frame_0001.png ... in the
  /// output folder (an animation's frames), at one scale and centre.
  int sequence_frames = 0;
  /// False (and *error set) for sizes outside 16..4096 px, a filmstrip of
  /// more than 16 frames or frames narrower than 16 px, a sequence of more
  /// than 1000 frames, or a filmstrip and a sequence at once.
  bool IsValid(std::string* error) const;
};

struct RenderStepResult {
  /// "bend-result", "ik-frame", "ik-filmstrip", "avatar" or "score".
  std::string kind;
  std::string patient_id;
  std::string description;  ///< what is drawn (for the tool's message)
  RenderResult render;      ///< nothing is written unless render.ok()
};

/// Reads the result at `result_path` (an output folder, or its result.json
/// / score.json / avatar.json), checks `out_png` against `policy` (every
/// file read is an input), renders and writes the PNG (with
/// sequence_frames: `out_png` is the folder of the numbered PNGs, written
/// whole or not at all under the output-folder rules).
/// @throws InputError naming the file, field and value of bad input (or a
/// result of a kind it does not draw), or why `out_png` may not be written;
/// std::invalid_argument for invalid options.
RenderStepResult RunRenderStep(const std::string& result_path, const RenderStepOptions& options,
                               const std::string& out_png, const OutputPolicy& policy);

}  // namespace spine
