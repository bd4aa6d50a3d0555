#include "discovery/cohort_discover.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <iomanip>
#include <limits>
#include <memory>
#include <sstream>

#include "core/binomial_tail.h"
#include "core/parallel_for.h"
#include "core/signed_rank.h"
#include "discovery/effect.h"

namespace spine {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Sums of squares and counts per kind of observable, physical units.
struct Tally {
  double mm2 = 0, ferguson2 = 0, orientation2 = 0, marker2 = 0, chi2 = 0;
  int n_mm = 0, n_ferguson = 0, n_orientation = 0, n_marker = 0, rows = 0;

  void Add(const ObservableLabel& label, double normalised) {
    const double physical = normalised * label.unit;
    chi2 += normalised * normalised;
    ++rows;
    if (label.kind == "marker") {
      marker2 += physical * physical;
      ++n_marker;
    } else if (label.kind == "midpoint") {
      mm2 += physical * physical;
      ++n_mm;
    } else if (label.kind == "orientation") {
      orientation2 += physical * physical;
      ++n_orientation;
    } else if (label.kind == "ferguson") {
      ferguson2 += physical * physical;
      ++n_ferguson;
    }
  }
  void Add(const Tally& o) {
    mm2 += o.mm2, ferguson2 += o.ferguson2, orientation2 += o.orientation2;
    marker2 += o.marker2, chi2 += o.chi2;
    n_mm += o.n_mm, n_ferguson += o.n_ferguson, n_orientation += o.n_orientation;
    n_marker += o.n_marker, rows += o.rows;
  }
  Gap ToGap() const {
    Gap g;
    g.chi2 = chi2;
    g.observations = rows;
    g.midpoint_rms_mm = n_mm ? std::sqrt(mm2 / n_mm) : 0.0;
    g.ferguson_rms_deg = n_ferguson ? std::sqrt(ferguson2 / n_ferguson) : 0.0;
    g.orientation_rms_deg = n_orientation ? std::sqrt(orientation2 / n_orientation) : 0.0;
    g.marker_rms_mm = n_marker ? std::sqrt(marker2 / n_marker) : 0.0;
    return g;
  }
};

// One patient's residual rows of both sides at theta (VariantModel order),
// physical units, with their tally. False if a bending could not be solved.
bool PatientResiduals(const CohortMember& m, const std::vector<const Effect*>& effects,
                      const CohortFitOptions& options, const Eigen::VectorXd& theta,
                      std::vector<ObservableResidual>* rows, Tally* tally) {
  VariantModel variant(*m.model, *m.patient, effects, options.noise);
  for (Side side : {Side::kLeft, Side::kRight}) {
    Eigen::VectorXd r;
    if (!variant.Evaluate(side, theta, &r, nullptr)) return false;
    const std::vector<ObservableLabel> labels = variant.Labels(side);
    for (Eigen::Index i = 0; i < r.size(); ++i) {
      const ObservableLabel& label = labels[static_cast<size_t>(i)];
      tally->Add(label, r[i]);
      rows->push_back({side, label, r[i] * label.unit, 0.0});
    }
  }
  return true;
}

std::string Fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

}  // namespace

std::string CohortDiscoveryStatusName(CohortDiscoveryStatus s) {
  switch (s) {
    case CohortDiscoveryStatus::kCompleted:
      return "completed";
    case CohortDiscoveryStatus::kNotEnoughData:
      return "not_enough_data";
    case CohortDiscoveryStatus::kFitFailed:
      return "fit_failed";
    case CohortDiscoveryStatus::kInvalidOptions:
      return "invalid_options";
  }
  return "unknown";
}

bool CohortDiscoveryOptions::IsValid(std::string* error) const {
  std::string problem;
  if (!fit.IsValid(&problem)) {
    problem = "fit: " + problem;
  } else if (folds < 2) {
    problem = "folds must be at least 2, got " + std::to_string(folds);
  } else if (!(min_heldout_gain_per_parameter >= 0.0)) {
    problem = "min_heldout_gain_per_parameter must be >= 0";
  } else if (!(heldout_alpha > 0.0 && heldout_alpha < 0.5)) {
    problem = "heldout_alpha must lie in (0, 0.5)";
  } else if (!(gain_resolution_chi2 >= 0.0)) {
    problem = "gain_resolution_chi2 must be >= 0";
  } else if (!(unexplained_chi2_per_observation > 0.0)) {
    problem = "unexplained_chi2_per_observation must be > 0";
  } else if (!(own_search_false_rate > 0.0 && own_search_false_rate < 1.0)) {
    problem = "own_search_false_rate must lie in (0, 1)";
  } else if (!(own_search_confirm_alpha > 0.0 && own_search_confirm_alpha < 0.5)) {
    problem = "own_search_confirm_alpha must lie in (0, 0.5)";
  } else if (!own_search.IsValid(&problem)) {
    problem = "own_search: " + problem;
  }
  if (problem.empty()) {
    const auto library = CandidateEffects();
    for (const std::string& name : candidates) {
      if (FindCandidate(library, name) == nullptr) {
        problem = "candidates: no effect named '" + name + "' in the library";
        break;
      }
    }
  }
  if (error) *error = problem;
  return problem.empty();
}

bool PassesHeldOutTest(const std::vector<double>& patient_gains, int parameters,
                       const CohortDiscoveryOptions& options, CohortCandidate* c) {
  double sum = 0.0;
  std::vector<double> resolved;  // gains within the solvers' resolution are ties
  for (double g : patient_gains) {
    if (std::isfinite(g)) sum += g;
    resolved.push_back(std::abs(g) < options.gain_resolution_chi2 ? 0.0 : g);
  }
  const SignedRankTest test = SignedRankTestAboveZero(resolved);
  c->heldout_gain = sum;
  c->threshold = options.min_heldout_gain_per_parameter * parameters;
  c->heldout_p = test.n > 0 ? test.p_value : kNaN;
  c->positive_patients = test.positive;
  return sum > c->threshold && test.n > 0 && test.p_value < options.heldout_alpha;
}

int NameCohortCandidate(const std::vector<CohortCandidate>& candidates, std::string* undecided) {
  undecided->clear();
  // The candidates in the order of their held-out gain above their floor
  // (the floor grows with the parameters: AIC's penalty); the first is
  // tested.
  int top = -1;
  auto excess = [](const CohortCandidate& c) { return c.heldout_gain - c.threshold; };
  for (size_t i = 0; i < candidates.size(); ++i) {
    const CohortCandidate& c = candidates[i];
    if (c.heldout && (top < 0 || excess(c) > excess(candidates[top]))) top = static_cast<int>(i);
  }
  if (top < 0) return -1;
  const CohortCandidate& best = candidates[top];
  if (!best.passes) {
    // Another candidate that passes would be named only in the top one's
    // place: a weaker candidate that mimics part of it.
    bool another_passes = false;
    for (const CohortCandidate& c : candidates) another_passes |= c.heldout && c.passes;
    if (another_passes) {
      int held = 0;
      for (double g : best.patient_heldout_gain) held += std::isfinite(g) ? 1 : 0;
      *undecided =
          best.name + " has the largest held-out gain (" + Fixed(best.heldout_gain, 1) +
          " chi2) but " +
          (best.heldout_gain > best.threshold
               ? "helps only " + std::to_string(best.positive_patients) + " of the " +
                     std::to_string(held) + " patients held out (signed-rank p " +
                     Fixed(best.heldout_p, 4) + ")"
               : "not above its floor of " + Fixed(best.threshold, 1) + " chi2") +
          ", so no smaller candidate is named in its place: an effect in part of the cohort, "
          "or on too few patients to tell";
    }
    return -1;
  }
  for (const CohortCandidate& c : candidates) {
    if (c.fitted && !c.heldout && c.in_sample_gain > best.in_sample_gain) {
      *undecided = c.name + " explains more of the cohort in sample (gain " +
                   Fixed(c.in_sample_gain, 1) + " chi2 against " + best.name + "'s " +
                   Fixed(best.in_sample_gain, 1) + ") but could not be held out, so " + best.name +
                   " is not named: " + c.message;
      return -1;
    }
  }
  return top;
}

int ResolveCohortName(const std::vector<CohortCandidate>& candidates, int shared,
                      const std::string& shared_undecided, std::string* by,
                      std::string* undecided) {
  *undecided = shared_undecided;
  by->clear();
  // A candidate the own searches looked for, fitted and held out by the
  // cohort (its shared numbers are reported with the name).
  const auto searched = [](const CohortCandidate& c) {
    return c.not_identifiable_from_one_patient.empty() && c.own_search_patients > 0 && c.fitted &&
           c.heldout;
  };
  const auto counted = [](const CohortCandidate& c) {
    return std::to_string(c.own_search_named) + " of " + std::to_string(c.own_search_patients) +
           " (binomial p " + Fixed(c.own_search_p, 4) + ")";
  };
  if (shared >= 0) {
    const CohortCandidate& c = candidates[static_cast<size_t>(shared)];
    if (!searched(c) || c.own_search_confirms) {
      *by = "shared";
      return shared;
    }
    *undecided = c.name + " predicts the patients held out better (gain " +
                 Fixed(c.heldout_gain, 1) + " chi2, " + std::to_string(c.positive_patients) +
                 " patients positive, p " + Fixed(c.heldout_p, 4) +
                 ") but the patients' own searches name it on " + counted(c) +
                 ", no more than their false names: it takes up part of a misfit it does not "
                 "explain";
  }
  int best = -1;
  for (size_t i = 0; i < candidates.size(); ++i) {
    const CohortCandidate& c = candidates[i];
    if (searched(c) && c.own_search_supports &&
        (best < 0 || c.own_search_named > candidates[static_cast<size_t>(best)].own_search_named))
      best = static_cast<int>(i);
  }
  if (best < 0) return -1;
  *by = "own_searches";
  undecided->clear();
  return best;
}

CohortDiscoveryResult DiscoverCohortEffects(const std::vector<CohortMember>& cohort,
                                            const CohortDiscoveryOptions& options) {
  CohortDiscoveryResult result;
  if (!options.IsValid(&result.message)) return result;
  for (const CohortMember& m : cohort) result.patient_ids.push_back(m.patient->id);
  const auto fail = [&](CohortDiscoveryStatus status, const std::string& message) {
    result.status = status;
    result.message = message;
    return result;
  };
  if (cohort.size() < 2)
    return fail(CohortDiscoveryStatus::kNotEnoughData,
                "a cohort search needs at least 2 patients, got " + std::to_string(cohort.size()));
  for (const CohortMember& m : cohort) {
    if (!m.patient->left_bending || !m.patient->right_bending)
      return fail(CohortDiscoveryStatus::kNotEnoughData,
                  "patient " + m.patient->id + " lacks a bending side");
  }

  // The model without any effect, every patient its own alpha. A patient
  // whose own fit fails here is left out of the whole search.
  const CohortFit baseline = FitCohortVariantModel(cohort, {}, options.fit);
  if (!baseline.succeeded)
    return fail(CohortDiscoveryStatus::kFitFailed, "the baseline fit failed: " + baseline.message);
  result.excluded = baseline.excluded;
  std::vector<size_t> in;  // indices into cohort of the patients searched
  for (size_t p = 0; p < cohort.size(); ++p) {
    if (std::isfinite(baseline.patient_chi2[p])) in.push_back(p);
  }
  if (in.size() < 2)
    return fail(CohortDiscoveryStatus::kNotEnoughData,
                "fewer than 2 patients' own fits succeeded (" + std::to_string(in.size()) + ")");
  std::vector<CohortMember> members;
  CohortFit baseline_in;  // the baseline of the patients searched (warm starts)
  for (size_t p : in) {
    members.push_back(cohort[p]);
    baseline_in.own.push_back(baseline.own[p]);
    baseline_in.patient_chi2.push_back(baseline.patient_chi2[p]);
  }
  result.baseline_chi2 = baseline.chi2;
  result.baseline_observations = baseline.observations;
  result.dispersion = std::max(1.0, baseline.chi2 / std::max(1, baseline.observations));
  const int folds = std::min(options.folds, static_cast<int>(members.size()));

  const auto library = CandidateEffects();
  std::vector<std::vector<CohortHeldOut>> held_of;  // per candidate (0 or 1 entries)
  for (const auto& effect : library) {
    if (!options.candidates.empty() &&
        std::find(options.candidates.begin(), options.candidates.end(), effect->Name()) ==
            options.candidates.end())
      continue;
    CohortCandidate c;
    c.name = effect->Name();
    c.not_identifiable_from_one_patient = effect->NotIdentifiableFromOnePatient();
    c.null_value = effect->Initial();
    for (int i = 0; i < effect->NumParameters(); ++i)
      c.parameter_names.push_back(c.name + "[" + std::to_string(i) + "]");
    held_of.emplace_back();
    std::string not_applicable;
    for (const CohortMember& m : members) {
      if (!effect->Applicable(*m.patient)) {
        not_applicable = "not applicable to patient " + m.patient->id;
        break;
      }
    }
    if (!not_applicable.empty()) {
      c.message = not_applicable;
      result.candidates.push_back(std::move(c));
      continue;
    }
    const std::vector<const Effect*> effects = {effect.get()};
    const CohortFit fit = FitCohortVariantModel(members, effects, options.fit);
    c.message = fit.message;
    if (!fit.succeeded) {
      result.candidates.push_back(std::move(c));
      continue;
    }
    c.fitted = true;
    c.estimate = fit.shared;
    c.sd_noise = fit.shared_covariance.diagonal().cwiseSqrt() * std::sqrt(result.dispersion);
    c.sd_robust = fit.shared_covariance_robust.diagonal().cwiseSqrt();
    c.sd = c.sd_noise.cwiseMax(c.sd_robust);
    for (size_t k = 0; k < members.size(); ++k) {
      if (std::isfinite(fit.patient_chi2[k]))
        c.in_sample_gain += baseline.patient_chi2[in[k]] - fit.patient_chi2[k];
    }
    // Held out by patient.
    const CohortHeldOut held =
        HoldOutByPatient(members, effects, folds, options.fit, &fit, &baseline_in);
    c.patient_heldout_gain.assign(cohort.size(), kNaN);
    if (held.succeeded) {
      c.heldout = true;
      std::vector<double> gains;
      for (size_t k = 0; k < members.size(); ++k) {
        c.patient_heldout_gain[in[k]] = held.chi2_without[k] - held.chi2_with[k];
        gains.push_back(c.patient_heldout_gain[in[k]]);
      }
      c.passes = PassesHeldOutTest(gains, effect->NumParameters(), options, &c);
      held_of.back().push_back(held);
    } else {
      c.message += "; held out by patient: " + held.message;
    }
    // Each patient's own estimate, pooled.
    c.own.assign(cohort.size(), kNaN);
    c.own_sd.assign(cohort.size(), kNaN);
    const OwnEstimates own = FitEachPatientAlone(members, effects, fit, options.fit);
    for (size_t k = 0; k < members.size(); ++k) {
      c.own[in[k]] = own.estimate[k];
      c.own_sd[in[k]] = own.sd[k];
    }
    c.pooled = PoolPatientEstimates(c.own, c.own_sd, c.null_value[0]);
    result.candidates.push_back(std::move(c));
  }

  // Each patient's own search, first round, for the candidates one
  // patient's films can show.
  result.own_searches.assign(cohort.size(), DiscoveryResult());
  std::vector<std::string> searchable;
  for (const CohortCandidate& c : result.candidates) {
    if (c.not_identifiable_from_one_patient.empty()) searchable.push_back(c.name);
  }
  if (options.own_searches && !searchable.empty()) {
    DiscoveryOptions o = options.own_search;
    o.noise = options.fit.noise;
    o.max_effects = 1;
    for (const auto& effect : library) {
      if (std::find(searchable.begin(), searchable.end(), effect->Name()) == searchable.end())
        o.excluded_candidates.push_back(effect->Name());
    }
    ParallelFor(static_cast<int>(members.size()), options.fit.threads, [&](int k) {
      const CohortMember& m = members[static_cast<size_t>(k)];
      if (!m.build) return;
      DiscoveryResult& own = result.own_searches[in[static_cast<size_t>(k)]];
      try {
        own = DiscoverMissingEffects(*m.patient, m.build, o);
      } catch (const std::exception& e) {  // that patient's failure, not the cohort's
        own = DiscoveryResult();
        own.status = DiscoveryStatus::kFitFailed;
        own.message = std::string("its own search threw: ") + e.what();
      }
    });
    for (CohortCandidate& c : result.candidates) {
      if (!c.not_identifiable_from_one_patient.empty()) continue;
      for (const DiscoveryResult& own : result.own_searches) {
        if (own.status != DiscoveryStatus::kCompleted || own.rounds.empty()) continue;
        for (const CandidateScore& score : own.rounds.front()) {
          if (score.name == c.name && score.applicable) ++c.own_search_patients;
        }
        if (FirstNamedEffect(own) == c.name) ++c.own_search_named;
      }
      c.own_search_p = c.own_search_patients > 0
                           ? BinomialUpperTail(c.own_search_named, c.own_search_patients,
                                               options.own_search_false_rate)
                           : kNaN;
      const bool some = c.own_search_patients > 0 && c.own_search_named > 0;
      c.own_search_supports = some && c.own_search_p < options.heldout_alpha;
      c.own_search_confirms = some && c.own_search_p < options.own_search_confirm_alpha;
    }
  }

  std::string shared_undecided;
  const int shared = NameCohortCandidate(result.candidates, &shared_undecided);
  result.named = ResolveCohortName(result.candidates, shared, shared_undecided, &result.named_by,
                                   &result.undecided);
  if (result.named >= 0) {
    const CohortCandidate& c = result.candidates[static_cast<size_t>(result.named)];
    if (c.not_identifiable_from_one_patient.empty() && c.own_search_patients > 0)
      result.named_share = static_cast<double>(c.own_search_named) / c.own_search_patients;
  }

  // The held-out gap per patient: its own alpha without the effect, and with
  // the named effect's shared parameters fitted on the other folds.
  Tally before_all, after_all;
  result.patients.resize(cohort.size());
  for (size_t p = 0; p < cohort.size(); ++p) result.patients[p].id = cohort[p].patient->id;
  for (const std::string& why : result.excluded) {
    for (CohortPatientGap& g : result.patients) {
      if (why.find("patient " + g.id + ":") == 0) g.failed = why;
    }
  }
  const bool by_own_searches = result.named_by == "own_searches";
  const CohortHeldOut* held = result.named >= 0 && !by_own_searches
                                  ? &held_of[static_cast<size_t>(result.named)].front()
                                  : nullptr;
  const Effect* named_effect =
      result.named >= 0 ? FindCandidate(library, result.candidates[result.named].name) : nullptr;
  for (size_t k = 0; k < members.size(); ++k) {
    CohortPatientGap& gap = result.patients[in[k]];
    if (by_own_searches) {
      // The patient's own held-out prediction (within-patient folds, its
      // chi^2 with the geometry covariance), with the effect where its own
      // search names it.
      const DiscoveryResult& own = result.own_searches[in[k]];
      if (own.status != DiscoveryStatus::kCompleted) {
        gap.failed = own.message.empty() ? "its own search did not run (no model builder)"
                                         : "its own search did not complete: " + own.message;
        continue;
      }
      const bool has =
          FirstNamedEffect(own) == result.candidates[static_cast<size_t>(result.named)].name;
      Tally before, after;
      for (const ObservableResidual& r : own.residuals) {
        ObservableResidual row = r;
        if (!has) row.after = row.before;
        before.Add(row.label, row.before / row.label.unit);
        after.Add(row.label, row.after / row.label.unit);
        result.residuals.push_back(row);
        result.patient_of_residual.push_back(static_cast<int>(in[k]));
      }
      gap.before = own.gap_before;
      gap.after = has ? own.gap_after : own.gap_before;
      before.chi2 = gap.before.chi2;
      after.chi2 = gap.after.chi2;
      before_all.Add(before);
      after_all.Add(after);
      continue;
    }
    Eigen::VectorXd own_without = baseline.own[in[k]];
    if (held && held->own_without[k].size() > 0) own_without = held->own_without[k];
    std::vector<ObservableResidual> rows_before, rows_after;
    Tally before, after;
    if (!PatientResiduals(members[k], {}, options.fit, own_without, &rows_before, &before)) {
      gap.failed = "a bending could not be solved";
      continue;
    }
    if (held) {
      if (held->own_with[k].size() == 0) {
        gap.failed = "its held-out fit failed";
        for (const std::string& why : held->failed) {
          if (why.find("patient " + gap.id + ":") == 0) gap.failed = why;
        }
        continue;
      }
      const Eigen::VectorXd& shared = held->fold_shared[k % static_cast<size_t>(folds)];
      Eigen::VectorXd theta(held->own_with[k].size() + shared.size());
      theta << held->own_with[k], shared;
      if (!PatientResiduals(members[k], {named_effect}, options.fit, theta, &rows_after, &after)) {
        gap.failed = "a bending with the effect could not be solved";
        continue;
      }
    } else {
      rows_after = rows_before;
      after = before;
    }
    if (rows_after.size() != rows_before.size()) {
      gap.failed = "the residual rows with and without the effect differ";
      continue;
    }
    for (size_t i = 0; i < rows_before.size(); ++i) {
      ObservableResidual row = rows_before[i];
      row.after = rows_after[i].before;
      result.residuals.push_back(row);
      result.patient_of_residual.push_back(static_cast<int>(in[k]));
    }
    gap.before = before.ToGap();
    gap.after = after.ToGap();
    before_all.Add(before);
    after_all.Add(after);
  }
  result.gap_before = before_all.ToGap();
  result.gap_after = after_all.ToGap();
  result.unexplained_residual =
      result.gap_after.observations > 0 && result.gap_after.chi2 / result.gap_after.observations >
                                               options.unexplained_chi2_per_observation;
  result.status = CohortDiscoveryStatus::kCompleted;

  std::ostringstream m;
  m << members.size() << " of " << cohort.size() << " patients searched";
  if (result.named >= 0 && by_own_searches) {
    const CohortCandidate& c = result.candidates[result.named];
    m << "; named " << c.name << " in " << c.own_search_named << " of " << c.own_search_patients
      << " patients by their own searches (binomial p " << Fixed(c.own_search_p, 4)
      << " at a false-name rate of " << options.own_search_false_rate
      << "), not by a size shared by the cohort (held-out gain " << Fixed(c.heldout_gain, 1)
      << " chi2, " << c.positive_patients << " patients positive, p " << Fixed(c.heldout_p, 4)
      << "): an effect in part of the cohort; the gap is each patient's own";
  } else if (result.named >= 0) {
    const CohortCandidate& c = result.candidates[result.named];
    m << "; named " << c.name << " = " << Fixed(c.estimate[0], 3) << " ± " << Fixed(c.sd[0], 3)
      << " (held-out gain " << Fixed(c.heldout_gain, 1) << " chi2 on patients not fitted, "
      << c.positive_patients << " patients positive, p " << Fixed(c.heldout_p, 4) << ")";
    if (std::isfinite(result.named_share))
      m << ", named by " << c.own_search_named << " of " << c.own_search_patients
        << " patients' own searches";
  } else if (!result.undecided.empty()) {
    m << "; undecided: " << result.undecided;
  } else {
    m << "; no missing effect named";
    int best = -1;  // the largest held-out gain, to say how far it fell short
    for (size_t i = 0; i < result.candidates.size(); ++i) {
      const CohortCandidate& c = result.candidates[i];
      if (c.heldout && (best < 0 || c.heldout_gain > result.candidates[best].heldout_gain))
        best = static_cast<int>(i);
    }
    if (best >= 0) {
      const CohortCandidate& c = result.candidates[best];
      m << " (largest held-out gain: " << c.name << ", " << Fixed(c.heldout_gain, 1) << " chi2, "
        << c.positive_patients << " patients positive, p " << Fixed(c.heldout_p, 4) << ")";
    }
  }
  m << "; held-out chi2/n "
    << Fixed(result.gap_before.chi2 / std::max(1, result.gap_before.observations), 2) << " -> "
    << Fixed(result.gap_after.chi2 / std::max(1, result.gap_after.observations), 2)
    << ", midpoint RMS " << Fixed(result.gap_before.midpoint_rms_mm, 2) << " -> "
    << Fixed(result.gap_after.midpoint_rms_mm, 2) << " mm";
  // The signed-rank test's smallest p over n patients is 2^-n.
  const int smallest_cohort =
      static_cast<int>(std::floor(std::log2(1.0 / options.heldout_alpha))) + 1;
  if (static_cast<int>(members.size()) < smallest_cohort && result.named < 0) {
    m << "; with fewer than " << smallest_cohort
      << " patients no size shared by the cohort can be named (the signed-rank test cannot "
         "reach p < "
      << options.heldout_alpha << "), only an effect the patients' own searches find";
  }
  if (result.unexplained_residual) m << "; unexplained residual remains";
  result.message = m.str();
  return result;
}

}  // namespace spine
