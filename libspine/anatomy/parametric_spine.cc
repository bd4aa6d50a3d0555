#include "anatomy/parametric_spine.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>

namespace spine {
namespace {

// Frontal (toward +Y) and sagittal (toward +X) tilt increments of every
// functional unit going cephalad, and the axial rotation of every vertebra.
struct Profile {
  std::array<double, kNumJoints> frontal{};
  std::array<double, kNumJoints> sagittal{};
  std::array<double, kNumVertebrae> axial{};
};

// Distributes `total` over the units [upper, lower) with weights growing
// toward `apex`; unit j sits between vertebrae j and j + 1.
void Distribute(double total, Level upper, Level apex, Level lower, double concentration,
                std::array<double, kNumJoints>* increments) {
  std::array<double, kNumJoints> weight{};
  double sum = 0.0;
  const double span = std::max(1.0, 0.5 * (lower - upper));
  for (int j = upper; j < lower; ++j) {
    const double d = std::abs(j + 0.5 - apex) / span;
    weight[j] = 1.0 + (concentration - 1.0) * std::max(0.0, 1.0 - d);
    sum += weight[j];
  }
  for (int j = upper; j < lower; ++j) (*increments)[j] += total * weight[j] / sum;
}

Eigen::Matrix3d Orientation(double frontal, double sagittal, double axial) {
  // Z tilted toward +Y by `frontal` and toward +X by `sagittal`, then
  // rotated about its own axis by `axial` (X toward +Y for positive).
  return (Eigen::AngleAxisd(-frontal, Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(sagittal, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(axial, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

std::array<Eigen::Isometry3d, kNumVertebrae> Integrate(const Profile& p, double frontal0,
                                                       double sagittal0, const MorphometryTable& m,
                                                       double scale) {
  std::array<Eigen::Isometry3d, kNumVertebrae> X;
  double frontal = frontal0;
  double sagittal = sagittal0;
  const int l5 = kNumVertebrae - 1;
  X[l5] = Eigen::Isometry3d::Identity();
  X[l5].linear() = Orientation(frontal, sagittal, p.axial[l5]);
  for (int v = l5 - 1; v >= 0; --v) {
    frontal += p.frontal[v];
    sagittal += p.sagittal[v];
    X[v] = Eigen::Isometry3d::Identity();
    X[v].linear() = Orientation(frontal, sagittal, p.axial[v]);
    const Eigen::Vector3d t = (X[v].linear().col(2) + X[v + 1].linear().col(2)).normalized();
    const double step =
        scale * (0.5 * (m[v].body_height_m + m[v + 1].body_height_m) + m[v].disc_height_below_m);
    X[v].translation() = X[v + 1].translation() + step * t;
  }
  return X;
}

}  // namespace

VertebraLandmarks LandmarksFromFrame(const Eigen::Isometry3d& X, const VertebraDimensions& d) {
  VertebraLandmarks lm;
  auto at = [&](double x, double y, double z) -> Eigen::Vector3d {
    return X * Eigen::Vector3d(x, y, z);
  };
  const double h = d.body_height_m;
  lm.superior_endplate_centre = at(0, 0, 0.5 * h);
  lm.inferior_endplate_centre = at(0, 0, -0.5 * h);
  // Pedicles join the posterior wall of the body, in its upper part.
  const double x = -0.5 * d.endplate_depth_m - 0.004;
  const double y = 0.5 * d.pedicle_spacing_m;
  const double zc = 0.1 * h;
  const double dz = 0.5 * d.pedicle_height_m;
  lm.pedicle_left_superior = at(x, y, zc + dz);
  lm.pedicle_left_inferior = at(x, y, zc - dz);
  lm.pedicle_right_superior = at(x, -y, zc + dz);
  lm.pedicle_right_inferior = at(x, -y, zc - dz);
  return lm;
}

Patient GenerateParametricSpine(const ParametricSpineSpec& spec,
                                const MorphometryTable& morphometry) {
  if (!(spec.size_scale > 0.0)) throw std::invalid_argument("size_scale must be positive");
  Profile profile;
  Patient patient;
  patient.id = spec.id;
  for (const CoronalCurveSpec& c : spec.curves) {
    const CurveSegment& s = c.segment;
    if (!(s.upper_end < s.apex && s.apex < s.lower_end)) {
      throw std::invalid_argument("curve ends must bracket the apex");
    }
    const int sigma = ConvexSide(s.kind);
    // Convex toward sigma: going cephalad the tilt turns away from sigma.
    Distribute(-sigma * c.cobb_rad, s.upper_end, s.apex, s.lower_end, c.apex_concentration,
               &profile.frontal);
    for (Level v = s.upper_end; v <= s.lower_end; ++v) {
      const double half = v < s.apex ? s.apex - s.upper_end : s.lower_end - s.apex;
      profile.axial[v] += sigma * c.apical_rotation_rad * (1.0 - std::abs(v - s.apex) / half);
    }
    patient.segments[static_cast<int>(s.kind)] = s;
  }
  // Kyphosis T4..T12 (vertebrae 3..11) convex posterior: going cephalad the
  // sagittal tilt turns anterior. Lordosis L1..L5 (11..16) the other way.
  Distribute(spec.kyphosis_rad, 3, 7, 11, 1.0, &profile.sagittal);
  Distribute(-spec.lordosis_rad, 11, 14, 16, 1.0, &profile.sagittal);

  // Choose L5's tilts so that T1 lies over L5 sagittally and at the requested
  // coronal balance: a few fixed-point iterations on a nearly linear map.
  double frontal0 = 0.0;
  double sagittal0 = 0.0;
  std::array<Eigen::Isometry3d, kNumVertebrae> X;
  for (int iteration = 0; iteration < 8; ++iteration) {
    X = Integrate(profile, frontal0, sagittal0, morphometry, spec.size_scale);
    const Eigen::Vector3d d = X[0].translation() - X[kNumVertebrae - 1].translation();
    frontal0 -= std::atan2(d.y() - spec.coronal_balance_m, d.z());
    sagittal0 -= std::atan2(d.x(), d.z());
  }
  X = Integrate(profile, frontal0, sagittal0, morphometry, spec.size_scale);
  for (Level v = 0; v < kNumVertebrae; ++v) {
    VertebraDimensions d = morphometry[v];
    for (double* value : {&d.body_height_m, &d.endplate_depth_m, &d.endplate_width_m,
                          &d.disc_height_below_m, &d.pedicle_spacing_m, &d.pedicle_height_m}) {
      *value *= spec.size_scale;
    }
    patient.vertebrae[v] = LandmarksFromFrame(X[v], d);
  }
  // Pelvis: level, under L5, dimensions of an adolescent pelvis.
  const VertebraDimensions& l5 = morphometry[kNumVertebrae - 1];
  const double s = spec.size_scale;
  const Eigen::Vector3d sacrum(0.0, 0.0, -s * (0.5 * l5.body_height_m + l5.disc_height_below_m));
  patient.pelvis.sacral_plateau_centre = sacrum;
  patient.pelvis.iliac_crest_left = Eigen::Vector3d(-0.02 * s, 0.12 * s, 0.0);
  patient.pelvis.iliac_crest_right = Eigen::Vector3d(-0.02 * s, -0.12 * s, 0.0);
  patient.pelvis.acetabulum_left = sacrum + s * Eigen::Vector3d(0.06, 0.085, -0.09);
  patient.pelvis.acetabulum_right = sacrum + s * Eigen::Vector3d(0.06, -0.085, -0.09);
  return patient;
}

}  // namespace spine
