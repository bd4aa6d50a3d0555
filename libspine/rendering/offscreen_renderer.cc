#include "rendering/offscreen_renderer.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/osmesa.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numeric>
#include <vector>

#include "rendering/figure.h"
#include "rendering/mesh_primitives.h"

namespace spine {
namespace {

// Sphere tessellation: fine enough that a marker looks round at 1024 px.
constexpr int kSphereSlices = 24;
constexpr int kSphereStacks = 12;
// Lighting (docs/rendering.md): ambient plus one directional light.
constexpr float kAmbient = 0.35f;
constexpr float kDiffuse = 0.70f;
// Light direction in the eye frame: from the viewer's upper left.
constexpr float kLightDirection_C[4] = {-0.35f, 0.45f, 1.0f, 0.0f};
// Overlays.
constexpr double kLabelGap_px = 4.0;
constexpr double kScaleBarInset_px = 16.0;
constexpr double kScaleBarThickness_px = 4.0;
constexpr double kScaleBarTick_px = 12.0;
constexpr int kMaxRasterSize_px = 8192;

// Triangles expanded to separate vertices (3 per triangle), ready for
// glDrawArrays.
struct TriangleSoup {
  std::vector<float> positions;       // 9 per triangle
  std::vector<float> normals;         // 9 per triangle
  std::vector<std::uint8_t> colours;  // 12 per triangle
  std::vector<std::uint8_t> lit;      // 1 per triangle
  std::vector<double> depth;          // centroid depth along the view, m

  size_t size() const { return lit.size(); }
};

// Unit normals of a mesh's faces (zero for degenerate faces).
Eigen::Matrix3Xd FaceNormals(const SceneMesh& mesh) {
  Eigen::Matrix3Xd n(3, mesh.num_faces());
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d a = mesh.vertices_m.col(mesh.faces(0, f));
    const Eigen::Vector3d b = mesh.vertices_m.col(mesh.faces(1, f));
    const Eigen::Vector3d c = mesh.vertices_m.col(mesh.faces(2, f));
    const Eigen::Vector3d cross = (b - a).cross(c - a);
    const double len = cross.norm();
    n.col(f) = len > 0.0 ? Eigen::Vector3d(cross / len) : Eigen::Vector3d::Zero();
  }
  return n;
}

// Area-weighted vertex normals.
Eigen::Matrix3Xd VertexNormals(const SceneMesh& mesh) {
  Eigen::Matrix3Xd n = Eigen::Matrix3Xd::Zero(3, mesh.num_vertices());
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d a = mesh.vertices_m.col(mesh.faces(0, f));
    const Eigen::Vector3d b = mesh.vertices_m.col(mesh.faces(1, f));
    const Eigen::Vector3d c = mesh.vertices_m.col(mesh.faces(2, f));
    const Eigen::Vector3d cross = (b - a).cross(c - a);  // twice the area times the normal
    for (int k = 0; k < 3; ++k) n.col(mesh.faces(k, f)) += cross;
  }
  for (int v = 0; v < n.cols(); ++v) {
    const double len = n.col(v).norm();
    if (len > 0.0) n.col(v) /= len;
  }
  return n;
}

void AppendMeshTriangles(const SceneMesh& mesh, const Camera& camera, TriangleSoup* soup) {
  const Eigen::Matrix3Xd face_n = FaceNormals(mesh);
  const Eigen::Matrix3Xd vertex_n =
      mesh.shading == Shading::kSmooth ? VertexNormals(mesh) : Eigen::Matrix3Xd();
  const Rgba8 c = ToRgba8(mesh.colour);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.faces(k, f);
      const Eigen::Vector3d p = mesh.vertices_m.col(v);
      Eigen::Vector3d n = mesh.shading == Shading::kSmooth ? Eigen::Vector3d(vertex_n.col(v))
                                                           : Eigen::Vector3d(face_n.col(f));
      if (n.isZero()) n = face_n.col(f);
      centroid += p / 3.0;
      for (int i = 0; i < 3; ++i) {
        soup->positions.push_back(static_cast<float>(p(i)));
        soup->normals.push_back(static_cast<float>(n(i)));
      }
      soup->colours.insert(soup->colours.end(), {c.r, c.g, c.b, c.a});
    }
    soup->lit.push_back(mesh.lit ? 1 : 0);
    soup->depth.push_back(camera.Depth(centroid));
  }
}

// The same triangles in another order.
TriangleSoup Reordered(const TriangleSoup& in, const std::vector<size_t>& order) {
  TriangleSoup out;
  out.positions.reserve(in.positions.size());
  out.normals.reserve(in.normals.size());
  out.colours.reserve(in.colours.size());
  for (size_t t : order) {
    out.positions.insert(out.positions.end(), in.positions.begin() + 9 * t,
                         in.positions.begin() + 9 * t + 9);
    out.normals.insert(out.normals.end(), in.normals.begin() + 9 * t,
                       in.normals.begin() + 9 * t + 9);
    out.colours.insert(out.colours.end(), in.colours.begin() + 12 * t,
                       in.colours.begin() + 12 * t + 12);
    out.lit.push_back(in.lit[t]);
    out.depth.push_back(in.depth[t]);
  }
  return out;
}

// Draws every triangle of `soup` in order, switching lighting per run.
void DrawSoup(const TriangleSoup& soup) {
  if (soup.size() == 0) return;
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_NORMAL_ARRAY);
  glEnableClientState(GL_COLOR_ARRAY);
  glVertexPointer(3, GL_FLOAT, 0, soup.positions.data());
  glNormalPointer(GL_FLOAT, 0, soup.normals.data());
  glColorPointer(4, GL_UNSIGNED_BYTE, 0, soup.colours.data());
  size_t begin = 0;
  while (begin < soup.size()) {
    size_t end = begin;
    while (end < soup.size() && soup.lit[end] == soup.lit[begin]) ++end;
    if (soup.lit[begin]) {
      glEnable(GL_LIGHTING);
    } else {
      glDisable(GL_LIGHTING);
    }
    glDrawArrays(GL_TRIANGLES, static_cast<GLint>(3 * begin),
                 static_cast<GLsizei>(3 * (end - begin)));
    begin = end;
  }
  glDisableClientState(GL_VERTEX_ARRAY);
  glDisableClientState(GL_NORMAL_ARRAY);
  glDisableClientState(GL_COLOR_ARRAY);
  glDisable(GL_LIGHTING);
}

void SetUpLighting() {
  const GLfloat ambient[4] = {kAmbient, kAmbient, kAmbient, 1.0f};
  const GLfloat diffuse[4] = {kDiffuse, kDiffuse, kDiffuse, 1.0f};
  const GLfloat black[4] = {0.0f, 0.0f, 0.0f, 1.0f};
  glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient);
  glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_TRUE);
  glLightfv(GL_LIGHT0, GL_AMBIENT, black);
  glLightfv(GL_LIGHT0, GL_DIFFUSE, diffuse);
  glLightfv(GL_LIGHT0, GL_SPECULAR, black);
  glLightfv(GL_LIGHT0, GL_POSITION, kLightDirection_C);  // with the identity model-view: eye frame
  glEnable(GL_LIGHT0);
  glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, black);
  glMaterialfv(GL_FRONT_AND_BACK, GL_EMISSION, black);
  glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
  glEnable(GL_COLOR_MATERIAL);
  glEnable(GL_NORMALIZE);
  glShadeModel(GL_SMOOTH);
}

void DrawSegments(const std::vector<SceneSegment>& segments, int supersampling) {
  glDisable(GL_LIGHTING);
  for (const SceneSegment& s : segments) {
    const Rgba8 c = ToRgba8(s.colour);
    glLineWidth(static_cast<GLfloat>(s.width_px * supersampling));
    glColor4ub(c.r, c.g, c.b, c.a);
    glBegin(GL_LINES);
    glVertex3d(s.from_m.x(), s.from_m.y(), s.from_m.z());
    glVertex3d(s.to_m.x(), s.to_m.y(), s.to_m.z());
    glEnd();
  }
  glLineWidth(1.0f);
}

// 1, 2 or 5 x 10^k mm: the longest not above `max_m`.
double NiceLength(double max_m) {
  const double max_mm = max_m * 1e3;
  double best = 1.0;
  for (double decade = 1e-3; decade <= 1e6; decade *= 10.0) {
    for (double m : {1.0, 2.0, 5.0}) {
      if (m * decade <= max_mm) best = m * decade;
    }
  }
  return best * 1e-3;
}

std::string FormatMm(double length_m) {
  const double mm = length_m * 1e3;
  char buffer[32];
  if (std::abs(mm - std::round(mm)) < 1e-9) {
    std::snprintf(buffer, sizeof(buffer), "%.0f mm", mm);
  } else {
    std::snprintf(buffer, sizeof(buffer), "%g mm", mm);
  }
  return buffer;
}

void DrawOverlays(const Scene& scene, const Camera& camera, RgbaImage* image) {
  if (scene.points.empty() && scene.labels.empty() &&
      !(scene.scale_bar.visible && camera.orthographic)) {
    return;
  }
  Figure fig(*image);
  for (const ScenePoint& p : scene.points) {
    if (camera.Depth(p.position_m) <= camera.near_m) continue;
    const Eigen::Vector2d px = camera.Project(p.position_m);
    if (p.style == PointStyle::kDot) {
      fig.FillDisc(px, 0.5 * p.size_px, p.colour);
    } else {
      fig.DrawCross(px, 0.5 * p.size_px, p.stroke_px, p.colour);
    }
  }
  for (const SceneLabel& l : scene.labels) {
    if (camera.Depth(l.anchor_m) <= camera.near_m) continue;
    const Eigen::Vector2d px = camera.Project(l.anchor_m);
    const double clearance_px = l.clearance_m * camera.PixelsPerMetre(l.anchor_m);
    fig.DrawText(l.text, px.x() + clearance_px + kLabelGap_px, px.y(), {l.size_px, false}, l.colour,
                 TextAnchor::kCentreLeft);
  }
  if (scene.scale_bar.visible && camera.orthographic) {
    const double ppm = camera.PixelsPerMetre(Eigen::Vector3d::Zero());
    const double length_m = scene.scale_bar.length_m > 0.0
                                ? scene.scale_bar.length_m
                                : NiceLength(0.25 * camera.width_px / ppm);
    const double x0 = kScaleBarInset_px, x1 = x0 + length_m * ppm;
    const double y = camera.height_px - kScaleBarInset_px;
    const Rgba& c = colours::kText;
    fig.FillRect({x0, y - kScaleBarThickness_px, x1, y}, c);
    fig.FillRect({x0, y - kScaleBarTick_px, x0 + 2.0, y}, c);
    fig.FillRect({x1 - 2.0, y - kScaleBarTick_px, x1, y}, c);
    const double size_px = camera.height_px >= 512 ? 16.0 : 11.0;
    fig.DrawText(FormatMm(length_m), x0 + 6.0, y - kScaleBarTick_px - 3.0, {size_px, false}, c,
                 TextAnchor::kBottomLeft);
  }
  *image = fig.Rasterise();
}

RenderResult Fail(RenderStatus status, const std::string& message) {
  RenderResult r;
  r.status = status;
  r.message = message;
  return r;
}

}  // namespace

bool RenderOptions::IsValid(std::string* error) const {
  if (!view.IsValid(error)) return false;
  if (supersampling < 1 || supersampling > 4) {
    if (error) *error = "supersampling must lie in [1, 4], got " + std::to_string(supersampling);
    return false;
  }
  if (view.width_px * supersampling > kMaxRasterSize_px ||
      view.height_px * supersampling > kMaxRasterSize_px) {
    if (error)
      *error =
          "size times supersampling must not exceed " + std::to_string(kMaxRasterSize_px) + " px";
    return false;
  }
  return true;
}

std::string RenderStatusName(RenderStatus status) {
  switch (status) {
    case RenderStatus::kOk:
      return "ok";
    case RenderStatus::kInvalidInput:
      return "invalid_input";
    case RenderStatus::kNoContext:
      return "no_context";
    case RenderStatus::kGlError:
      return "gl_error";
  }
  return "invalid_input";
}

namespace {
std::atomic<int> live_contexts{0};
}  // namespace

struct OffscreenRenderer::Impl {
  OSMesaContext context = nullptr;
  std::vector<std::uint8_t> buffer;
  std::string gl_renderer;

  ~Impl() {
    if (context != nullptr) {
      OSMesaDestroyContext(context);
      --live_contexts;
    }
  }

  bool EnsureContext() {
    if (context != nullptr) return true;
    const int attributes[] = {OSMESA_FORMAT,
                              OSMESA_RGBA,
                              OSMESA_DEPTH_BITS,
                              24,
                              OSMESA_STENCIL_BITS,
                              0,
                              OSMESA_ACCUM_BITS,
                              0,
                              OSMESA_PROFILE,
                              OSMESA_COMPAT_PROFILE,
                              OSMESA_CONTEXT_MAJOR_VERSION,
                              2,
                              OSMESA_CONTEXT_MINOR_VERSION,
                              1,
                              0};
    context = OSMesaCreateContextAttribs(attributes, nullptr);
    if (context == nullptr) context = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
    if (context == nullptr) return false;
    ++live_contexts;
    return true;
  }
};

OffscreenRenderer::OffscreenRenderer() : impl_(std::make_unique<Impl>()) {}
OffscreenRenderer::~OffscreenRenderer() = default;

const std::string& OffscreenRenderer::gl_renderer() const { return impl_->gl_renderer; }

int OffscreenRenderer::CountLiveContexts() { return live_contexts.load(); }

RenderResult OffscreenRenderer::Render(const Scene& scene, const RenderOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) return Fail(RenderStatus::kInvalidInput, "RenderOptions: " + error);
  if (!scene.IsValid(&error)) return Fail(RenderStatus::kInvalidInput, "Scene: " + error);
  const Eigen::AlignedBox3d bounds = scene.CalcBounds();
  if (bounds.isEmpty() && !options.view.extent) {
    return Fail(RenderStatus::kInvalidInput,
                "Scene: nothing to frame (no geometry and no view extent)");
  }
  const Camera camera = MakeCamera(options.view, bounds);
  const int ss = options.supersampling;
  Camera raster_camera = camera;
  raster_camera.width_px *= ss;
  raster_camera.height_px *= ss;
  const int w = raster_camera.width_px, h = raster_camera.height_px;

  if (!impl_->EnsureContext())
    return Fail(RenderStatus::kNoContext, "OSMesa: cannot create a context");
  impl_->buffer.assign(static_cast<size_t>(w) * static_cast<size_t>(h) * 4, 0);
  if (!OSMesaMakeCurrent(impl_->context, impl_->buffer.data(), GL_UNSIGNED_BYTE, w, h)) {
    return Fail(RenderStatus::kNoContext, "OSMesa: cannot bind a " + std::to_string(w) + " x " +
                                              std::to_string(h) + " buffer");
  }
  if (impl_->gl_renderer.empty()) {
    const GLubyte* name = glGetString(GL_RENDERER);
    impl_->gl_renderer = name ? reinterpret_cast<const char*>(name) : "";
  }
  while (glGetError() != GL_NO_ERROR) {
  }

  // Geometry as triangles: opaque and translucent.
  TriangleSoup opaque, translucent;
  for (const SceneMesh& mesh : scene.meshes) {
    AppendMeshTriangles(mesh, raster_camera, mesh.colour.IsOpaque() ? &opaque : &translucent);
  }
  for (const SceneSphere& s : scene.spheres) {
    SceneMesh sphere = MakeSphereMesh(s.centre_m, s.radius_m, kSphereSlices, kSphereStacks);
    sphere.colour = s.colour;
    AppendMeshTriangles(sphere, raster_camera, s.colour.IsOpaque() ? &opaque : &translucent);
  }
  std::vector<size_t> order(translucent.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return translucent.depth[a] > translucent.depth[b]; });
  translucent = Reordered(translucent, order);

  glViewport(0, 0, w, h);
  glClearColor(static_cast<GLfloat>(scene.background.r), static_cast<GLfloat>(scene.background.g),
               static_cast<GLfloat>(scene.background.b), static_cast<GLfloat>(scene.background.a));
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glDisable(GL_CULL_FACE);
  glDisable(GL_DITHER);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glMatrixMode(GL_PROJECTION);
  const Eigen::Matrix4d P = raster_camera.ProjectionMatrix();
  glLoadMatrixd(P.data());
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  SetUpLighting();
  const Eigen::Matrix4d V = raster_camera.ViewMatrix();
  glLoadMatrixd(V.data());

  glDisable(GL_BLEND);
  glDepthMask(GL_TRUE);
  DrawSoup(opaque);
  glEnable(GL_BLEND);
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  DrawSegments(scene.segments, ss);
  glDepthMask(GL_FALSE);
  DrawSoup(translucent);
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  glFinish();
  const GLenum gl_error = glGetError();
  if (gl_error != GL_NO_ERROR) {
    return Fail(RenderStatus::kGlError,
                "OpenGL error " + std::to_string(static_cast<unsigned>(gl_error)));
  }

  // OSMesa's rows run bottom to top; the image's top to bottom.
  RgbaImage raster(w, h, Rgba8{});
  const size_t stride = static_cast<size_t>(w) * 4;
  for (int y = 0; y < h; ++y) {
    std::copy_n(impl_->buffer.data() + stride * static_cast<size_t>(h - 1 - y), stride,
                raster.pixels.data() + stride * static_cast<size_t>(y));
  }
  RenderResult result;
  result.status = RenderStatus::kOk;
  result.message = "rendered " + std::to_string(camera.width_px) + " x " +
                   std::to_string(camera.height_px) + " " + ViewName(camera.kind) + " view";
  result.image = Downsample(raster, ss);
  result.camera = camera;
  DrawOverlays(scene, camera, &result.image);
  return result;
}

RenderResult RenderScene(const Scene& scene, const RenderOptions& options) {
  OffscreenRenderer renderer;
  return renderer.Render(scene, options);
}

}  // namespace spine
