#include "phantom/skin_surface.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "mesh/vertebra_template.h"

namespace spine {
namespace {

// Key sections: 0 = C7 (above T1), 1..17 = T1..L5, 18 and 19 over the sacrum.
constexpr int kNumKeySections = kNumVertebrae + 3;
// Skin influences: Gaussian over levels, SD in levels, cut at +-kInfluenceReach.
constexpr double kInfluenceSdLevels = 0.8;
constexpr int kInfluenceReach = 2;

double Lerp(double a, double b, double t) { return a + (b - a) * std::clamp(t, 0.0, 1.0); }

// 0 at T10 and above, 1 at L2 and below (the thoracolumbar transition).
double LumbarFraction(Level v) { return std::clamp((v - 9) / 4.0, 0.0, 1.0); }

struct KeySection {
  Eigen::Vector3d centre_G_m;  // skin midline point
  double half_width_m, groove_m, hump_m;
  int hump_side;
};

// Posterior offset of the back at lateral coordinate u (m, + = left) from
// the midline point, m (+ = posterior).
double BackProfile(const KeySection& s, const SkinSurfaceOptions& o, double u) {
  const double W = s.half_width_m;
  const double q = u / W;
  double b = s.groove_m * (1.0 - std::exp(-(u / o.groove_width_m) * (u / o.groove_width_m)));
  b -= o.lateral_falloff_m * (1.0 - std::sqrt(1.0 - 0.96 * q * q));
  if (s.hump_side != 0 && u * s.hump_side > 0.0) {
    const double r = (std::abs(u) - 0.45 * W) / (0.22 * W);
    b += s.hump_m * std::exp(-r * r);
  }
  return b;
}

// Ring of 2n points (back from left edge to right edge, then front from
// right to left): counter-clockwise about +Z seen from above.
Eigen::Matrix3Xd Ring(const KeySection& s, const SkinSurfaceOptions& o) {
  const int n = o.lateral_samples;
  const Eigen::Vector3d e_post = -Eigen::Vector3d::UnitX(), e_left = Eigen::Vector3d::UnitY();
  Eigen::Matrix3Xd ring(3, 2 * n);
  for (int i = 0; i < n; ++i) {
    const double u = s.half_width_m * (1.0 - 2.0 * i / (n - 1));
    ring.col(i) = s.centre_G_m + u * e_left + BackProfile(s, o, u) * e_post;
    ring.col(2 * n - 1 - i) = s.centre_G_m + u * e_left - o.slab_thickness_m * e_post;
  }
  return ring;
}

}  // namespace

bool SkinSurfaceOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = "SkinSurfaceOptions: " + m;
    return false;
  };
  for (double x : {thoracic_depth_m, lumbar_depth_m, shoulder_half_width_m, waist_half_width_m,
                   pelvis_half_width_m, groove_width_m, slab_thickness_m}) {
    if (!(x > 0.0) || !std::isfinite(x)) return fail("lengths must be positive and finite");
  }
  for (double x : {thoracic_groove_m, lumbar_groove_m, lateral_falloff_m, rib_hump_m_per_rad}) {
    if (!(x >= 0.0) || !std::isfinite(x)) return fail("groove, falloff and hump must be >= 0");
  }
  if (lateral_falloff_m + std::max(thoracic_groove_m, lumbar_groove_m) >= slab_thickness_m) {
    return fail("slab_thickness_m must exceed the lateral falloff plus the groove");
  }
  if (lateral_samples < 5 || lateral_samples % 2 == 0)
    return fail("lateral_samples must be odd and >= 5");
  if (rings_per_interval < 1 || rings_per_interval > 20)
    return fail("rings_per_interval must be in 1..20");
  return true;
}

Eigen::Vector3d SpinousTip_V(Level level, const VertebraDimensions& d) {
  // The construction of mesh/vertebra_template.cc: laminae junction on the
  // midline behind the canal, spinous axis posterior and caudal from it.
  const VertebraShape shape = DefaultVertebraShape(level, d);
  const double a = 0.5 * d.endplate_depth_m, h = d.body_height_m;
  const double x_midline = -a - shape.canal_depth_m - 0.5 * shape.lamina_thickness_m;
  const double z_midline = 0.1 * h - 0.15 * h;
  return Eigen::Vector3d(x_midline - shape.spinous_length_m * std::cos(shape.spinous_angle_rad),
                         0.0,
                         z_midline - shape.spinous_length_m * std::sin(shape.spinous_angle_rad));
}

SkinSurface GenerateSkinSurface(const std::array<Eigen::Isometry3d, kNumVertebrae>& X_G_V,
                                const MorphometryTable& morphometry, double size_scale,
                                const SkinSurfaceOptions& o) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument(error);
  if (!(size_scale > 0.0) || !std::isfinite(size_scale)) {
    throw std::invalid_argument("GenerateSkinSurface: size_scale must be positive");
  }
  SkinSurface skin;
  skin.X_G_V = X_G_V;
  for (Level v = 0; v < kNumVertebrae; ++v) {
    VertebraDimensions d = morphometry[v];
    for (double* x : {&d.body_height_m, &d.endplate_depth_m, &d.endplate_width_m,
                      &d.disc_height_below_m, &d.pedicle_spacing_m, &d.pedicle_height_m}) {
      *x *= size_scale;
    }
    skin.spinous_tip_G_m[v] = X_G_V[v] * SpinousTip_V(v, d);
  }
  const Eigen::Vector3d e_post = -Eigen::Vector3d::UnitX();
  std::array<KeySection, kNumKeySections> key;
  for (Level v = 0; v < kNumVertebrae; ++v) {
    const double lf = LumbarFraction(v);
    const double depth = Lerp(o.thoracic_depth_m, o.lumbar_depth_m, lf);
    // Depth along the posterior normal of the spinous line (sagittal slope).
    const Eigen::Vector3d up = (skin.spinous_tip_G_m[std::max(v - 1, 0)] -
                                skin.spinous_tip_G_m[std::min(v + 1, kNumVertebrae - 1)])
                                   .normalized();
    const Eigen::Vector3d n = (e_post - e_post.dot(up) * up).normalized();
    skin.soft_tissue_depth_m[v] = depth;
    skin.midline_G_m[v] = skin.spinous_tip_G_m[v] + depth * n;
    double w = o.shoulder_half_width_m;
    if (v > 5) w = Lerp(o.shoulder_half_width_m, o.waist_half_width_m, (v - 5) / 6.0);
    if (v > 11) w = Lerp(o.waist_half_width_m, o.pelvis_half_width_m, (v - 11) / 5.0);
    skin.half_width_m[v] = size_scale * w;
    // Axial rotation of the vertebra about G's Z: + when its anterior axis
    // turns to the left (body rotated toward a left convexity).
    const Eigen::Vector3d x_axis = X_G_V[v].linear().col(0);
    const double theta = std::atan2(x_axis.y(), x_axis.x());
    const double rib_weight = v <= 9 ? 1.0 : v == 10 ? 0.5 : v == 11 ? 0.2 : 0.0;
    skin.rib_hump_m[v] = size_scale * o.rib_hump_m_per_rad * std::abs(theta) * rib_weight;
    skin.rib_hump_side[v] = skin.rib_hump_m[v] > 0.0 ? (theta > 0.0 ? +1 : -1) : 0;
    key[v + 1] = {skin.midline_G_m[v], skin.half_width_m[v],
                  Lerp(o.thoracic_groove_m, o.lumbar_groove_m, lf), skin.rib_hump_m[v],
                  skin.rib_hump_side[v]};
  }
  // C7 above T1 and two sections over the sacrum, extrapolated.
  key[0] = key[1];
  key[0].centre_G_m = key[1].centre_G_m + 0.8 * (key[1].centre_G_m - key[2].centre_G_m);
  key[0].hump_m = 0.0;
  key[0].hump_side = 0;
  for (int k = kNumVertebrae + 1; k < kNumKeySections; ++k) {
    key[k] = key[k - 1];
    key[k].centre_G_m =
        key[k - 1].centre_G_m + (key[kNumVertebrae].centre_G_m - key[kNumVertebrae - 1].centre_G_m);
  }
  std::vector<Eigen::Matrix3Xd> key_rings;
  for (const KeySection& s : key) key_rings.push_back(Ring(s, o));

  // Loft: Catmull-Rom through the key rings (end rings repeated).
  const int m = 2 * o.lateral_samples;
  std::vector<Eigen::Matrix3Xd> rings;
  for (int k = 0; k + 1 < kNumKeySections; ++k) {
    const Eigen::Matrix3Xd& P0 = key_rings[std::max(k - 1, 0)];
    const Eigen::Matrix3Xd& P1 = key_rings[k];
    const Eigen::Matrix3Xd& P2 = key_rings[k + 1];
    const Eigen::Matrix3Xd& P3 = key_rings[std::min(k + 2, kNumKeySections - 1)];
    for (int r = 0; r < o.rings_per_interval; ++r) {
      const double t = static_cast<double>(r) / o.rings_per_interval;
      rings.push_back(0.5 *
                      (2.0 * P1 + (P2 - P0) * t + (2.0 * P0 - 5.0 * P1 + 4.0 * P2 - P3) * (t * t) +
                       (3.0 * P1 - P0 - 3.0 * P2 + P3) * (t * t * t)));
    }
  }
  rings.push_back(key_rings.back());
  // Rings run from C7 (top) down; the side faces need the lower ring first.
  const int num_rings = static_cast<int>(rings.size());
  TriangleMesh& mesh = skin.mesh_G;
  mesh.vertices_m.resize(3, num_rings * m);
  for (int r = 0; r < num_rings; ++r) mesh.vertices_m.middleCols(r * m, m) = rings[r];
  const int n = o.lateral_samples;
  const int num_faces = 2 * m * (num_rings - 1) + 2 * 2 * (n - 1);
  mesh.faces.resize(3, num_faces);
  int f = 0;
  auto add = [&](int a, int b, int c) { mesh.faces.col(f++) = Eigen::Vector3i(a, b, c); };
  for (int r = 0; r + 1 < num_rings; ++r) {
    const int lower = (r + 1) * m, upper = r * m;
    for (int i = 0; i < m; ++i) {
      const int j = (i + 1) % m;
      add(lower + i, lower + j, upper + j);
      add(lower + i, upper + j, upper + i);
    }
  }
  // Caps: vertical strips between the back point i and the front point
  // 2n-1-i at the same lateral coordinate; top (ring 0) faces up, bottom down.
  const int top = 0, bottom = (num_rings - 1) * m;
  for (int i = 0; i + 1 < n; ++i) {
    const int b0 = i, b1 = i + 1, f0 = 2 * n - 1 - i, f1 = 2 * n - 2 - i;
    add(top + b0, top + b1, top + f1);
    add(top + b0, top + f1, top + f0);
    add(bottom + b0, bottom + f1, bottom + b1);
    add(bottom + b0, bottom + f0, bottom + f1);
  }
  return skin;
}

std::vector<SkinInfluence> SkinInfluences(const SkinSurface& skin, const Eigen::Vector3d& p_G_m) {
  // Continuous level coordinate s from the height between midline points.
  double s = 0.0;
  const double z = p_G_m.z();
  if (z >= skin.midline_G_m[0].z()) {
    s = 0.0;
  } else if (z <= skin.midline_G_m[kNumVertebrae - 1].z()) {
    s = kNumVertebrae - 1;
  } else {
    for (Level v = 0; v + 1 < kNumVertebrae; ++v) {
      const double z0 = skin.midline_G_m[v].z(), z1 = skin.midline_G_m[v + 1].z();
      if (z <= z0 && z >= z1) {
        s = v + (z0 - z) / (z0 - z1);
        break;
      }
    }
  }
  std::vector<SkinInfluence> influences;
  double sum = 0.0;
  const int centre = static_cast<int>(std::lround(s));
  for (int v = std::max(0, centre - kInfluenceReach);
       v <= std::min(kNumVertebrae - 1, centre + kInfluenceReach); ++v) {
    const double q = (v - s) / kInfluenceSdLevels;
    influences.push_back({v, std::exp(-0.5 * q * q)});
    sum += influences.back().weight;
  }
  for (SkinInfluence& i : influences) i.weight /= sum;
  return influences;
}

Eigen::Vector3d SkinPointInPose(const SkinSurface& skin,
                                const std::vector<SkinInfluence>& influences,
                                const Eigen::Vector3d& p_G_m,
                                const std::array<Eigen::Isometry3d, kNumVertebrae>& X_G_V_posed) {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (const SkinInfluence& i : influences) {
    p += i.weight * (X_G_V_posed[i.level] * (skin.X_G_V[i.level].inverse() * p_G_m));
  }
  return p;
}

}  // namespace spine
