#pragma once
// Headless rendering of a Scene to an RGBA image with OSMesa (Mesa's
// llvmpipe software rasteriser): no display, no X server, no GPU; DISPLAY is
// never read. The OpenGL types stay inside offscreen_renderer.cc.

#include <memory>
#include <string>

#include "rendering/camera.h"
#include "rendering/image.h"
#include "rendering/scene.h"

namespace spine {

struct RenderOptions {
  ViewOptions view;
  /// Geometry is rasterised at this multiple of the output size and
  /// box-filtered down (anti-aliasing); 1 = off (exact colours up to the
  /// edges, for ID passes). Labels, points and the scale bar are drawn
  /// afterwards at the output size.
  int supersampling = 2;

  /// False (and *error set) if the view is invalid, supersampling is outside
  /// [1, 4] or the rasterised size exceeds 8192 px.
  bool IsValid(std::string* error) const;
};

enum class RenderStatus {
  kOk,
  kInvalidInput,  ///< options or scene invalid (message says which)
  kNoContext,     ///< OSMesa could not create or bind a context
  kGlError,       ///< OpenGL reported an error while drawing
};
/// "ok", "invalid_input", "no_context", "gl_error".
std::string RenderStatusName(RenderStatus status);

struct RenderResult {
  RenderStatus status = RenderStatus::kInvalidInput;
  std::string message;
  RgbaImage image;  ///< options.view.width_px x height_px, top row first
  Camera camera;    ///< maps scene points to image pixels (Camera::Project)

  bool ok() const { return status == RenderStatus::kOk; }
};

/// Draw order: opaque meshes and spheres with depth test and write, then line
/// segments (depth-tested), then translucent triangles of every mesh and
/// sphere sorted back to front (depth test on, depth write off), then the 2D
/// overlays (points, labels, scale bar). Lighting: Lambert from one
/// directional light at the viewer's upper left plus ambient, two-sided.
/// Deterministic: the same scene and options give the same image bytes.
///
/// Holds one OSMesa context, created on first use and reused; use one
/// renderer per thread.
class OffscreenRenderer {
 public:
  OffscreenRenderer();
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  RenderResult Render(const Scene& scene, const RenderOptions& options);

  /// The OpenGL renderer string (e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"),
  /// empty before the first successful Render.
  const std::string& gl_renderer() const;

  /// OSMesa contexts alive in this process, over all renderers. Every
  /// renderer destroys its context with itself, so this is 0 once none is
  /// alive; the sanitized suite relies on it to attribute what LeakSanitizer
  /// finds inside libOSMesa to Mesa (docs/reliability.md).
  static int CountLiveContexts();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One render with a temporary renderer.
RenderResult RenderScene(const Scene& scene, const RenderOptions& options = RenderOptions());

}  // namespace spine
