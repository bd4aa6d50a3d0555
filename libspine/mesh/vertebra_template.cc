#include "mesh/vertebra_template.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <vector>

#include "core/units.h"
#include "mesh/implicit_surface.h"

namespace spine {
namespace {

using units::kPi;
constexpr double kMm = 1e-3;
double Deg(double deg) { return deg * kPi / 180.0; }

// ---- primitives: approximate signed distances, m (negative inside) --------

// First-order distance (e - 1) / |grad e| of a level function e that is 1 on
// the surface; accurate near the surface, bounded inside.
double FirstOrderDistance(double e, double grad_norm, double fallback) {
  if (!(grad_norm > 1e-12)) return fallback;
  return (e - 1.0) / grad_norm;
}

// A capsule with elliptic cross-sections: segment a -> b, cross-section
// semi-axes r1 (along w1) and r2 (along w2) varying linearly from a to b,
// hemi-ellipsoidal caps of axial radius min(r1, r2).
struct EllipticCapsule {
  Eigen::Vector3d a;
  Eigen::Vector3d b;
  Eigen::Vector3d w1;  // unit, orthogonal to b - a
  Eigen::Vector3d w2;  // unit, orthogonal to b - a and w1
  double r1a, r2a, r1b, r2b;
  Eigen::Vector3d u = Eigen::Vector3d::Zero();  // unit axis, set by Prepare
  double length = 0.0;

  EllipticCapsule& Prepare() {
    length = (b - a).norm();
    u = (b - a) / length;
    return *this;
  }
  double operator()(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d q = p - a;
    const double s = q.dot(u);
    const double t = std::clamp(s / length, 0.0, 1.0);
    const double r1 = r1a + t * (r1b - r1a);
    const double r2 = r2a + t * (r2b - r2a);
    const double rc = std::min(r1, r2);
    const double y0 = (s - t * length) / rc;
    const double y1 = q.dot(w1) / r1;
    const double y2 = q.dot(w2) / r2;
    const double e = std::sqrt(y0 * y0 + y1 * y1 + y2 * y2);
    if (e < 1e-12) return -rc;
    const double g0 = y0 / rc;
    const double g1 = y1 / r1;
    const double g2 = y2 / r2;
    return FirstOrderDistance(e, std::sqrt(g0 * g0 + g1 * g1 + g2 * g2) / e, -rc);
  }
  Eigen::AlignedBox3d Box() const {
    const double r = std::max({r1a, r2a, r1b, r2b});
    Eigen::AlignedBox3d box(a);
    box.extend(b);
    return Eigen::AlignedBox3d(box.min() - Eigen::Vector3d::Constant(r),
                               box.max() + Eigen::Vector3d::Constant(r));
  }
};

// Frame helper: w1, w2 orthogonal to the axis a -> b, w2 as close as
// possible to `up`.
EllipticCapsule MakeCapsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                            const Eigen::Vector3d& up, double r_side_a, double r_up_a,
                            double r_side_b, double r_up_b) {
  const Eigen::Vector3d u = (b - a).normalized();
  Eigen::Vector3d w2 = up - up.dot(u) * u;
  w2.normalize();
  const Eigen::Vector3d w1 = w2.cross(u);
  EllipticCapsule capsule{a, b, w1, w2, r_side_a, r_up_a, r_side_b, r_up_b};
  return capsule.Prepare();
}

// The vertebral body: elliptic cylinder (semi-axes a on X, b on Y) of
// height h, narrowed at mid-height by `waist`, rims rounded by `rim`.
struct VertebralBody {
  double a, b, h, waist, rim;

  double Narrowing(double z) const {
    const double v = std::min(1.0, 4.0 * z * z / (h * h));
    return 1.0 - waist * (1.0 - v);
  }
  double operator()(const Eigen::Vector3d& p) const {
    const double s = Narrowing(p.z());
    const double A = a * s;
    const double B = b * s;
    const double e = std::hypot(p.x() / A, p.y() / B);
    const double g = e < 1e-12 ? 0.0 : std::hypot(p.x() / (A * A), p.y() / (B * B)) / e;
    const double d_radial = FirstOrderDistance(e, g, -std::min(A, B));
    const double d_axial = std::abs(p.z()) - 0.5 * h;
    // Round the rims: distance to the solid shrunk by `rim`, minus rim.
    const double dr = d_radial + rim;
    const double dz = d_axial + rim;
    return std::min(std::max(dr, dz), 0.0) + std::hypot(std::max(dr, 0.0), std::max(dz, 0.0)) - rim;
  }
  Eigen::AlignedBox3d Box() const {
    return Eigen::AlignedBox3d(Eigen::Vector3d(-a, -b, -0.5 * h), Eigen::Vector3d(a, b, 0.5 * h));
  }
};

// A part placed in a frame: p_local = R^T (p - origin).
template <typename Part>
struct InFrame {
  Part part;
  Eigen::Matrix3d R;  // columns: the part's axes
  Eigen::Vector3d origin;
  double operator()(const Eigen::Vector3d& p) const { return part(R.transpose() * (p - origin)); }
  Eigen::AlignedBox3d Box() const {
    const Eigen::AlignedBox3d local = part.Box();
    Eigen::AlignedBox3d box;
    for (int c = 0; c < 8; ++c) {
      const auto corner = static_cast<Eigen::AlignedBox3d::CornerType>(c);
      box.extend(Eigen::Vector3d(origin + R * local.corner(corner)));
    }
    return box;
  }
};

// Closest point of triangle (a, b, c) to p (Ericson, Real-Time Collision
// Detection, 5.1.5).
Eigen::Vector3d ClosestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                       const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a;
  const Eigen::Vector3d ac = c - a;
  const Eigen::Vector3d ap = p - a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  }
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// A plate: the points within `half_thickness` of triangle (a, b, c).
struct ThickTriangle {
  Eigen::Vector3d a, b, c;
  double half_thickness;
  double operator()(const Eigen::Vector3d& p) const {
    return (p - ClosestPointOnTriangle(p, a, b, c)).norm() - half_thickness;
  }
  Eigen::AlignedBox3d Box() const {
    Eigen::AlignedBox3d box(a);
    box.extend(b);
    box.extend(c);
    const Eigen::Vector3d r = Eigen::Vector3d::Constant(half_thickness);
    return Eigen::AlignedBox3d(box.min() - r, box.max() + r);
  }
};

// Polynomial smooth minimum (Quilez): equals min(a, b) when |a - b| >= k and
// adds a fillet of about k/4 where the two parts meet.
double SmoothMin(double a, double b, double k) {
  const double h = std::max(k - std::abs(a - b), 0.0) / k;
  return std::min(a, b) - 0.25 * k * h * h;
}

// A smooth union of parts with the box that holds it. A part is evaluated
// only within kCullMargin of its bounding box: farther away it is outside
// by more than the blend reaches (its value there exceeds the blend radius
// even for the flattest part, whose first-order distance underestimates by
// at most its axis ratio, about 4), so it could change neither the sign nor
// the fillets of the union; skipping it makes the field about 3x cheaper.
class SmoothUnion {
 public:
  explicit SmoothUnion(double blend) : blend_(blend), margin_(2.0 * blend + 3.0 * kMm) {}
  template <typename Part>
  void Add(const Part& part) {
    parts_.push_back(part);
    const Eigen::AlignedBox3d box = part.Box();
    box_.extend(box);
    const Eigen::Vector3d m = Eigen::Vector3d::Constant(margin_);
    reach_.emplace_back(box.min() - m, box.max() + m);
  }
  double operator()(const Eigen::Vector3d& p) const {
    double f = margin_;  // outside every part's reach: well outside the solid
    bool first = true;
    for (size_t i = 0; i < parts_.size(); ++i) {
      if (!reach_[i].contains(p)) continue;
      const double g = parts_[i](p);
      f = first ? g : SmoothMin(f, g, blend_);
      first = false;
    }
    return f;
  }
  Eigen::AlignedBox3d Box() const {
    const Eigen::Vector3d margin = Eigen::Vector3d::Constant(blend_);
    return Eigen::AlignedBox3d(box_.min() - margin, box_.max() + margin);
  }

 private:
  double blend_;
  double margin_;
  std::vector<std::function<double(const Eigen::Vector3d&)>> parts_;
  std::vector<Eigen::AlignedBox3d> reach_;
  Eigen::AlignedBox3d box_;
};

// ---- the representative shapes ----------------------------------------------

// Chosen for the mean adult dimensions (ref_depth_mm, ref_width_mm: the
// endplate depth and width of share/anatomy/vertebral_dimensions.csv),
// millimetres and degrees; see docs/meshes.md.
struct ShapeRow {
  double ref_depth_mm, ref_width_mm;
  double pedicle_width, canal_depth, spinous_length, spinous_angle_deg, spinous_height;
  double transverse_span, transverse_posterior_deg, transverse_cephalad_deg, transverse_height,
      transverse_thickness;
};

constexpr std::array<ShapeRow, kNumVertebrae> kShapes = {{
    // depth width | ped.w canal | SP len ang height | TP span post up height thick
    {15.5, 26.0, 8.5, 15.0, 32, 20, 9, 75, 15, 10, 9, 8},     // T1
    {16.5, 25.5, 7.5, 14.5, 34, 30, 9, 70, 20, 12, 9, 8},     // T2
    {17.5, 25.0, 6.0, 14.5, 35, 40, 9, 66, 25, 15, 9, 8},     // T3
    {19.0, 25.0, 5.0, 14.5, 37, 50, 9, 64, 30, 15, 9, 8},     // T4
    {21.0, 26.0, 5.0, 14.5, 38, 55, 9, 63, 30, 15, 9, 8},     // T5
    {23.0, 27.0, 5.0, 14.5, 38, 60, 9, 62, 30, 15, 9, 8},     // T6
    {25.0, 28.0, 5.5, 14.5, 38, 60, 9, 62, 30, 15, 9, 8},     // T7
    {26.0, 29.5, 6.0, 14.5, 38, 58, 10, 61, 30, 15, 9, 8},    // T8
    {27.0, 31.0, 6.5, 14.5, 37, 55, 10, 60, 30, 15, 9, 8},    // T9
    {28.0, 33.0, 7.0, 15.0, 35, 45, 11, 58, 30, 12, 9, 8},    // T10
    {29.5, 36.0, 8.0, 16.0, 32, 35, 12, 52, 25, 8, 9, 7},     // T11
    {30.5, 38.5, 8.0, 17.0, 30, 25, 14, 45, 20, 5, 8, 6},     // T12
    {32.0, 41.0, 8.5, 18.0, 30, 15, 18, 68, 15, 0, 10, 5},    // L1
    {33.5, 43.0, 9.0, 18.0, 31, 12, 19, 78, 12, 0, 10, 5},    // L2
    {34.5, 45.0, 10.5, 17.5, 31, 10, 19, 88, 10, 0, 10, 5},   // L3
    {35.0, 47.0, 13.0, 17.5, 29, 10, 18, 84, 10, 5, 11, 6},   // L4
    {35.0, 49.0, 17.0, 18.0, 24, 15, 16, 90, 10, 15, 13, 8},  // L5
}};

void CheckDimensions(const VertebraDimensions& d) {
  for (double v : {d.body_height_m, d.endplate_depth_m, d.endplate_width_m, d.pedicle_spacing_m,
                   d.pedicle_height_m}) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      throw std::invalid_argument(
          "GenerateVertebraTemplate: dimensions must be positive and finite");
    }
  }
}

}  // namespace

bool VertebraShape::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  const std::array<std::pair<const char*, double>, 13> positive = {{
      {"pedicle_width_m", pedicle_width_m},
      {"pedicle_extension_m", pedicle_extension_m},
      {"canal_depth_m", canal_depth_m},
      {"lamina_thickness_m", lamina_thickness_m},
      {"lamina_height_m", lamina_height_m},
      {"spinous_length_m", spinous_length_m},
      {"spinous_height_m", spinous_height_m},
      {"spinous_thickness_m", spinous_thickness_m},
      {"transverse_span_m", transverse_span_m},
      {"transverse_height_m", transverse_height_m},
      {"transverse_thickness_m", transverse_thickness_m},
      {"articular_radius_m", articular_radius_m},
      {"body_rim_radius_m", body_rim_radius_m},
  }};
  for (const auto& [name, value] : positive) {
    if (!(value > 0.0) || !std::isfinite(value)) {
      return fail(std::string(name) + " must be positive");
    }
  }
  for (double angle :
       {spinous_angle_rad, transverse_posterior_angle_rad, transverse_cephalad_angle_rad}) {
    if (!(std::abs(angle) < 0.5 * kPi)) return fail("angles must lie in (-pi/2, pi/2)");
  }
  if (!(body_waist_fraction >= 0.0 && body_waist_fraction < 0.5)) {
    return fail("body_waist_fraction must lie in [0, 0.5)");
  }
  return true;
}

bool TemplateMeshOptions::IsValid(std::string* error) const {
  if (!(grid_spacing_m > 0.0 && grid_spacing_m <= 5e-3)) {
    if (error) *error = "grid_spacing_m must lie in (0, 5 mm]";
    return false;
  }
  if (!(blend_radius_m > 0.0 && blend_radius_m <= 2e-2)) {
    if (error) *error = "blend_radius_m must lie in (0, 20 mm]";
    return false;
  }
  return true;
}

bool PelvisTemplateOptions::IsValid(std::string* error) const {
  if (!cephalad.allFinite() || !(cephalad.norm() > 0.0)) {
    if (error) *error = "cephalad must be a non-zero finite vector";
    return false;
  }
  if (!(grid_spacing_m > 0.0 && grid_spacing_m <= 1e-2)) {
    if (error) *error = "grid_spacing_m must lie in (0, 10 mm]";
    return false;
  }
  if (!(blend_radius_m > 0.0 && blend_radius_m <= 3e-2)) {
    if (error) *error = "blend_radius_m must lie in (0, 30 mm]";
    return false;
  }
  return true;
}

VertebraShape DefaultVertebraShape(Level level, const VertebraDimensions& d) {
  if (level < 0 || level >= kNumVertebrae) {
    throw std::invalid_argument("DefaultVertebraShape: bad level");
  }
  const ShapeRow& r = kShapes[level];
  const double scale =
      (d.endplate_depth_m + d.endplate_width_m) / ((r.ref_depth_mm + r.ref_width_mm) * kMm);
  const double mm = kMm * scale;
  const bool lumbar = !IsThoracic(level);
  VertebraShape s;
  s.pedicle_width_m = r.pedicle_width * mm;
  s.pedicle_extension_m = 5.0 * mm;
  s.canal_depth_m = r.canal_depth * mm;
  s.lamina_thickness_m = (lumbar ? 6.0 : 5.0) * mm;
  s.lamina_height_m = 0.8 * d.body_height_m;
  s.spinous_length_m = r.spinous_length * mm;
  s.spinous_angle_rad = Deg(r.spinous_angle_deg);
  s.spinous_height_m = r.spinous_height * mm;
  s.spinous_thickness_m = (lumbar ? 6.0 : 5.0) * mm;
  s.transverse_span_m = r.transverse_span * mm;
  s.transverse_posterior_angle_rad = Deg(r.transverse_posterior_deg);
  s.transverse_cephalad_angle_rad = Deg(r.transverse_cephalad_deg);
  s.transverse_height_m = r.transverse_height * mm;
  s.transverse_thickness_m = r.transverse_thickness * mm;
  s.articular_radius_m = (lumbar ? 4.5 : 3.5) * mm;
  return s;
}

TriangleMesh GenerateVertebraTemplate(Level level, const VertebraDimensions& d,
                                      const TemplateMeshOptions& options) {
  return GenerateVertebraTemplate(d, DefaultVertebraShape(level, d), options);
}

TriangleMesh GenerateVertebraTemplate(const VertebraDimensions& d, const VertebraShape& shape,
                                      const TemplateMeshOptions& options) {
  CheckDimensions(d);
  std::string error;
  if (!shape.IsValid(&error)) throw std::invalid_argument("VertebraShape: " + error);
  if (!options.IsValid(&error)) throw std::invalid_argument("TemplateMeshOptions: " + error);

  const double h = d.body_height_m;
  const double a = 0.5 * d.endplate_depth_m;
  const double b = 0.5 * d.endplate_width_m;
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d Z = Eigen::Vector3d::UnitZ();

  SmoothUnion solid(options.blend_radius_m);
  const VertebralBody body{a, b, h, shape.body_waist_fraction, shape.body_rim_radius_m};
  solid.Add(body);

  // Pedicle landmarks as in LandmarksFromFrame: 4 mm behind the body's
  // posterior extremity, at +-spacing/2, centred 0.1 h above the body centre,
  // height pedicle_height: the superior and inferior tips lie on the rod.
  const double x_landmark = -a - 4.0 * kMm;
  const double y_pedicle = 0.5 * d.pedicle_spacing_m;
  const double z_pedicle = 0.1 * h;
  const double x_pedicle_end = x_landmark - shape.pedicle_extension_m;
  // The pedicle starts 2 mm inside the body wall, its anterior cap never in
  // front of the body's posterior half (at T1 the pedicles lie lateral to
  // the body), and at least 1 mm in front of the landmarks.
  const double wall =
      y_pedicle < b * body.Narrowing(z_pedicle)
          ? a * body.Narrowing(z_pedicle) *
                std::sqrt(1.0 - std::pow(y_pedicle / (b * body.Narrowing(z_pedicle)), 2))
          : 0.0;
  const double x_pedicle_start = std::max(
      std::min(-wall + 2.0 * kMm, -0.5 * a - 0.5 * shape.pedicle_width_m), x_landmark + 1.0 * kMm);
  // Laminae meet on the midline behind the canal.
  const double x_midline = -a - shape.canal_depth_m - 0.5 * shape.lamina_thickness_m;
  const double z_lamina = z_pedicle - 0.05 * h;
  const double z_midline = z_pedicle - 0.15 * h;
  const Eigen::Vector3d midline(x_midline, 0.0, z_midline);

  for (const double side : {1.0, -1.0}) {
    const double y = side * y_pedicle;
    // Pedicle: elliptic rod along -X, pedicle_width x pedicle_height.
    solid.Add(MakeCapsule(Eigen::Vector3d(x_pedicle_start, y, z_pedicle),
                          Eigen::Vector3d(x_pedicle_end, y, z_pedicle), Z,
                          0.5 * shape.pedicle_width_m, 0.5 * d.pedicle_height_m,
                          0.5 * shape.pedicle_width_m, 0.5 * d.pedicle_height_m));
    // Lamina: a plate from the pedicle's end to the midline.
    const Eigen::Vector3d junction(x_pedicle_end, y, z_lamina);
    solid.Add(MakeCapsule(junction, midline, Z, 0.5 * shape.lamina_thickness_m,
                          0.5 * shape.lamina_height_m, 0.5 * shape.lamina_thickness_m,
                          0.5 * shape.lamina_height_m));
    // Transverse process from the pedicle-lamina junction, laterally,
    // turned back and up by its angles; the tip reaches |y| = span / 2.
    const double cp = std::cos(shape.transverse_posterior_angle_rad);
    const double sp = std::sin(shape.transverse_posterior_angle_rad);
    const double cu = std::cos(shape.transverse_cephalad_angle_rad);
    const double su = std::sin(shape.transverse_cephalad_angle_rad);
    const Eigen::Vector3d tp_dir(-sp * cu, side * cp * cu, su);
    const Eigen::Vector3d tp_start(x_pedicle_end, side * (y_pedicle + 0.25 * shape.pedicle_width_m),
                                   z_pedicle + 0.05 * h);
    const double tip_radius =
        0.5 * 0.85 * std::min(shape.transverse_height_m, shape.transverse_thickness_m);
    const double tp_length =
        std::max((0.5 * shape.transverse_span_m - std::abs(tp_start.y())) / (cp * cu) - tip_radius,
                 2.0 * kMm);
    solid.Add(MakeCapsule(tp_start, tp_start + tp_length * tp_dir, Z,
                          0.5 * shape.transverse_thickness_m, 0.5 * shape.transverse_height_m,
                          0.85 * 0.5 * shape.transverse_thickness_m,
                          0.85 * 0.5 * shape.transverse_height_m));
    // Articular processes: superior ones rise above the upper endplate from
    // the pedicle's end, inferior ones hang below the lower endplate from
    // the laminae.
    const double r = shape.articular_radius_m;
    solid.Add(MakeCapsule(Eigen::Vector3d(x_pedicle_end, y, z_pedicle),
                          Eigen::Vector3d(x_pedicle_end - 2.0 * kMm, y, 0.5 * h + 1.0 * kMm), X, r,
                          r, r, r));
    const Eigen::Vector3d inferior_top = junction + 0.35 * (midline - junction);
    const Eigen::Vector3d inferior_bottom(inferior_top.x() - 2.0 * kMm, inferior_top.y(),
                                          -0.5 * h - 0.15 * h);
    solid.Add(MakeCapsule(inferior_top, inferior_bottom, X, r, r, r, r));
  }
  // Spinous process from the laminae junction, posterior and caudal.
  const Eigen::Vector3d sp_dir(-std::cos(shape.spinous_angle_rad), 0.0,
                               -std::sin(shape.spinous_angle_rad));
  solid.Add(MakeCapsule(midline + 2.0 * kMm * X, midline + shape.spinous_length_m * sp_dir, Z,
                        0.5 * shape.spinous_thickness_m, 0.5 * shape.spinous_height_m,
                        0.5 * shape.spinous_thickness_m, 0.8 * 0.5 * shape.spinous_height_m));

  return ExtractIsoSurface(std::cref(solid), solid.Box(), options.grid_spacing_m);
}

TriangleMesh GeneratePelvisTemplate(const PelvisLandmarks& pelvis,
                                    const PelvisTemplateOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("PelvisTemplateOptions: " + error);
  const Eigen::Vector3d& S = pelvis.sacral_plateau_centre;
  const Eigen::Vector3d lateral = (pelvis.iliac_crest_left - pelvis.iliac_crest_right) +
                                  (pelvis.acetabulum_left - pelvis.acetabulum_right);
  const double hip_distance = (pelvis.acetabulum_left - pelvis.acetabulum_right).norm();
  if (!(lateral.norm() > 1e-3) || !(hip_distance > 1e-2)) {
    throw std::invalid_argument("GeneratePelvisTemplate: left and right landmarks coincide");
  }
  // Pelvic frame P: Y left, Z cephalad (orthogonal to Y), X = Y x Z anterior.
  const Eigen::Vector3d Yp = lateral.normalized();
  Eigen::Vector3d Zp = options.cephalad - options.cephalad.dot(Yp) * Yp;
  if (!(Zp.norm() > 1e-6)) {
    throw std::invalid_argument("GeneratePelvisTemplate: cephalad is left-right");
  }
  Zp.normalize();
  const Eigen::Vector3d Xp = Yp.cross(Zp);
  const double k = hip_distance / 0.17;  // reference shape: hip centres 0.17 m apart
  auto at = [&](const Eigen::Vector3d& origin, double x, double y, double z) -> Eigen::Vector3d {
    return origin + k * (x * Xp + y * Yp + z * Zp);
  };

  SmoothUnion solid(options.blend_radius_m * k);
  // S1 body: an elliptic column whose flat top is the sacral plateau.
  Eigen::Matrix3d R_GP;
  R_GP << Xp, Yp, Zp;
  const double s1_height = 0.030 * k;
  solid.Add(InFrame<VertebralBody>{VertebralBody{0.017 * k, 0.025 * k, s1_height, 0.0, 0.002 * k},
                                   R_GP, S - 0.5 * s1_height * Zp});
  // The remaining sacrum, down and back, tapering; and the alae.
  solid.Add(MakeCapsule(at(S, -0.005, 0, -0.030), at(S, -0.045, 0, -0.105), Xp, 0.040 * k,
                        0.014 * k, 0.010 * k, 0.006 * k));
  solid.Add(MakeCapsule(at(S, -0.010, -0.050, -0.022), at(S, -0.010, 0.050, -0.022), Zp, 0.012 * k,
                        0.012 * k, 0.012 * k, 0.012 * k));
  const Eigen::Vector3d symphysis =
      at(0.5 * (pelvis.acetabulum_left + pelvis.acetabulum_right), 0.050, 0, -0.015);
  const double half_thickness = 0.005 * k;
  for (int side : {1, -1}) {
    const Eigen::Vector3d& crest = side > 0 ? pelvis.iliac_crest_left : pelvis.iliac_crest_right;
    const Eigen::Vector3d& hip = side > 0 ? pelvis.acetabulum_left : pelvis.acetabulum_right;
    // Iliac wing: two plates, sacroiliac joint - crest tip - acetabulum and
    // crest tip - anterior superior iliac spine - acetabulum; the crest
    // tip is the highest point, the plate surface passes through it.
    const Eigen::Vector3d si_joint = at(S, -0.025, side * 0.050, -0.030);
    const Eigen::Vector3d crest_top = crest - half_thickness * Zp;
    const Eigen::Vector3d asis = at(crest, 0.055, -side * 0.010, -0.030);
    const Eigen::Vector3d wing_base = at(hip, -0.010, 0, 0.020);
    solid.Add(ThickTriangle{si_joint, crest_top, wing_base, half_thickness});
    solid.Add(ThickTriangle{crest_top, asis, wing_base, half_thickness});
    // Acetabular region around the hip joint centre.
    solid.Add(MakeCapsule(at(hip, -0.004, 0, 0), at(hip, 0.004, 0, 0), Zp, 0.024 * k, 0.024 * k,
                          0.024 * k, 0.024 * k));
    // Superior pubic ramus to the symphysis; ischium down and back; the
    // inferior ramus closes the obturator ring.
    const Eigen::Vector3d ischial_tuberosity = at(hip, -0.015, -side * 0.010, -0.055);
    solid.Add(MakeCapsule(hip, at(symphysis, 0, side * 0.003, 0), Zp, 0.008 * k, 0.010 * k,
                          0.008 * k, 0.012 * k));
    solid.Add(MakeCapsule(hip, ischial_tuberosity, Xp, 0.011 * k, 0.011 * k, 0.012 * k, 0.012 * k));
    solid.Add(MakeCapsule(ischial_tuberosity, at(symphysis, 0, side * 0.003, -0.025), Zp, 0.006 * k,
                          0.008 * k, 0.006 * k, 0.010 * k));
  }
  return ExtractIsoSurface(std::cref(solid), solid.Box(), options.grid_spacing_m);
}

}  // namespace spine
