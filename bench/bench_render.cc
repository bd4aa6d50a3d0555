// Benchmark: one 1024 x 1024 coronal snapshot of the full proxy spine with a
// translucent skin-like surface (a tessellated cylinder section of 50k
// triangles: the skin of the back, over the spine in the PA view).
// Usage: bench_render [OUT.png] (writes the last snapshot). Prints the median over runs and the
// target.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "anatomy/parametric_spine.h"
#include "anatomy/vertebral_frame.h"
#include "core/units.h"
#include "io/tables.h"
#include "rendering/mesh_primitives.h"
#include "rendering/offscreen_renderer.h"
#include "rendering/png_writer.h"
#include "rendering/spine_scene.h"
#include "summary_stats.h"

namespace {

constexpr int kRuns = 15;
constexpr double kTarget_s = 0.3;
using spine::units::kPi;

}  // namespace

int main(int argc, char** argv) {
  using Clock = std::chrono::steady_clock;
  const spine::MorphometryTable morphometry =
      spine::LoadMorphometryTable(spine::DefaultMorphometryPath());
  spine::ParametricSpineSpec spec;
  spec.kyphosis_rad = 35.0 * kPi / 180.0;
  spec.lordosis_rad = 40.0 * kPi / 180.0;
  const spine::Patient patient = spine::GenerateParametricSpine(spec, morphometry);
  spine::SpineSceneInput input;
  for (spine::Level v = 0; v < spine::kNumVertebrae; ++v) {
    input.pose.X_G_V[v] = spine::CalcVertebralFrame(patient.vertebrae[v]);
  }
  input.overlay_pose = input.pose;
  input.pelvis = patient.pelvis;
  spine::Scene scene = spine::BuildSpineScene(input, morphometry);
  // The skin of the back: the posterior half of a cylinder of radius 0.16 m
  // about a cephalad axis 0.1 m anterior to L5, so 60 mm posterior to the
  // bodies: between the PA camera and the spine, blended over all of it.
  // 250 x 100 quads = 50k triangles.
  spine::SceneMesh skin =
      spine::MakeCylinderSection(0.16, 0.5 * kPi, 1.5 * kPi, -0.15, 0.55, 250, 100);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(0.1, 0.0, 0.0);
  spine::TransformMesh(X, &skin);
  skin.name = "skin";
  skin.colour = spine::colours::kSkin;
  scene.meshes.push_back(skin);
  int triangles = 0;
  for (const spine::SceneMesh& m : scene.meshes) triangles += m.num_faces();

  spine::RenderOptions options;
  options.view.kind = spine::ViewKind::kCoronal;
  options.view.width_px = 1024;
  options.view.height_px = 1024;
  spine::OffscreenRenderer renderer;
  const auto cold_start = Clock::now();
  spine::RenderResult result = renderer.Render(scene, options);
  const double cold_s = std::chrono::duration<double>(Clock::now() - cold_start).count();
  if (!result.ok()) {
    std::fprintf(stderr, "bench_render: %s\n", result.message.c_str());
    return 1;
  }
  std::vector<double> times, png_times;
  for (int i = 0; i < kRuns; ++i) {
    const auto t0 = Clock::now();
    result = renderer.Render(scene, options);
    const auto t1 = Clock::now();
    const std::string png = spine::EncodePng(result.image);
    const auto t2 = Clock::now();
    times.push_back(std::chrono::duration<double>(t1 - t0).count());
    png_times.push_back(std::chrono::duration<double>(t2 - t1).count());
  }
  const double median = spine::bench::UpperMedian(times);
  std::printf("bench_render: %s\n", renderer.gl_renderer().c_str());
  std::printf(
      "  scene: %zu meshes, %d triangles (skin %d, translucent), 1024 x 1024, supersampling %d\n",
      scene.meshes.size(), triangles, skin.num_faces(), options.supersampling);
  std::printf("  first render (context creation included): %.3f s\n", cold_s);
  std::printf("  render median over %d runs: %.3f s (target < %.1f s) %s\n", kRuns, median,
              kTarget_s, median < kTarget_s ? "OK" : "SLOWER THAN TARGET");
  std::printf("  PNG encoding median: %.3f s\n", spine::bench::UpperMedian(png_times));
  if (argc > 1) {
    spine::WritePng(result.image, argv[1]);
    std::printf("  wrote %s\n", argv[1]);
  }
  return 0;
}
