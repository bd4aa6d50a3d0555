#include "discovery/combined_observables.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "core/covariance.h"
#include "discovery/effect.h"
#include "optim/least_squares_nlp.h"

namespace spine {

namespace {

// Every functional unit's stiffness times exp(theta_j), one parameter per
// unit (absent at 0): the per-level scatter about the segment factor, as
// parameters whose Jacobian columns give its covariance
// (CalcUnitStiffnessJacobian); never a discovery candidate.
class UnitStiffnessScatter : public Effect {
 public:
  std::string Name() const override { return "unit_stiffness_scatter"; }
  std::string Sentence() const override {
    return "Each level's stiffness departs from its segment's factor.";
  }
  std::string Signature() const override { return "none: a model error, not an effect"; }
  int NumParameters() const override { return kNumJoints; }
  Eigen::VectorXd Initial() const override { return Eigen::VectorXd::Zero(kNumJoints); }
  Eigen::VectorXd Lower() const override { return Eigen::VectorXd::Constant(kNumJoints, -1.0); }
  Eigen::VectorXd Upper() const override { return Eigen::VectorXd::Constant(kNumJoints, 1.0); }
  void Apply(const SpineModel&, const Eigen::VectorXd& theta, int offset,
             VariantInputs* in) const override {
    for (int j = 0; j < kNumJoints; ++j) {
      const double f = std::exp(theta[offset + j]);
      in->dlevel_factor[j] = in->dlevel_factor[j] * f;
      in->dlevel_factor[j][offset + j] += in->level_factor[j] * f;
      in->level_factor[j] *= f;
    }
  }
};

}  // namespace

bool CalcUnitStiffnessJacobian(const SpineModel& model, const Patient& patient,
                               const ObservationNoise& noise, const std::vector<CombinedRow>& rows,
                               const Eigen::VectorXd& u, Eigen::MatrixXd* J) {
  const UnitStiffnessScatter scatter;
  VariantModel v(model, patient, {&scatter}, noise);
  Eigen::VectorXd theta = Eigen::VectorXd::Zero(v.NumParameters());
  theta.head(u.size()) = u;
  Eigen::VectorXd r;
  Eigen::MatrixXd full;
  if (!CombinedResiduals(v, rows, std::vector<bool>(rows.size(), true), theta, &r, &full)) {
    return false;
  }
  *J = full.rightCols(kNumJoints);
  return true;
}

namespace {

// Fold of each residual row of a side (Labels order).
std::vector<int> RowFolds(const std::vector<ObservableLabel>& labels) {
  std::vector<int> folds;
  for (const ObservableLabel& l : labels) {
    if (l.kind == "ferguson") {
      folds.push_back(static_cast<int>(*ParseSegment(l.name)));
    } else if (l.kind == "amplitude") {
      folds.push_back(-1);  // a prior: always fitted, never held out
    } else {
      folds.push_back(l.group % 3);
    }
  }
  return folds;
}

}  // namespace

std::vector<CombinedRow> CombineRows(const std::vector<ObservableLabel> labels[2]) {
  std::vector<CombinedRow> rows;
  const std::vector<int> folds[2] = {RowFolds(labels[0]), RowFolds(labels[1])};
  for (int s = 0; s < 2; ++s) {
    for (size_t i = 0; i < labels[s].size(); ++i) {
      if (labels[s][i].kind == "orientation") continue;
      CombinedRow c;
      c.label = labels[s][i];
      c.side = s == 0 ? Side::kLeft : Side::kRight;
      c.fold = folds[s][i];
      (s == 0 ? c.left : c.right) = static_cast<int>(i);
      rows.push_back(c);
    }
  }
  for (size_t i = 0; i < labels[0].size(); ++i) {
    if (labels[0][i].kind != "orientation") continue;
    for (size_t j = 0; j < labels[1].size(); ++j) {
      if (labels[1][j].kind == "orientation" && labels[1][j].name == labels[0][i].name) {
        CombinedRow c;
        c.label = labels[0][i];
        c.label.name += ".left_minus_right";
        c.fold = folds[0][i];
        c.left = static_cast<int>(i);
        c.right = static_cast<int>(j);
        rows.push_back(c);
      }
    }
  }
  return rows;
}

// Value (and Jacobian row) of a combined row from both sides' residuals;
// a paired difference is divided by sqrt(2) to keep unit variance.
double CombinedValue(const CombinedRow& c, const Eigen::VectorXd r[2], const Eigen::MatrixXd* J,
                     Eigen::RowVectorXd* jrow) {
  if (c.paired()) {
    if (jrow) *jrow = (J[0].row(c.left) - J[1].row(c.right)) / std::sqrt(2.0);
    return (r[0][c.left] - r[1][c.right]) / std::sqrt(2.0);
  }
  const int s = c.left >= 0 ? 0 : 1;
  const int i = s == 0 ? c.left : c.right;
  if (jrow) *jrow = J[s].row(i);
  return r[s][i];
}

// All combined rows at u (normalised residuals) and their Jacobian.
bool CombinedResiduals(VariantModel& variant, const std::vector<CombinedRow>& rows,
                       const std::vector<bool>& use, const Eigen::VectorXd& u, Eigen::VectorXd* r,
                       Eigen::MatrixXd* J) {
  bool needs[2] = {false, false};
  for (size_t i = 0; i < rows.size(); ++i) {
    if (!use[i]) continue;
    if (rows[i].left >= 0) needs[0] = true;
    if (rows[i].right >= 0) needs[1] = true;
  }
  Eigen::VectorXd rs[2];
  Eigen::MatrixXd Js[2];
  for (int s = 0; s < 2; ++s) {
    if (needs[s] &&
        !variant.Evaluate(s == 0 ? Side::kLeft : Side::kRight, u, &rs[s], J ? &Js[s] : nullptr)) {
      return false;
    }
  }
  const int n = static_cast<int>(std::count(use.begin(), use.end(), true));
  r->resize(n);
  if (J) J->resize(n, u.size());
  int k = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    if (!use[i]) continue;
    Eigen::RowVectorXd jrow;
    (*r)[k] = CombinedValue(rows[i], rs, Js, J ? &jrow : nullptr);
    if (J) J->row(k) = jrow;
    ++k;
  }
  return true;
}

// Rows of `all` selected by `use`.
std::vector<int> Selected(const std::vector<bool>& use) {
  std::vector<int> idx;
  for (size_t i = 0; i < use.size(); ++i) {
    if (use[i]) idx.push_back(static_cast<int>(i));
  }
  return idx;
}

Eigen::MatrixXd Block(const Eigen::MatrixXd& S, const std::vector<int>& idx) {
  Eigen::MatrixXd B(idx.size(), idx.size());
  for (size_t a = 0; a < idx.size(); ++a) {
    for (size_t b = 0; b < idx.size(); ++b) B(a, b) = S(idx[a], idx[b]);
  }
  return B;
}

// The covariance of the normalised combined rows: measurement noise (I),
// the bending amplitudes' measurement error propagated linearly, and the
// spread of the baseline model's predictions over models rebuilt from
// landmarks perturbed by the reconstruction's landmark SD (the model's own
// geometry is uncertain: 0.5 mm on the pedicles tilts a vertebral frame by
// 2-3 deg, and the coupled stiffness follows).
Eigen::MatrixXd CalcRowCovariance(const Patient& patient, const ModelBuilder& build,
                                  const SpineModel& model, const std::vector<CombinedRow>& rows,
                                  const DiscoveryOptions& options) {
  const int n = static_cast<int>(rows.size());
  Eigen::MatrixXd covariance = Eigen::MatrixXd::Identity(n, n);
  const bool geometry = (options.landmark_sd_m > 0.0 || options.joint_offset_sd_m > 0.0) &&
                        options.geometry_samples >= 2;
  if (!geometry && options.amplitude_sd_rad <= 0.0) return covariance;
  const std::vector<bool> all(rows.size(), true);
  VariantModel baseline(model, patient, {}, options.noise);
  const ResidualFunction f = [&](const Eigen::VectorXd& u, Eigen::VectorXd* r, Eigen::MatrixXd* J) {
    return CombinedResiduals(baseline, rows, all, u, r, J);
  };
  LeastSquaresOptions ls;
  ls.method = options.fit_method;
  const Eigen::VectorXd u0 =
      SolveBoundedLeastSquares(f, baseline.Initial(), baseline.Lower(), baseline.Upper(), ls).u;
  // The measured amplitudes drive the simulation: their error moves every
  // prediction along dr/dA (the Jacobian columns of the amplitude offsets).
  Eigen::VectorXd r0;
  Eigen::MatrixXd J0;
  if (options.amplitude_sd_rad > 0.0 && CombinedResiduals(baseline, rows, all, u0, &r0, &J0)) {
    const int first_offset = baseline.NumParameters() - 2;  // no effects: the two offsets come last
    for (int side = 0; side < 2; ++side) {
      const Eigen::VectorXd d = options.amplitude_sd_rad * J0.col(first_offset + side);
      covariance += d * d.transpose();
    }
  }
  if (!geometry) return covariance;
  std::mt19937_64 rng(options.seed);
  // Unit normals scaled (a zero SD is allowed: that source is off).
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Eigen::VectorXd> samples;
  for (int k = 0; k < options.geometry_samples; ++k) {
    Patient perturbed = patient;
    for (Eigen::Vector3d* p : ReconstructionPoints(&perturbed)) {
      *p += options.landmark_sd_m * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    }
    ModelOptions model_options;
    std::normal_distribution<double> offset(0.0, 1.0);
    for (Eigen::Vector3d& o : model_options.joint_offset_G_m)
      o = options.joint_offset_sd_m * Eigen::Vector3d(offset(rng), offset(rng), offset(rng));
    try {
      const SpineModel m = build(perturbed, model_options);
      VariantModel v(m, perturbed, {}, options.noise);
      Eigen::VectorXd r;
      if (CombinedResiduals(v, rows, all, u0, &r, nullptr)) samples.push_back(r);
    } catch (const std::exception&) {
      // A perturbed reconstruction whose frames cannot be built: skipped.
    }
  }
  return covariance + SampleCovariance(samples, n);
}

}  // namespace spine
