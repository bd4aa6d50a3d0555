#include "discovery/discover.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "personalisation/least_squares_nlp.h"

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
      folds.push_back(*ParseLevel(l.name.substr(0, l.name.find('.'))) % 3);
    }
  }
  return folds;
}

void Accumulate(const std::vector<ObservableLabel>& labels, const Eigen::VectorXd& r, Side side,
                const std::vector<bool>& keep, Evaluation* e, double* mm2, double* deg2, int* n_mm, int* n_deg) {
  for (int i = 0; i < r.size(); ++i) {
    if (!keep[i] || labels[i].kind == "amplitude") continue;
    const double physical = r[i] * labels[i].unit;
    e->gap.chi2 += r[i] * r[i];
    e->heldout.push_back({side, labels[i], physical, 0.0});
    if (labels[i].unit_name == "mm") {
      *mm2 += physical * physical;
      ++*n_mm;
    } else {
      *deg2 += physical * physical;
      ++*n_deg;
    }
  }
}

Evaluation Evaluate(const SpineModel& model, const Patient& patient, const std::vector<const Effect*>& effects,
                    const DiscoveryOptions& options) {
  Evaluation e;
  double mm2 = 0, deg2 = 0;
  int n_mm = 0, n_deg = 0;
  VariantModel variant(model, patient, effects, options.noise);
  const std::vector<ObservableLabel> labels[2] = {variant.Labels(Side::kLeft), variant.Labels(Side::kRight)};
  const std::vector<int> folds[2] = {RowFolds(labels[0]), RowFolds(labels[1])};
  const int n_folds = options.protocol == HoldOutProtocol::kSideSwap ? 2 : 3;
  for (int fold = 0; fold < n_folds; ++fold) {
    // train[s][i]: row i of side s is fitted in this fold.
    std::vector<bool> train[2];
    for (int s = 0; s < 2; ++s) {
      for (size_t i = 0; i < labels[s].size(); ++i) {
        train[s].push_back(options.protocol == HoldOutProtocol::kSideSwap ? s == fold : folds[s][i] != fold);
      }
    }
    const ResidualFunction f = [&](const Eigen::VectorXd& u, Eigen::VectorXd* r, Eigen::MatrixXd* J) {
      std::vector<double> rows;
      std::vector<Eigen::RowVectorXd> jrows;
      for (int s = 0; s < 2; ++s) {
        if (std::find(train[s].begin(), train[s].end(), true) == train[s].end()) continue;
        Eigen::VectorXd rs;
        Eigen::MatrixXd Js;
        if (!variant.Evaluate(s == 0 ? Side::kLeft : Side::kRight, u, &rs, J ? &Js : nullptr)) return false;
        for (int i = 0; i < rs.size(); ++i) {
          if (!train[s][i]) continue;
          rows.push_back(rs[i]);
          if (J) jrows.push_back(Js.row(i));
        }
      }
      *r = Eigen::Map<Eigen::VectorXd>(rows.data(), rows.size());
      if (J) {
        J->resize(static_cast<int>(rows.size()), u.size());
        for (size_t i = 0; i < jrows.size(); ++i) J->row(static_cast<int>(i)) = jrows[i];
      }
      return true;
    };
    const LeastSquaresSummary fit =
        SolveBoundedLeastSquares(f, variant.Initial(), variant.Lower(), variant.Upper(), LeastSquaresOptions{});
    for (int s = 0; s < 2; ++s) {
      std::vector<bool> held(train[s].size());
      for (size_t i = 0; i < held.size(); ++i) held[i] = !train[s][i];
      if (std::find(held.begin(), held.end(), true) == held.end()) continue;
      Eigen::VectorXd r;
      if (!variant.Evaluate(s == 0 ? Side::kLeft : Side::kRight, fit.u, &r, nullptr)) return e;
      Accumulate(labels[s], r, s == 0 ? Side::kLeft : Side::kRight, held, &e, &mm2, &deg2, &n_mm, &n_deg);
    }
  }
  e.ok = true;
  e.gap.observations = n_mm + n_deg;
  e.gap.midpoint_rms_mm = n_mm ? std::sqrt(mm2 / n_mm) : 0.0;
  e.gap.ferguson_rms_deg = n_deg ? std::sqrt(deg2 / n_deg) : 0.0;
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
      max_effects < 0 || !(noise.ferguson_sd_rad > 0.0) || !(noise.midpoint_sd_m > 0.0)) {
    if (error) *error = "penalty >= 0, 0 <= min_relative_gain < 1, max_effects >= 0, noise SDs > 0";
    return false;
  }
  return true;
}

DiscoveryResult DiscoverMissingEffects(const SpineModel& model, const Patient& patient,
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
  const std::vector<std::unique_ptr<Effect>> library = CandidateEffects();
  std::vector<const Effect*> active;
  Evaluation current = Evaluate(model, patient, active, options);
  if (!current.ok) {
    result.status = DiscoveryStatus::kFitFailed;
    result.message = "the baseline model could not be fitted";
    return result;
  }
  const Evaluation baseline = current;
  result.gap_before = baseline.gap;
  std::vector<double> scores;
  for (int round = 0; round < options.max_effects; ++round) {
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
        const Evaluation e = Evaluate(model, patient, trial, options);
        c.fitted = e.ok;
        if (e.ok) {
          c.heldout_chi2 = e.gap.chi2;
          c.gain = current.gap.chi2 - e.gap.chi2;
          c.penalty = options.penalty_per_parameter * effect->NumParameters();
          c.score = c.gain - c.penalty;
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
  const double chi2_per_obs = current.gap.observations ? current.gap.chi2 / current.gap.observations : 0.0;
  result.unexplained_residual = chi2_per_obs > options.unexplained_chi2_per_observation;
  for (size_t i = 0; i < baseline.heldout.size() && i < current.heldout.size(); ++i) {
    ObservableResidual r = baseline.heldout[i];
    r.after = current.heldout[i].before;
    result.residuals.push_back(r);
  }

  // The extended model becomes the patient's model: fit it on both sides.
  VariantModel final_model(model, patient, active, options.noise);
  const ResidualFunction both = [&](const Eigen::VectorXd& u, Eigen::VectorXd* r, Eigen::MatrixXd* J) {
    Eigen::VectorXd rl, rr;
    Eigen::MatrixXd Jl, Jr;
    if (!final_model.Evaluate(Side::kLeft, u, &rl, J ? &Jl : nullptr)) return false;
    if (!final_model.Evaluate(Side::kRight, u, &rr, J ? &Jr : nullptr)) return false;
    r->resize(rl.size() + rr.size());
    *r << rl, rr;
    if (J) {
      J->resize(r->size(), u.size());
      *J << Jl, Jr;
    }
    return true;
  };
  const LeastSquaresSummary fit = SolveBoundedLeastSquares(both, final_model.Initial(), final_model.Lower(),
                                                           final_model.Upper(), LeastSquaresOptions{});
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
    m << "no missing effect found: no candidate improved the held-out prediction beyond its penalty";
  } else {
    m << "named";
    for (const auto& n : result.named_effects) m << " " << n.name;
  }
  m << "; held-out midpoint RMS " << result.gap_before.midpoint_rms_mm << " -> " << result.gap_after.midpoint_rms_mm
    << " mm, Ferguson RMS " << result.gap_before.ferguson_rms_deg << " -> " << result.gap_after.ferguson_rms_deg
    << " deg";
  if (result.unexplained_residual) m << "; an unexplained residual remains (chi2 per observation " << chi2_per_obs << ")";
  result.message = m.str();
  return result;
}

}  // namespace spine
