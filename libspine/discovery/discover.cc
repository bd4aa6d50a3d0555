#include "discovery/discover.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include <Eigen/Cholesky>

#include "optim/least_squares_nlp.h"

namespace spine {
namespace {

struct Evaluation {
  bool ok = false;
  Gap gap;
  std::vector<ObservableResidual> heldout;  // physical units in `before`, in a fixed order
};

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

// One observable of the discovery fit: a residual row of one side, or for
// vertebral orientations the left-minus-right difference of the two sides'
// rows (the error of the standing frame the model carries, 2-3 deg from
// 0.5 mm landmark noise, is common to both sides and cancels).
struct CombinedRow {
  ObservableLabel label;
  Side side = Side::kLeft;    // kLeft for paired rows
  int fold = 0;               // observable fold (-1: always fitted)
  int left = -1, right = -1;  // rows of each side used (-1: unused)
  bool paired() const { return left >= 0 && right >= 0; }
};

// Sums of squares and counts per kind of held-out observable, physical units.
struct Tally {
  double mm2 = 0, ferguson2 = 0, orientation2 = 0, marker2 = 0;
  int n_mm = 0, n_ferguson = 0, n_orientation = 0, n_marker = 0;
};

void Accumulate(const CombinedRow& row, double r, Evaluation* e, Tally* t) {
  const double physical = r * row.label.unit;
  e->heldout.push_back({row.side, row.label, physical, 0.0});
  if (row.label.kind == "marker") {
    t->marker2 += physical * physical;
    ++t->n_marker;
  } else if (row.label.unit_name == "mm") {
    t->mm2 += physical * physical;
    ++t->n_mm;
  } else if (row.label.kind == "orientation") {
    t->orientation2 += physical * physical;
    ++t->n_orientation;
  } else {
    t->ferguson2 += physical * physical;
    ++t->n_ferguson;
  }
}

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

// Covariance of the normalised combined rows (identity: measurement noise
// alone) and, per fold, the Cholesky factors of its fitted and held-out
// blocks.
struct Whitening {
  struct Fold {
    std::vector<bool> train, held;
    Eigen::LLT<Eigen::MatrixXd> train_llt, held_llt;
  };
  std::vector<Fold> folds;
  Eigen::LLT<Eigen::MatrixXd> all_llt;
};

Eigen::MatrixXd Block(const Eigen::MatrixXd& S, const std::vector<int>& idx) {
  Eigen::MatrixXd B(idx.size(), idx.size());
  for (size_t a = 0; a < idx.size(); ++a) {
    for (size_t b = 0; b < idx.size(); ++b) B(a, b) = S(idx[a], idx[b]);
  }
  return B;
}

Whitening MakeWhitening(const std::vector<CombinedRow>& rows, const Eigen::MatrixXd& covariance,
                        HoldOutProtocol protocol) {
  Whitening w;
  const bool side_swap = protocol == HoldOutProtocol::kSideSwap;
  const int n_folds = side_swap ? 2 : 3;
  for (int fold = 0; fold < n_folds; ++fold) {
    // Paired rows are used by the observable folds only (side swap keeps
    // the two sides apart).
    Whitening::Fold f;
    f.train.assign(rows.size(), false);
    f.held.assign(rows.size(), false);
    for (size_t i = 0; i < rows.size(); ++i) {
      if (side_swap) {
        if (rows[i].paired()) continue;
        f.train[i] = (rows[i].side == Side::kLeft) == (fold == 0);
      } else {
        f.train[i] = rows[i].fold != fold;
      }
      f.held[i] = !f.train[i] && rows[i].fold >= 0;
    }
    f.train_llt.compute(Block(covariance, Selected(f.train)));
    f.held_llt.compute(Block(covariance, Selected(f.held)));
    w.folds.push_back(std::move(f));
  }
  w.all_llt.compute(covariance);
  return w;
}

// r -> L^-1 r and J -> L^-1 J for a covariance factor L L^T.
void Whiten(const Eigen::LLT<Eigen::MatrixXd>& llt, Eigen::VectorXd* r, Eigen::MatrixXd* J) {
  llt.matrixL().solveInPlace(*r);
  if (J) llt.matrixL().solveInPlace(*J);
}

Evaluation Evaluate(const SpineModel& model, const Patient& patient,
                    const std::vector<const Effect*>& effects, const DiscoveryOptions& options,
                    const std::vector<CombinedRow>& rows, const Whitening& w) {
  Evaluation e;
  Tally t;
  VariantModel variant(model, patient, effects, options.noise);
  for (const Whitening::Fold& fold : w.folds) {
    const ResidualFunction f = [&](const Eigen::VectorXd& u, Eigen::VectorXd* r,
                                   Eigen::MatrixXd* J) {
      if (!CombinedResiduals(variant, rows, fold.train, u, r, J)) return false;
      Whiten(fold.train_llt, r, J);
      return true;
    };
    const LeastSquaresSummary fit = SolveBoundedLeastSquares(
        f, variant.Initial(), variant.Lower(), variant.Upper(), LeastSquaresOptions{});
    Eigen::VectorXd r;
    if (!CombinedResiduals(variant, rows, fold.held, fit.u, &r, nullptr)) return e;
    const std::vector<int> idx = Selected(fold.held);
    for (size_t k = 0; k < idx.size(); ++k)
      Accumulate(rows[idx[k]], r[static_cast<int>(k)], &e, &t);
    Eigen::VectorXd white = r;
    Whiten(fold.held_llt, &white, nullptr);
    e.gap.chi2 += white.squaredNorm();
  }
  e.ok = true;
  e.gap.observations = t.n_mm + t.n_ferguson + t.n_orientation + t.n_marker;
  e.gap.marker_rms_mm = t.n_marker ? std::sqrt(t.marker2 / t.n_marker) : 0.0;
  e.gap.midpoint_rms_mm = t.n_mm ? std::sqrt(t.mm2 / t.n_mm) : 0.0;
  e.gap.ferguson_rms_deg = t.n_ferguson ? std::sqrt(t.ferguson2 / t.n_ferguson) : 0.0;
  e.gap.orientation_rms_deg = t.n_orientation ? std::sqrt(t.orientation2 / t.n_orientation) : 0.0;
  return e;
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
  const Eigen::VectorXd u0 = SolveBoundedLeastSquares(f, baseline.Initial(), baseline.Lower(),
                                                      baseline.Upper(), LeastSquaresOptions{})
                                 .u;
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
  std::normal_distribution<double> normal(0.0, options.landmark_sd_m);
  std::vector<Eigen::VectorXd> samples;
  for (int k = 0; k < options.geometry_samples; ++k) {
    Patient perturbed = patient;
    for (Eigen::Vector3d* p : ReconstructionPoints(&perturbed)) {
      *p += Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    }
    ModelOptions model_options;
    std::normal_distribution<double> offset(0.0, options.joint_offset_sd_m);
    for (Eigen::Vector3d& o : model_options.joint_offset_G_m)
      o = Eigen::Vector3d(offset(rng), offset(rng), offset(rng));
    try {
      const SpineModel m = build(perturbed, model_options);
      VariantModel v(m, perturbed, {}, options.noise);
      Eigen::VectorXd r;
      if (CombinedResiduals(v, rows, all, u0, &r, nullptr)) samples.push_back(r);
    } catch (const std::exception&) {
      // A perturbed reconstruction whose frames cannot be built: skipped.
    }
  }
  if (samples.size() < 2) return covariance;
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(n);
  for (const auto& r : samples) mean += r;
  mean /= static_cast<double>(samples.size());
  for (const auto& r : samples)
    covariance += (r - mean) * (r - mean).transpose() / (samples.size() - 1.0);
  return covariance;
}

}  // namespace

std::string DiscoveryStatusName(DiscoveryStatus s) {
  switch (s) {
    case DiscoveryStatus::kCompleted:
      return "completed";
    case DiscoveryStatus::kNotEnoughData:
      return "not_enough_data";
    case DiscoveryStatus::kFitFailed:
      return "fit_failed";
    case DiscoveryStatus::kInvalidOptions:
      return "invalid_options";
  }
  return "unknown";
}

bool DiscoveryOptions::IsValid(std::string* error) const {
  if (!(penalty_per_parameter >= 0.0) || !(min_relative_gain >= 0.0 && min_relative_gain < 1.0) ||
      max_effects < 0 || !(noise.ferguson_sd_rad > 0.0) || !(noise.midpoint_sd_m > 0.0) ||
      !(noise.reconstruction_angle_sd_rad > 0.0) || !(noise.marker_sd_m > 0.0) ||
      !(landmark_sd_m >= 0.0) || !(amplitude_sd_rad >= 0.0) || !(joint_offset_sd_m >= 0.0) ||
      geometry_samples < 0) {
    if (error) {
      *error =
          "penalty >= 0, 0 <= min_relative_gain < 1, max_effects >= 0, noise SDs > 0, "
          "landmark_sd_m >= 0, "
          "geometry_samples >= 0";
    }
    return false;
  }
  return true;
}

DiscoveryResult DiscoverMissingEffects(const Patient& patient, const ModelBuilder& build,
                                       const DiscoveryOptions& options) {
  DiscoveryResult result;
  std::string error;
  if (!options.IsValid(&error)) {
    result.message = "DiscoveryOptions: " + error;
    return result;
  }
  if (!patient.left_bending || !patient.right_bending) {
    result.status = DiscoveryStatus::kNotEnoughData;
    result.message = "the held-out protocol needs both bending sides";
    return result;
  }
  const SpineModel model = build(patient, ModelOptions());
  std::vector<CombinedRow> rows;
  {
    const VariantModel nominal(model, patient, {}, options.noise);
    const std::vector<ObservableLabel> labels[2] = {nominal.Labels(Side::kLeft),
                                                    nominal.Labels(Side::kRight)};
    rows = CombineRows(labels);
  }
  const Whitening w = MakeWhitening(rows, CalcRowCovariance(patient, build, model, rows, options),
                                    options.protocol);
  std::vector<std::unique_ptr<Effect>> library;
  for (auto& effect : CandidateEffects()) {
    const auto& ex = options.excluded_candidates;
    if (std::find(ex.begin(), ex.end(), effect->Name()) == ex.end())
      library.push_back(std::move(effect));
  }
  std::vector<const Effect*> active;
  Evaluation current = Evaluate(model, patient, active, options, rows, w);
  if (!current.ok) {
    result.status = DiscoveryStatus::kFitFailed;
    result.message = "the baseline model could not be fitted";
    return result;
  }
  const Evaluation baseline = current;
  result.gap_before = baseline.gap;
  std::vector<double> scores;
  for (int round = 0; round < options.max_effects; ++round) {
    // Overdispersion of the current model (QAIC, Burnham & Anderson 2002):
    // when its held-out chi^2 per observation is above 1 the residuals are
    // larger than the covariance says, and a gain counts for gain / c_hat.
    const double c_hat =
        std::max(1.0, current.gap.observations ? current.gap.chi2 / current.gap.observations : 1.0);
    std::vector<CandidateScore> candidates;
    const Effect* best = nullptr;
    Evaluation best_eval;
    double best_score = 0.0;
    for (const auto& effect : library) {
      CandidateScore c;
      c.name = effect->Name();
      c.applicable = effect->Applicable(patient) &&
                     std::find(active.begin(), active.end(), effect.get()) == active.end();
      if (c.applicable) {
        std::vector<const Effect*> trial = active;
        trial.push_back(effect.get());
        const Evaluation e = Evaluate(model, patient, trial, options, rows, w);
        c.fitted = e.ok;
        if (e.ok) {
          c.heldout_chi2 = e.gap.chi2;
          c.gain = current.gap.chi2 - e.gap.chi2;
          const std::optional<double> second =
              round > 0 ? effect->CalibratedSecondRoundPenalty() : std::nullopt;
          const std::optional<double> calibrated = second ? second : effect->CalibratedPenalty();
          c.penalty = options.calibrated_penalties && calibrated
                          ? *calibrated
                          : options.penalty_per_parameter * effect->NumParameters();
          c.dispersion = c_hat;
          c.score = c.gain / c_hat - c.penalty;
          const bool substantial = c.gain >= options.min_relative_gain * current.gap.chi2;
          if (c.score > best_score && substantial) {
            best_score = c.score;
            best = effect.get();
            best_eval = e;
          }
        }
      }
      candidates.push_back(c);
    }
    result.rounds.push_back(candidates);
    if (!best) break;
    active.push_back(best);
    current = best_eval;
    scores.push_back(best_score);
  }
  result.gap_after = current.gap;
  const double chi2_per_obs =
      current.gap.observations ? current.gap.chi2 / current.gap.observations : 0.0;
  result.unexplained_residual = chi2_per_obs > options.unexplained_chi2_per_observation;
  for (size_t i = 0; i < baseline.heldout.size() && i < current.heldout.size(); ++i) {
    ObservableResidual r = baseline.heldout[i];
    r.after = current.heldout[i].before;
    result.residuals.push_back(r);
  }

  // The extended model becomes the patient's model: fit it on both sides.
  VariantModel final_model(model, patient, active, options.noise);
  const std::vector<bool> all(rows.size(), true);
  const ResidualFunction both = [&](const Eigen::VectorXd& u, Eigen::VectorXd* r,
                                    Eigen::MatrixXd* J) {
    if (!CombinedResiduals(final_model, rows, all, u, r, J)) return false;
    Whiten(w.all_llt, r, J);
    return true;
  };
  const LeastSquaresSummary fit = SolveBoundedLeastSquares(
      both, final_model.Initial(), final_model.Lower(), final_model.Upper(), LeastSquaresOptions{});
  result.parameter_names = final_model.ParameterNames();
  result.parameters = fit.u;
  int offset = static_cast<int>(fit.u.size());
  for (const Effect* e : active) offset -= e->NumParameters();
  for (size_t i = 0; i < active.size(); ++i) {
    NamedEffect named;
    named.name = active[i]->Name();
    named.sentence = active[i]->Sentence();
    named.signature = active[i]->Signature();
    named.parameters = fit.u.segment(offset, active[i]->NumParameters());
    named.score = scores[i];
    offset += active[i]->NumParameters();
    result.named_effects.push_back(named);
  }
  result.status = DiscoveryStatus::kCompleted;
  std::ostringstream m;
  if (active.empty()) {
    m << "no missing effect found: no candidate improved the held-out prediction beyond its "
         "penalty";
  } else {
    m << "named";
    for (const auto& n : result.named_effects) m << " " << n.name;
  }
  m << "; held-out midpoint RMS " << result.gap_before.midpoint_rms_mm << " -> "
    << result.gap_after.midpoint_rms_mm << " mm, Ferguson RMS "
    << result.gap_before.ferguson_rms_deg << " -> " << result.gap_after.ferguson_rms_deg << " deg";
  if (result.unexplained_residual)
    m << "; an unexplained residual remains (chi2 per observation " << chi2_per_obs << ")";
  result.message = m.str();
  return result;
}

}  // namespace spine
