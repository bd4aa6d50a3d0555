#include "discovery/discover.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <random>
#include <sstream>

#include <Eigen/Cholesky>

#include "discovery/combined_observables.h"
#include "optim/least_squares_nlp.h"

namespace spine {
namespace {

struct Evaluation {
  bool ok = false;
  Gap gap;
  std::vector<ObservableResidual> heldout;  // physical units in `before`, in a fixed order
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
    LeastSquaresOptions ls;
    ls.method = options.fit_method;
    const LeastSquaresSummary fit =
        SolveBoundedLeastSquares(f, variant.Initial(), variant.Lower(), variant.Upper(), ls);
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

std::string FirstNamedEffect(const DiscoveryResult& r) {
  return r.named_effects.empty() ? std::string() : r.named_effects.front().name;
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
      c.not_identifiable = effect->NotIdentifiableFromOnePatient();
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
  LeastSquaresOptions ls;
  ls.method = options.fit_method;
  const LeastSquaresSummary fit = SolveBoundedLeastSquares(
      both, final_model.Initial(), final_model.Lower(), final_model.Upper(), ls);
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
  // Millimetres and degrees to 0.01 (below the films' 0.5 mm and 1.8 deg).
  m << std::fixed << std::setprecision(2);
  m << "; held-out midpoint RMS " << result.gap_before.midpoint_rms_mm << " -> "
    << result.gap_after.midpoint_rms_mm << " mm, Ferguson RMS "
    << result.gap_before.ferguson_rms_deg << " -> " << result.gap_after.ferguson_rms_deg << " deg";
  if (result.unexplained_residual)
    m << "; an unexplained residual remains (chi2 per observation " << chi2_per_obs << ")";
  result.message = m.str();
  return result;
}

}  // namespace spine
