// The OSMesa offscreen renderer: headless, geometry where it should be,
// occlusion, translucency, overlays, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "anatomy/vertebral_frame.h"
#include "rendering/figure.h"
#include "rendering/mesh_primitives.h"
#include "rendering/offscreen_renderer.h"
#include "rendering/png_writer.h"
#include "rendering/spine_scene.h"
#include "test_support.h"

namespace spine {
namespace {

// Rasterisation puts an edge pixel on either side of a projected edge
// depending on where its centre falls: 1 px per side, plus 1 px for the
// float vertex coordinates the GL pipeline uses.
constexpr double kEdgeTolerance_px = 2.0;

const Rgba kRed{1.0, 0.0, 0.0, 1.0};
const Rgba kGreen{0.0, 1.0, 0.0, 1.0};
const Rgba kBlue{0.0, 0.0, 1.0, 1.0};
const Rgba kGrey{0.5, 0.5, 0.5, 1.0};

// Every test runs without a display.
class RenderOffscreen : public ::testing::Test {
 protected:
  void SetUp() override {
    ::unsetenv("DISPLAY");
    ::unsetenv("WAYLAND_DISPLAY");
    ASSERT_EQ(std::getenv("DISPLAY"), nullptr);
  }
};

struct PixelStats {
  int count = 0;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  int min_x = 1 << 30, max_x = -1, min_y = 1 << 30, max_y = -1;
};

template <typename Predicate>
PixelStats Find(const RgbaImage& image, Predicate is_wanted) {
  PixelStats s;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      if (!is_wanted(image.At(x, y))) continue;
      ++s.count;
      s.centroid += Eigen::Vector2d(x + 0.5, y + 0.5);
      s.min_x = std::min(s.min_x, x);
      s.max_x = std::max(s.max_x, x);
      s.min_y = std::min(s.min_y, y);
      s.max_y = std::max(s.max_y, y);
    }
  }
  if (s.count > 0) s.centroid /= s.count;
  return s;
}

PixelStats FindColour(const RgbaImage& image, const Rgba& colour) {
  const Rgba8 c = ToRgba8(colour);
  return Find(image, [&](Rgba8 p) { return p == c; });
}

SceneMesh UnlitBox(const Eigen::Vector3d& centre, const Eigen::Vector3d& half, const Rgba& colour) {
  SceneMesh box = MakeBox(half);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = centre;
  TransformMesh(X, &box);
  box.colour = colour;
  box.lit = false;
  return box;
}

RenderOptions Exact(ViewKind kind, int w, int h) {
  RenderOptions o;
  o.view.kind = kind;
  o.view.width_px = w;
  o.view.height_px = h;
  o.supersampling = 1;  // exact colours up to the edges
  return o;
}

SpinePose StraightPose() {
  const Patient patient = testing::StraightSpine();
  SpinePose pose;
  for (Level v = 0; v < kNumVertebrae; ++v)
    pose.X_G_V[v] = CalcVertebralFrame(patient.vertebrae[v]);
  return pose;
}

// The proxy spine of `pose`, unlit grey, with T1 red and L5 blue.
Scene IdSpineScene(const SpinePose& pose) {
  SpineSceneOptions options;
  options.primary.labels = false;
  Scene scene = BuildSpineScene({pose, std::nullopt, std::nullopt, std::nullopt},
                                testing::Morphometry(), options);
  scene.scale_bar.visible = false;
  for (SceneMesh& mesh : scene.meshes) {
    mesh.lit = false;
    mesh.colour = mesh.name == "T1" ? kRed : mesh.name == "L5" ? kBlue : kGrey;
  }
  return scene;
}

TEST_F(RenderOffscreen, RendersHeadlessWithLlvmpipe) {
  Scene scene;
  scene.meshes.push_back(
      UnlitBox(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.05, 0.05, 0.05), kRed));
  OffscreenRenderer renderer;
  const RenderResult r = renderer.Render(scene, Exact(ViewKind::kCoronal, 64, 64));
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.image.width, 64);
  EXPECT_EQ(r.image.height, 64);
  EXPECT_EQ(r.image.At(32, 32), ToRgba8(kRed));
  EXPECT_EQ(r.image.At(0, 0), ToRgba8(colours::kBackground));
  EXPECT_NE(renderer.gl_renderer().find("llvmpipe"), std::string::npos) << renderer.gl_renderer();
}

TEST_F(RenderOffscreen, T1DisplacedToPatientLeftAppearsOnImageLeftInCoronalView) {
  SpinePose pose = StraightPose();
  const double shift_m = 0.04;
  pose.X_G_V[0].translation().y() += shift_m;  // T1 to the patient's left
  const RenderResult r = RenderScene(IdSpineScene(pose), Exact(ViewKind::kCoronal, 300, 600));
  ASSERT_TRUE(r.ok()) << r.message;
  const PixelStats t1 = FindColour(r.image, kRed), l5 = FindColour(r.image, kBlue);
  ASSERT_GT(t1.count, 50);
  ASSERT_GT(l5.count, 50);
  EXPECT_LT(t1.centroid.x(), l5.centroid.x());  // the patient's left is the image left
  EXPECT_LT(t1.centroid.y(), l5.centroid.y());  // cephalad is up
  // The offset matches the shift at the image scale; the centroid of a
  // rasterised ellipse moves by at most half a pixel per side.
  const double ppm = r.camera.PixelsPerMetre(Eigen::Vector3d::Zero());
  EXPECT_NEAR(l5.centroid.x() - t1.centroid.x(), shift_m * ppm, 1.0);

  // Seen from the patient's left the shift is along the view: T1's pixels
  // are exactly those of the unshifted spine (orthographic projection).
  const RenderResult side = RenderScene(IdSpineScene(pose), Exact(ViewKind::kSagittal, 300, 600));
  const RenderResult side0 =
      RenderScene(IdSpineScene(StraightPose()), Exact(ViewKind::kSagittal, 300, 600));
  ASSERT_TRUE(side.ok() && side0.ok()) << side.message;
  const PixelStats shifted = FindColour(side.image, kRed),
                   unshifted = FindColour(side0.image, kRed);
  EXPECT_EQ(shifted.count, unshifted.count);
  EXPECT_EQ(shifted.centroid, unshifted.centroid);
}

TEST_F(RenderOffscreen, AnteriorT1AppearsOnImageLeftInSagittalView) {
  SpinePose pose = StraightPose();
  pose.X_G_V[0].translation().x() += 0.04;  // T1 anterior
  const RenderResult r = RenderScene(IdSpineScene(pose), Exact(ViewKind::kSagittal, 300, 600));
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LT(FindColour(r.image, kRed).centroid.x(), FindColour(r.image, kBlue).centroid.x());
}

TEST_F(RenderOffscreen, SpinePixelBoundsMatchItsProjectionForAKnownExtent) {
  const Scene scene = IdSpineScene(StraightPose());
  for (ViewKind kind : {ViewKind::kCoronal, ViewKind::kSagittal}) {
    RenderOptions o = Exact(kind, 400, 700);
    o.view.extent = ViewExtent{scene.CalcBounds().center(), 0.7};  // 1000 px per metre
    const RenderResult r = RenderScene(scene, o);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_NEAR(r.camera.PixelsPerMetre(Eigen::Vector3d::Zero()), 1000.0, 1e-9);
    double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9;
    for (const SceneMesh& mesh : scene.meshes) {
      for (int i = 0; i < mesh.num_vertices(); ++i) {
        const Eigen::Vector2d p = r.camera.Project(mesh.vertices_m.col(i));
        min_x = std::min(min_x, p.x());
        max_x = std::max(max_x, p.x());
        min_y = std::min(min_y, p.y());
        max_y = std::max(max_y, p.y());
      }
    }
    const Rgba8 background = ToRgba8(colours::kBackground);
    const PixelStats s = Find(r.image, [&](Rgba8 p) { return p != background; });
    ASSERT_GT(s.count, 0);
    // Pixel i covers [i, i + 1): the painted span is [min, max + 1).
    EXPECT_NEAR(s.min_x, min_x, kEdgeTolerance_px) << ViewName(kind);
    EXPECT_NEAR(s.max_x + 1, max_x, kEdgeTolerance_px) << ViewName(kind);
    EXPECT_NEAR(s.min_y, min_y, kEdgeTolerance_px) << ViewName(kind);
    EXPECT_NEAR(s.max_y + 1, max_y, kEdgeTolerance_px) << ViewName(kind);
  }
}

TEST_F(RenderOffscreen, BoxOfKnownSizeCoversKnownPixels) {
  Scene scene;
  scene.scale_bar.visible = false;
  // 0.2 m wide (Y) and 0.3 m high (Z) at 1000 px/m: 200 x 300 px, centred.
  scene.meshes.push_back(UnlitBox(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.05, 0.1, 0.15), kRed));
  RenderOptions o = Exact(ViewKind::kCoronal, 400, 400);
  o.view.extent = ViewExtent{Eigen::Vector3d::Zero(), 0.4};
  const RenderResult r = RenderScene(scene, o);
  ASSERT_TRUE(r.ok()) << r.message;
  const PixelStats s = FindColour(r.image, kRed);
  EXPECT_EQ(s.min_x, 100);
  EXPECT_EQ(s.max_x, 299);
  EXPECT_EQ(s.min_y, 50);
  EXPECT_EQ(s.max_y, 349);
  EXPECT_EQ(s.count, 200 * 300);
}

TEST_F(RenderOffscreen, NearerObjectOccludesFartherOneWhateverTheSceneOrder) {
  // Coronal view: the camera is posterior, so smaller X is nearer.
  const SceneMesh front =
      UnlitBox(Eigen::Vector3d(-0.1, 0, 0), Eigen::Vector3d(0.02, 0.1, 0.1), kRed);
  const SceneMesh back =
      UnlitBox(Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(0.02, 0.05, 0.05), kGreen);
  RenderOptions o = Exact(ViewKind::kCoronal, 200, 200);
  o.view.extent = ViewExtent{Eigen::Vector3d::Zero(), 0.4};
  for (bool hidden_first : {true, false}) {
    Scene scene;
    scene.meshes =
        hidden_first ? std::vector<SceneMesh>{back, front} : std::vector<SceneMesh>{front, back};
    const RenderResult r = RenderScene(scene, o);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_EQ(FindColour(r.image, kGreen).count, 0) << "hidden_first=" << hidden_first;
    EXPECT_GT(FindColour(r.image, kRed).count, 0);
  }
  // Control: seen from the front (sagittal does not help; move the red box
  // aside) the green box is visible, so the check above can fail.
  Scene aside;
  aside.meshes = {
      back, UnlitBox(Eigen::Vector3d(-0.1, 0.15, 0), Eigen::Vector3d(0.02, 0.02, 0.02), kRed)};
  EXPECT_GT(FindColour(RenderScene(aside, o).image, kGreen).count, 0);
}

TEST_F(RenderOffscreen, MarkersAndTheirSegmentAreDepthTested) {
  // A measured (red) and a model (blue) marker joined by a segment that
  // passes behind an opaque box in the coronal view (camera posterior).
  Scene scene;
  scene.scale_bar.visible = false;
  scene.spheres.push_back({Eigen::Vector3d(0.1, 0.12, 0.0), 0.01, colours::kMeasuredMarker});
  scene.spheres.push_back({Eigen::Vector3d(0.1, -0.12, 0.0), 0.01, colours::kModelMarker});
  scene.segments.push_back(
      {Eigen::Vector3d(0.1, 0.12, 0.0), Eigen::Vector3d(0.1, -0.12, 0.0), kGreen, 3.0});
  scene.meshes.push_back(
      UnlitBox(Eigen::Vector3d(-0.1, 0, 0), Eigen::Vector3d(0.02, 0.04, 0.04), kGrey));
  RenderOptions o = Exact(ViewKind::kCoronal, 400, 400);
  o.view.extent = ViewExtent{Eigen::Vector3d::Zero(), 0.4};  // 1000 px/m
  const RenderResult r = RenderScene(scene, o);
  ASSERT_TRUE(r.ok()) << r.message;
  const PixelStats segment = FindColour(r.image, kGreen);
  const PixelStats box = FindColour(r.image, kGrey);
  ASSERT_GT(box.count, 0);
  // Visible on both sides of the box, hidden behind it.
  EXPECT_LT(segment.min_x, box.min_x);
  EXPECT_GT(segment.max_x, box.max_x);
  const Rgba8 green = ToRgba8(kGreen);
  for (int x = box.min_x; x <= box.max_x; ++x) EXPECT_NE(r.image.At(x, 200), green) << x;
  // Line width 3 px (within one pixel of rasterisation).
  EXPECT_NEAR(segment.max_y - segment.min_y + 1, 3, 1);
  // The measured marker on the image left (the patient's left), lit red.
  const Eigen::Vector2d measured = r.camera.Project(scene.spheres[0].centre_m);
  const Rgba8 m = r.image.At(static_cast<int>(measured.x()), static_cast<int>(measured.y()) - 5);
  EXPECT_LT(measured.x(), 200.0);
  EXPECT_GT(m.r, 3 * m.b);
}

TEST_F(RenderOffscreen, TranslucentMeshBlendsOverOpaqueAndNeverHidesNearerOpaque) {
  RenderOptions o = Exact(ViewKind::kCoronal, 200, 200);
  o.view.extent = ViewExtent{Eigen::Vector3d::Zero(), 0.4};
  // Listed first, but drawn after the opaque geometry.
  SceneMesh skin_front = UnlitBox(Eigen::Vector3d(-0.1, 0.05, 0), Eigen::Vector3d(0.01, 0.05, 0.15),
                                  Rgba{0, 0, 1, 0.5});
  SceneMesh skin_back = UnlitBox(Eigen::Vector3d(0.15, -0.05, 0), Eigen::Vector3d(0.01, 0.05, 0.15),
                                 Rgba{0, 0, 1, 0.5});
  Scene scene;
  scene.scale_bar.visible = false;
  scene.meshes = {skin_front, skin_back,
                  UnlitBox(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.02, 0.15, 0.05), kRed)};
  const RenderResult r = RenderScene(scene, o);
  ASSERT_TRUE(r.ok()) << r.message;
  const Eigen::Vector3d front_px(0.0, 0.05, 0.0), back_px(0.0, -0.05, 0.0);
  const Eigen::Vector2d pf = r.camera.Project(front_px), pb = r.camera.Project(back_px);
  // In front of red: a blend (two translucent faces of the thin box: the
  // red is attenuated twice, by 0.5 each).
  const Rgba8 blended = r.image.At(static_cast<int>(pf.x()), static_cast<int>(pf.y()));
  EXPECT_NEAR(blended.r, 64, 2);
  EXPECT_NEAR(blended.b, 191, 2);
  // Behind red: red stays exactly red.
  EXPECT_EQ(r.image.At(static_cast<int>(pb.x()), static_cast<int>(pb.y())), ToRgba8(kRed));
  EXPECT_EQ(r.image.At(static_cast<int>(pb.x()), static_cast<int>(pb.y())).a, 255);
}

TEST_F(RenderOffscreen, LitSphereIsShadedAndLabelsPointsAndScaleBarAreDrawn) {
  Scene scene;
  scene.spheres.push_back({Eigen::Vector3d::Zero(), 0.05, kRed});
  scene.points.push_back({Eigen::Vector3d(0, 0.1, 0.1), kGreen, PointStyle::kCross, 9.0, 3.0});
  scene.labels.push_back({Eigen::Vector3d(0, -0.1, -0.1), "T12", 0.0, kBlue, 16.0});
  scene.scale_bar.length_m = 0.1;
  RenderOptions o = Exact(ViewKind::kCoronal, 400, 400);
  o.view.extent = ViewExtent{Eigen::Vector3d::Zero(), 0.4};  // 1000 px/m
  const RenderResult r = RenderScene(scene, o);
  ASSERT_TRUE(r.ok()) << r.message;
  // Lambert: the rim is darker than the centre, both reddish.
  const Rgba8 centre = r.image.At(200, 200), rim = r.image.At(200 + 46, 200);
  EXPECT_GT(centre.r, rim.r);
  EXPECT_EQ(centre.g, 0);
  // The cross at the projection of its point.
  const Eigen::Vector2d cross = r.camera.Project(scene.points[0].position_m);
  EXPECT_EQ(r.image.At(static_cast<int>(cross.x()), static_cast<int>(cross.y())), ToRgba8(kGreen));
  // The label right of its anchor, vertically centred on it.
  const Eigen::Vector2d anchor = r.camera.Project(scene.labels[0].anchor_m);
  // Blue ink (anti-aliased over white) lies in the text's box and covers a
  // share of it, like glyphs and unlike a filled box.
  const PixelStats label = Find(r.image, [](const Rgba8& p) { return p.b > p.r + 40; });
  const PixelRect box =
      TextRect("T12", anchor.x() + 4.0, anchor.y(), {16.0, false}, TextAnchor::kCentreLeft);
  EXPECT_GT(label.min_x, anchor.x());
  EXPECT_GE(label.min_x, std::floor(box.x0));
  EXPECT_LE(label.max_x, std::ceil(box.x1));
  EXPECT_GE(label.min_y, std::floor(box.y0));
  EXPECT_LE(label.max_y, std::ceil(box.y1));
  EXPECT_GT(label.count, 0.1 * box.width() * box.height());
  EXPECT_LT(label.count, 0.6 * box.width() * box.height());
  // Scale bar: 100 mm = 100 px long, from x = 16, in the dark text colour.
  const Rgba8 ink = ToRgba8(colours::kText);
  const int row = 400 - 16 - 2;
  int run = 0;
  for (int x = 0; x < 400; ++x) run += r.image.At(x, row) == ink;
  EXPECT_NEAR(run, 100, 1);
  EXPECT_EQ(r.image.At(16, row), ink);
}

TEST_F(RenderOffscreen, TemplateMeshesShowTheProcessesTheProxiesLack) {
  // The same straight spine, unlit, as proxies and as template meshes: in
  // the PA view the templates' transverse processes reach beyond the proxy's
  // body and posterior box on each side, and nothing differs far from the
  // spine.
  const SpinePose pose = StraightPose();
  SpineSceneOptions options;
  options.primary.labels = false;
  options.primary.colour = Rgba{0.5, 0.5, 0.5, 1.0};
  Scene proxy = BuildSpineScene({pose, std::nullopt, std::nullopt, std::nullopt},
                                testing::Morphometry(), options);
  const AnatomicalMeshes meshes = MakeAnatomicalMeshes(testing::Morphometry(), std::nullopt);
  Scene anatomy = BuildSpineScene({pose, std::nullopt, std::nullopt, std::nullopt},
                                  testing::Morphometry(), options, meshes.vertebrae_V);
  for (Scene* scene : {&proxy, &anatomy}) {
    for (SceneMesh& m : scene->meshes) m.lit = false;
    scene->scale_bar.visible = false;
  }
  RenderOptions o = Exact(ViewKind::kCoronal, 300, 600);
  o.view.extent = ViewExtent{pose.X_G_V[8].translation(), 0.6};  // 500 px/m, both alike
  const RenderResult a = RenderScene(proxy, o), b = RenderScene(anatomy, o);
  ASSERT_TRUE(a.ok() && b.ok()) << a.message << b.message;
  const Rgba8 bone = ToRgba8(options.primary.colour);
  // The widest row of bone within 10 px (20 mm) of T6's body centre.
  const int centre = static_cast<int>(a.camera.Project(pose.X_G_V[5].translation()).y());
  auto span = [&](const RgbaImage& image) {
    int widest = 0;
    for (int row = centre - 10; row <= centre + 10; ++row) {
      int lo = image.width, hi = -1;
      for (int x = 0; x < image.width; ++x) {
        if (image.At(x, row) == bone) lo = std::min(lo, x), hi = std::max(hi, x);
      }
      widest = std::max(widest, hi - lo + 1);
    }
    return widest;
  };
  const int proxy_px = span(a.image), mesh_px = span(b.image);
  // T6: endplate width ~29 mm (proxy, ~15 px); transverse processes span
  // ~60 mm or more.
  EXPECT_GT(mesh_px, 1.5 * proxy_px)
      << "proxy " << proxy_px << " px, templates " << mesh_px << " px";
  int far_differences = 0;
  for (int y = 0; y < 600; ++y) {
    for (int x : {0, 1, 2, 297, 298, 299}) far_differences += a.image.At(x, y) != b.image.At(x, y);
  }
  EXPECT_EQ(far_differences, 0);
}

TEST_F(RenderOffscreen, SameSceneSameBytes) {
  SpinePose pose = StraightPose();
  pose.X_G_V[0].translation().y() += 0.03;
  const Scene scene =
      BuildSpineScene({pose, StraightPose(), testing::StraightSpine().pelvis, std::nullopt},
                      testing::Morphometry());
  RenderOptions o;
  o.view.width_px = 256;
  o.view.height_px = 384;
  OffscreenRenderer renderer;
  const RenderResult a = renderer.Render(scene, o);
  const RenderResult b = renderer.Render(scene, o);
  const RenderResult c = RenderScene(scene, o);  // a fresh context
  ASSERT_TRUE(a.ok() && b.ok() && c.ok()) << a.message;
  EXPECT_EQ(EncodePng(a.image), EncodePng(b.image));
  EXPECT_EQ(EncodePng(a.image), EncodePng(c.image));
  // And a different scene differs.
  Scene moved = scene;
  moved.meshes[0].vertices_m.row(1).array() += 0.01;
  EXPECT_NE(EncodePng(renderer.Render(moved, o).image), EncodePng(a.image));
}

TEST_F(RenderOffscreen, EveryRendererDestroysItsContext) {
  const Scene scene =
      BuildSpineScene({StraightPose(), std::nullopt, testing::StraightSpine().pelvis, std::nullopt},
                      testing::Morphometry());
  RenderOptions o;
  o.view.width_px = 64;
  o.view.height_px = 96;
  const int before = OffscreenRenderer::CountLiveContexts();
  {
    OffscreenRenderer unused;  // no context until the first render
    EXPECT_EQ(OffscreenRenderer::CountLiveContexts(), before);
    OffscreenRenderer first;
    OffscreenRenderer second;
    ASSERT_TRUE(first.Render(scene, o).ok());
    ASSERT_TRUE(first.Render(scene, o).ok());  // reuses its context
    ASSERT_TRUE(second.Render(scene, o).ok());
    EXPECT_EQ(OffscreenRenderer::CountLiveContexts(), before + 2);
    ASSERT_TRUE(RenderScene(scene, o).ok());  // a temporary renderer
    EXPECT_EQ(OffscreenRenderer::CountLiveContexts(), before + 2);
  }
  EXPECT_EQ(OffscreenRenderer::CountLiveContexts(), before);
}

TEST_F(RenderOffscreen, EveryViewRendersTheSpine) {
  const Scene scene =
      BuildSpineScene({StraightPose(), std::nullopt, testing::StraightSpine().pelvis, std::nullopt},
                      testing::Morphometry());
  const Rgba8 background = ToRgba8(colours::kBackground);
  for (ViewKind kind :
       {ViewKind::kCoronal, ViewKind::kSagittal, ViewKind::kAxial, ViewKind::kPerspective}) {
    RenderOptions o;
    o.view.kind = kind;
    o.view.width_px = 200;
    o.view.height_px = 300;
    const RenderResult r = RenderScene(scene, o);
    ASSERT_TRUE(r.ok()) << r.message;
    const PixelStats s = Find(r.image, [&](Rgba8 p) { return p != background; });
    // Auto framing: something covers at least a few percent of the image.
    EXPECT_GT(s.count, 200 * 300 / 50) << ViewName(kind);
  }
}

TEST_F(RenderOffscreen, InvalidInputIsReportedNotThrown) {
  Scene empty;
  EXPECT_EQ(RenderScene(empty).status, RenderStatus::kInvalidInput);
  Scene scene;
  scene.meshes.push_back(UnlitBox(Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(0.1), kRed));
  scene.meshes[0].faces(0, 0) = 1000;
  const RenderResult bad_mesh = RenderScene(scene);
  EXPECT_EQ(bad_mesh.status, RenderStatus::kInvalidInput);
  EXPECT_NE(bad_mesh.message.find("face index"), std::string::npos) << bad_mesh.message;
  RenderOptions o;
  o.supersampling = 5;
  EXPECT_EQ(RenderScene(empty, o).status, RenderStatus::kInvalidInput);
  EXPECT_EQ(RenderStatusName(RenderStatus::kNoContext), "no_context");
}

}  // namespace
}  // namespace spine
