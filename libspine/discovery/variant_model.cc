#include "discovery/variant_model.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include <Eigen/LU>

#include "core/rotation.h"
#include "core/units.h"
#include "metrics/curve_angles.h"
#include "optim/least_squares_nlp.h"
#include "personalisation/bending_sensitivity.h"

namespace spine {
namespace {
// Alpha bounds as in personalisation (the paper's range 0.15 .. 10).
constexpr double kMinAlpha = 0.1;
constexpr double kMaxAlpha = 10.0;
}  // namespace

VariantModel::VariantModel(const SpineModel& model, const Patient& patient,
                           std::vector<const Effect*> effects, ObservationNoise noise)
    : model_(model),
      patient_(patient),
      effects_(std::move(effects)),
      noise_(noise),
      simulator_(model) {
  std::vector<double> init, lo, hi;
  for (int k = 0; k < kNumSegmentKinds; ++k) {
    if (!model.segments[k]) continue;
    alpha_segments_.push_back(k);
    init.push_back(0.0);
    lo.push_back(std::log(kMinAlpha));
    hi.push_back(std::log(kMaxAlpha));
    names_.push_back("ln_alpha_" + SegmentName(static_cast<SegmentKind>(k)));
  }
  for (const char* side : {"left", "right"}) {
    // Fixed at 0 (lower = upper) when the nuisance is off.
    init.push_back(0.0);
    lo.push_back(-10.0 * std::max(0.0, noise_.amplitude_sd_rad));
    hi.push_back(10.0 * std::max(0.0, noise_.amplitude_sd_rad));
    names_.push_back(std::string("amplitude_offset_") + side + "_rad");
  }
  for (const Effect* e : effects_) {
    const Eigen::VectorXd a = e->Initial(), l = e->Lower(), u = e->Upper();
    for (int i = 0; i < e->NumParameters(); ++i) {
      init.push_back(a[i]);
      lo.push_back(l[i]);
      hi.push_back(u[i]);
      names_.push_back(e->Name() + "[" + std::to_string(i) + "]");
    }
  }
  initial_ = Eigen::Map<Eigen::VectorXd>(init.data(), init.size());
  lower_ = Eigen::Map<Eigen::VectorXd>(lo.data(), lo.size());
  upper_ = Eigen::Map<Eigen::VectorXd>(hi.data(), hi.size());
}

std::vector<VariantModel::MarkerRow> VariantModel::MarkerRows(Side side) const {
  std::vector<MarkerRow> rows;
  const auto& m = patient_.bending(side);
  if (!m) return rows;
  int group = 0;
  for (const auto& [name, p_stand] : patient_.standing_markers_G_m) {
    const int index = group++;
    const auto bent = m->markers_G_m.find(name);
    const std::optional<Level> level = ParseLevel(name.substr(0, name.find('_')));
    if (bent == m->markers_G_m.end() || !level) continue;
    rows.push_back({name, *level, index, model_.X_G_V[*level].inverse() * p_stand, bent->second,
                    ScapulaBorneMarkerSide(name)});
  }
  return rows;
}

std::vector<ObservableLabel> VariantModel::Labels(Side side) const {
  std::vector<ObservableLabel> labels;
  const auto& m = patient_.bending(side);
  if (!m) return labels;
  const double deg = units::RadToDeg(noise_.ferguson_sd_rad),
               mm = units::MToMm(noise_.midpoint_sd_m);
  for (int k = 0; k < kNumSegmentKinds; ++k) {
    if (model_.segments[k] && m->ferguson_rad[k]) {
      labels.push_back({"ferguson", SegmentName(static_cast<SegmentKind>(k)), deg, "deg"});
    }
  }
  for (Level v = 0; v < kNumVertebrae; ++v) {
    if (!m->endplate_midpoints[v]) continue;
    for (const char* plate : {"superior", "inferior"}) {
      for (const char* axis : {"y", "z"}) {
        labels.push_back({"midpoint", LevelName(v) + "." + plate + "." + axis, mm, "mm", v});
      }
    }
  }
  const double rot_deg = units::RadToDeg(noise_.reconstruction_angle_sd_rad);
  for (Level v = 0; v < kNumVertebrae; ++v) {
    if (!m->reconstruction_X_G_V[v]) continue;
    for (const char* axis : {"x", "y", "z"}) {
      labels.push_back({"orientation", LevelName(v) + ".rotation." + axis, rot_deg, "deg", v});
    }
  }
  for (const MarkerRow& marker : MarkerRows(side)) {
    for (const char* axis : {".x", ".y", ".z"}) {
      labels.push_back(
          {"marker", marker.name + axis, units::MToMm(noise_.marker_sd_m), "mm", marker.group});
    }
  }
  if (noise_.amplitude_sd_rad > 0.0) {
    labels.push_back({"amplitude", "offset", units::RadToDeg(noise_.amplitude_sd_rad), "deg"});
  }
  return labels;
}

bool VariantModel::Evaluate(Side side, const Eigen::VectorXd& theta, Eigen::VectorXd* residual,
                            Eigen::MatrixXd* jacobian) {
  const auto& measured = patient_.bending(side);
  if (!measured) return false;
  const int n = NumParameters();
  const int n_alpha = static_cast<int>(alpha_segments_.size());
  const int s = side == Side::kLeft ? 0 : 1;
  const int delta_index = n_alpha + s;  // this side's amplitude offset
  const double amplitude = measured->amplitude_rad + theta[delta_index];

  // Model inputs from the effects.
  VariantInputs in = VariantInputs::Identity(n);
  int offset = n_alpha + 2;
  for (const Effect* e : effects_) {
    e->Apply(model_, theta, offset, &in);
    offset += e->NumParameters();
  }
  SegmentFactors factors{};
  for (int p = 0; p < n_alpha; ++p) factors[alpha_segments_[p]].alpha = std::exp(theta[p]);
  for (auto& f : factors) f.beta = in.beta;
  std::array<Eigen::Matrix3d, kNumJoints> K;
  for (int j = 0; j < kNumJoints; ++j) {
    const JointModel& joint = model_.joints[j];
    const ModulationFactors f = joint.segment ? factors[static_cast<int>(*joint.segment)]
                                              : ModulationFactors{1.0, in.beta, 1.0};
    K[j] = in.level_factor[j] * StiffnessMatrix(joint.coefficients, f);
  }
  simulator_.SetJointStiffness(K);
  simulator_.SetSpringLaw(SpringLaw{std::max(0.0, in.stiffening_per_rad2)});
  BendingOptions options;
  options.side = side;
  options.target_amplitude_rad = in.amplitude_scale * amplitude;
  const BendingSummary b = simulator_.Solve(options, warm_[s] ? &*warm_[s] : nullptr);
  if (!b.IsSolutionUsable()) return false;
  warm_[s] = b.solution;

  // Residual rows in the order of Labels().
  const std::vector<ObservableLabel> labels = Labels(side);
  residual->resize(static_cast<int>(labels.size()));
  struct PointRow {
    Level v;
    Eigen::Vector3d p_V;  // the point in its vertebra's frame
  };
  std::vector<std::pair<int, SegmentKind>> ferguson_rows;
  std::vector<std::pair<int, PointRow>> point_rows;  // row of the y residual; z is row + 1
  int row = 0;
  for (int k = 0; k < kNumSegmentKinds; ++k) {
    if (!model_.segments[k] || !measured->ferguson_rad[k]) continue;
    const double f = CalcFergusonAngle(b.pose, *model_.segments[k]);
    (*residual)[row] = (f - *measured->ferguson_rad[k]) / noise_.ferguson_sd_rad;
    ferguson_rows.push_back({row++, static_cast<SegmentKind>(k)});
  }
  for (Level v = 0; v < kNumVertebrae; ++v) {
    if (!measured->endplate_midpoints[v]) continue;
    const VertebraLandmarks& lm = patient_.vertebrae[v];
    const Eigen::Isometry3d V_G = model_.X_G_V[v].inverse();
    for (int plate = 0; plate < 2; ++plate) {
      const Eigen::Vector3d p_V =
          V_G * (plate == 0 ? lm.superior_endplate_centre : lm.inferior_endplate_centre);
      const Eigen::Vector3d p_G = b.pose.X_G_V[v] * p_V;
      const Eigen::Vector2d m = plate == 0 ? measured->endplate_midpoints[v]->superior
                                           : measured->endplate_midpoints[v]->inferior;
      (*residual)[row] = (p_G.y() - m.x()) / noise_.midpoint_sd_m;
      (*residual)[row + 1] = (p_G.z() - m.y()) / noise_.midpoint_sd_m;
      point_rows.push_back({row, {v, p_V}});
      row += 2;
    }
  }
  std::vector<std::pair<int, Level>> orientation_rows;  // row of rotation.x; y and z follow
  for (Level v = 0; v < kNumVertebrae; ++v) {
    if (!measured->reconstruction_X_G_V[v]) continue;
    const Eigen::Isometry3d& X_meas = *measured->reconstruction_X_G_V[v];
    const Eigen::Vector3d e = LogSO3(b.pose.X_G_V[v].linear() * X_meas.linear().transpose());
    residual->segment<3>(row) = e / noise_.reconstruction_angle_sd_rad;
    orientation_rows.push_back({row, v});
    row += 3;
  }
  // Markers: p = X_G_V(bent) p_V + A R_G_V(bent) d_V, d_V the scapular
  // slide per radian (mirrored for the right marker), A the signed amplitude.
  const double signed_amplitude = SideSign(side) * measured->amplitude_rad;
  auto slide_V = [&](const MarkerRow& marker, const Eigen::Vector3d& d) {
    return marker.scapula_side > 0 ? d : Eigen::Vector3d(-d.x(), d.y(), -d.z());
  };
  const std::vector<MarkerRow> markers = MarkerRows(side);
  std::vector<std::pair<int, Eigen::Vector3d>> marker_points;  // row, predicted p_G
  for (const MarkerRow& marker : markers) {
    const Eigen::Isometry3d& X = b.pose.X_G_V[marker.level];
    Eigen::Vector3d p_G = X * marker.p_V;
    if (marker.scapula_side != 0) {
      p_G += signed_amplitude * (X.linear() * slide_V(marker, in.scapular_slide_m_per_rad));
    }
    residual->segment<3>(row) = (p_G - marker.p_G_measured) / noise_.marker_sd_m;
    marker_points.push_back({row, p_G});
    row += 3;
  }
  const bool nuisance = noise_.amplitude_sd_rad > 0.0;
  const int amplitude_row = row;
  if (nuisance) (*residual)[amplitude_row] = theta[delta_index] / noise_.amplitude_sd_rad;
  if (!jacobian) return true;

  // dR/dtheta: spring rows g_j = -(1 + c|r|^2) K_j r_j, amplitude row
  // a(x) - scale * A.
  const EquilibriumPoint& x = b.solution;
  const double c = std::max(0.0, in.stiffening_per_rad2);
  Eigen::MatrixXd dR = Eigen::MatrixXd::Zero(kNumEquilibriumUnknowns, n);
  for (int j = 0; j < kNumJoints; ++j) {
    const JointModel& joint = model_.joints[j];
    const Eigen::Vector3d& r = x.r_F_rad[j];
    const double law = 1.0 + c * r.squaredNorm();
    const Eigen::Vector3d Kr = K[j] * r;
    // Level factor and stiffening: every parameter through the chain rule.
    for (int p = 0; p < n; ++p) {
      Eigen::Vector3d d = -law * (in.dlevel_factor[j][p] / in.level_factor[j]) * Kr;
      d -= in.dstiffening[p] * r.squaredNorm() * Kr;
      // beta scales K_yy.
      d.y() -= law * in.dbeta[p] / in.beta * K[j](1, 1) * r.y();
      dR.block<3, 1>(3 * j, p) += d;
    }
    // alpha of the unit's segment (u = ln alpha scales K_xx).
    for (int p = 0; p < n_alpha; ++p) {
      if (joint.segment && static_cast<int>(*joint.segment) == alpha_segments_[p]) {
        dR(3 * j, p) -= law * K[j](0, 0) * r.x();
      }
    }
  }
  for (int p = 0; p < n; ++p) {
    dR(kAmplitudeRow, p) -= SideSign(side) * amplitude * in.damplitude_scale[p];
  }
  dR(kAmplitudeRow, delta_index) -= SideSign(side) * in.amplitude_scale;
  Eigen::VectorXd res;
  Eigen::MatrixXd J;
  simulator_.CalcResidual(x, SideSign(side) * options.target_amplitude_rad, &res, &J);
  const Eigen::MatrixXd dx = J.partialPivLu().solve(-dR);

  const BendingKinematics kin = simulator_.CalcKinematics(x);
  std::array<Eigen::Matrix3d, kNumJoints> G;  // R_GF J_l(r) per joint
  for (int k = 0; k < kNumJoints; ++k)
    G[k] = kin.R_G_F[k] * InverseLeftJacobianSO3(x.r_F_rad[k]).inverse();
  auto dpoint_dtheta = [&](Level v, const Eigen::Vector3d& p_G) {
    Eigen::MatrixXd D = Eigen::MatrixXd::Zero(3, n);
    for (int k = v; k < kNumJoints; ++k)
      D -= Skew(p_G - kin.p_G_J[k]) * G[k] * dx.middleRows<3>(3 * k);
    return D;
  };
  // Angular velocity of vertebra v in G per unit change of each parameter.
  auto dangle_dtheta = [&](Level v) {
    Eigen::MatrixXd W = Eigen::MatrixXd::Zero(3, n);
    for (int k = v; k < kNumJoints; ++k) W += G[k] * dx.middleRows<3>(3 * k);
    return W;
  };
  jacobian->resize(residual->size(), n);
  for (const auto& [r_row, kind] : ferguson_rows) {
    const CurveSegment& seg = *model_.segments[static_cast<int>(kind)];
    auto frontal = [&](Level v) { return Eigen::Vector2d(kin.p_G_V[v].y(), kin.p_G_V[v].z()); };
    Eigen::Vector2d du, da, dl;
    CalcFergusonGradient2D(frontal(seg.upper_end), frontal(seg.apex), frontal(seg.lower_end),
                           seg.kind, &du, &da, &dl);
    Eigen::RowVectorXd d = Eigen::RowVectorXd::Zero(n);
    const std::pair<Level, Eigen::Vector2d> terms[3] = {
        {seg.upper_end, du}, {seg.apex, da}, {seg.lower_end, dl}};
    for (const auto& [level, g] : terms) {
      const Eigen::MatrixXd D = dpoint_dtheta(level, kin.p_G_V[level]);
      d += g.x() * D.row(1) + g.y() * D.row(2);
    }
    jacobian->row(r_row) = d / noise_.ferguson_sd_rad;
  }
  for (const auto& [r_row, point] : point_rows) {
    const Eigen::Vector3d p_G = b.pose.X_G_V[point.v] * point.p_V;
    const Eigen::MatrixXd D = dpoint_dtheta(point.v, p_G);
    jacobian->row(r_row) = D.row(1) / noise_.midpoint_sd_m;
    jacobian->row(r_row + 1) = D.row(2) / noise_.midpoint_sd_m;
  }
  for (const auto& [r_row, v] : orientation_rows) {
    // Log(Exp(w dt) Exp(e)) = e + J_l^-1(e) w dt.
    const Eigen::Vector3d e = residual->segment<3>(r_row) * noise_.reconstruction_angle_sd_rad;
    jacobian->middleRows(r_row, 3) =
        InverseLeftJacobianSO3(e) * dangle_dtheta(v) / noise_.reconstruction_angle_sd_rad;
  }
  for (size_t i = 0; i < markers.size(); ++i) {
    const MarkerRow& marker = markers[i];
    const auto& [r_row, p_G] = marker_points[i];
    // The predicted point is fixed in the bent vertebra's frame for fixed
    // slide parameters; the slide parameters move it along R_G_V d(d_V).
    Eigen::MatrixXd D = dpoint_dtheta(marker.level, p_G);
    if (marker.scapula_side != 0) {
      Eigen::MatrixXd dslide = in.dscapular_slide;
      if (marker.scapula_side < 0) {
        dslide.row(0) *= -1.0;
        dslide.row(2) *= -1.0;
      }
      D += signed_amplitude * b.pose.X_G_V[marker.level].linear() * dslide;
    }
    jacobian->middleRows(r_row, 3) = D / noise_.marker_sd_m;
  }
  if (nuisance) {
    jacobian->row(amplitude_row).setZero();
    (*jacobian)(amplitude_row, delta_index) = 1.0 / noise_.amplitude_sd_rad;
  }
  return true;
}

VariantFit FitVariantModel(const SpineModel& model, const std::vector<const Patient*>& patients,
                           const std::vector<const Effect*>& effects,
                           const VariantFitOptions& options) {
  VariantFit result;
  if (patients.empty()) {
    result.message = "no patient";
    return result;
  }
  std::vector<std::unique_ptr<VariantModel>> variants;
  for (const Patient* p : patients) {
    if (!p->left_bending || !p->right_bending) {
      result.message = "patient " + p->id + " lacks a bending side";
      return result;
    }
    variants.push_back(std::make_unique<VariantModel>(model, *p, effects, options.noise));
  }
  const ResidualFunction f = [&](const Eigen::VectorXd& u, Eigen::VectorXd* r, Eigen::MatrixXd* J) {
    std::vector<Eigen::VectorXd> rs;
    std::vector<Eigen::MatrixXd> Js;
    for (auto& v : variants) {
      for (Side side : {Side::kLeft, Side::kRight}) {
        rs.emplace_back();
        Js.emplace_back();
        if (!v->Evaluate(side, u, &rs.back(), J ? &Js.back() : nullptr)) return false;
      }
    }
    Eigen::Index rows = 0;
    for (const auto& x : rs) rows += x.size();
    r->resize(rows);
    if (J) J->resize(rows, u.size());
    Eigen::Index at = 0;
    for (size_t i = 0; i < rs.size(); ++i) {
      r->segment(at, rs[i].size()) = rs[i];
      if (J) J->middleRows(at, rs[i].size()) = Js[i];
      at += rs[i].size();
    }
    return true;
  };
  const VariantModel& first = *variants.front();
  LeastSquaresOptions ls;
  ls.max_iterations = options.max_iterations;
  const LeastSquaresSummary fit =
      SolveBoundedLeastSquares(f, first.Initial(), first.Lower(), first.Upper(), ls);
  result.message = fit.status;
  Eigen::VectorXd r;
  if (!fit.succeeded || !f(fit.u, &r, nullptr)) return result;
  result.succeeded = true;
  result.theta = fit.u;
  result.chi2 = r.squaredNorm();
  return result;
}

}  // namespace spine
