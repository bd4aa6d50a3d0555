// Benchmark: a 1024 x 1024 coronal snapshot with the anatomical meshes (17
// template vertebrae and the template pelvis, bent spine opaque over the
// translucent standing one) and a full patient summary page, each against
// the proxy snapshot of the same poses rendered in the same run (the
// yardstick). Usage: bench_figures [OUT_DIR] (writes the last mesh snapshot
// and the summary page there). Prints medians, ratios and the targets.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <vector>

#include "anatomy/parametric_spine.h"
#include "anatomy/vertebral_frame.h"
#include "core/units.h"
#include "io/tables.h"
#include "personalisation/flexibility.h"
#include "rendering/offscreen_renderer.h"
#include "rendering/patient_summary.h"
#include "rendering/png_writer.h"
#include "rendering/spine_scene.h"
#include "summary_stats.h"

namespace {

constexpr int kRuns = 9;
constexpr double kSnapshotTarget_s = 0.3;
constexpr double kSummaryTarget_s = 1.0;
using spine::units::kPi;
using Clock = std::chrono::steady_clock;

double Seconds(const std::function<void()>& f) {
  const auto t0 = Clock::now();
  f();
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  const spine::MorphometryTable morphometry =
      spine::LoadMorphometryTable(spine::DefaultMorphometryPath());
  spine::ParametricSpineSpec spec;
  spec.kyphosis_rad = 35.0 * kPi / 180.0;
  spec.lordosis_rad = 40.0 * kPi / 180.0;
  const spine::Patient patient = spine::GenerateParametricSpine(spec, morphometry);
  spine::SpineSceneInput input;
  for (spine::Level v = 0; v < spine::kNumVertebrae; ++v)
    input.pose.X_G_V[v] = spine::CalcVertebralFrame(patient.vertebrae[v]);
  // The "bent" pose: every vertebra turned 1.5 degrees more about X than the
  // one below, about L5's centre, as a 24 degree bend.
  spine::SpinePose bent = input.pose;
  const Eigen::Vector3d pivot = input.pose.X_G_V[spine::kNumVertebrae - 1].translation();
  for (spine::Level v = 0; v < spine::kNumVertebrae; ++v) {
    const double angle = (spine::kNumVertebrae - 1 - v) * 1.5 * kPi / 180.0;
    Eigen::Isometry3d R = Eigen::Isometry3d::Identity();
    R.linear() = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX()).toRotationMatrix();
    bent.X_G_V[v] =
        Eigen::Translation3d(pivot) * R * Eigen::Translation3d(-pivot) * input.pose.X_G_V[v];
  }
  input.overlay_pose = input.pose;
  input.pose = bent;
  input.pelvis = patient.pelvis;

  const spine::Scene proxy_scene = spine::BuildSpineScene(input, morphometry);
  spine::AnatomicalMeshes meshes;
  const double mesh_s =
      Seconds([&] { meshes = spine::MakeAnatomicalMeshes(morphometry, patient.pelvis); });
  spine::SpineSceneInput mesh_input = input;
  mesh_input.pelvis_mesh_G = meshes.pelvis_G;
  const spine::Scene mesh_scene = spine::BuildSpineScene(
      mesh_input, morphometry, spine::SpineSceneOptions(), meshes.vertebrae_V);
  auto triangles = [](const spine::Scene& s) {
    int n = 0;
    for (const spine::SceneMesh& m : s.meshes) n += m.num_faces();
    return n;
  };

  spine::RenderOptions options;
  options.view.kind = spine::ViewKind::kCoronal;
  options.view.width_px = 1024;
  options.view.height_px = 1024;
  spine::OffscreenRenderer renderer;
  spine::RenderResult result = renderer.Render(proxy_scene, options);  // context creation
  if (!result.ok()) {
    std::fprintf(stderr, "bench_figures: %s\n", result.message.c_str());
    return 1;
  }
  std::vector<double> proxy, mesh, summary;
  spine::RenderResult mesh_result;
  spine::Figure page(1, 1, spine::colours::kBackground);
  std::string png, pdf;
  for (int i = 0; i < kRuns; ++i) {
    proxy.push_back(Seconds([&] { result = renderer.Render(proxy_scene, options); }));
    mesh.push_back(Seconds([&] { mesh_result = renderer.Render(mesh_scene, options); }));
    summary.push_back(Seconds([&] {
      spine::PatientSummary s;
      s.patient_id = "bench";
      s.software = "libspine bench";
      s.bend_coronal = {mesh_result.image, result.image};
      s.bend_caption = {"left bend (template meshes)", "right bend (proxies)"};
      spine::PersonalisationResult r;
      for (int k = 0; k < spine::kNumSegmentKinds; ++k) {
        spine::SegmentFit& f = r.segments[k];
        f.kind = static_cast<spine::SegmentKind>(k);
        f.fitted = true;
        f.alpha = 0.4 + k;
        f.alpha_low = 0.8 * f.alpha;
        f.alpha_high = 1.25 * f.alpha;
        f.flexibility = spine::Flexibility::kNominal;
      }
      s.personalisation = r;
      s.avatar_marker_before_m = 3.6e-3;
      s.avatar_marker_after_m = 1.0e-3;
      s.ik_error_m[0] = std::vector<double>(spine::kNumVertebrae, 2e-3);
      s.ik_error_m[1] = std::vector<double>(spine::kNumVertebrae, 3e-3);
      s.ik_frames = s.ik_frames_solved = 401;
      s.named_effects = "none";
      page = spine::DrawPatientSummary(s);
      png = page.EncodePng(spine::kSummaryPngScale);
      pdf = page.EncodePdf();
    }));
  }
  const double proxy_s = spine::bench::UpperMedian(proxy);
  const double mesh_med_s = spine::bench::UpperMedian(mesh);
  const double summary_s = spine::bench::UpperMedian(summary);
  std::printf("bench_figures: %s, median over %d runs\n", renderer.gl_renderer().c_str(), kRuns);
  std::printf("  proxy snapshot (yardstick): %d triangles, %.3f s\n", triangles(proxy_scene),
              proxy_s);
  std::printf("  mesh snapshot: %d triangles, %.3f s = %.2f x the proxy (target < %.1f s) %s\n",
              triangles(mesh_scene), mesh_med_s, mesh_med_s / proxy_s, kSnapshotTarget_s,
              mesh_med_s < kSnapshotTarget_s ? "OK" : "SLOWER THAN TARGET");
  std::printf("  template meshes made once per snapshot call: %.3f s\n", mesh_s);
  std::printf(
      "  summary page (draw, PNG at 144 dpi, PDF): %.3f s = %.2f x the proxy snapshot "
      "(target < %.1f s) %s\n",
      summary_s, summary_s / proxy_s, kSummaryTarget_s,
      summary_s < kSummaryTarget_s ? "OK" : "SLOWER THAN TARGET");
  if (argc > 1) {
    const std::filesystem::path dir = argv[1];
    std::filesystem::create_directories(dir);
    spine::WritePng(mesh_result.image, (dir / "mesh_snapshot.png").string());
    std::ofstream(dir / "summary.png", std::ios::binary) << png;
    std::ofstream(dir / "summary.pdf", std::ios::binary) << pdf;
    std::printf("  wrote %s/{mesh_snapshot.png,summary.png,summary.pdf}\n", argv[1]);
  }
  return 0;
}
