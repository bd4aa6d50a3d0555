#include "io/cohort_discovery_report.h"

#include <cmath>
#include <iomanip>
#include <sstream>

#include <nlohmann/json.hpp>

#include "io/internal/gap_json.h"
#include "io/internal/result_envelope.h"

namespace spine {
namespace {
using nlohmann::json;

// A number, or null where it was not computed (JSON has no NaN).
json Number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json Numbers(const Eigen::VectorXd& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(Number(v[i]));
  return a;
}

json Numbers(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(Number(x));
  return a;
}

// A CSV cell: the number, or empty.
std::string Cell(double v) {
  if (!std::isfinite(v)) return "";
  std::ostringstream s;
  s << std::setprecision(8) << v;
  return s.str();
}

}  // namespace

std::string CohortDiscoveryResultToJson(const std::string& cohort_name,
                                        const CohortDiscoveryResult& r,
                                        const std::string& program_version) {
  json doc = ResultEnvelope("libspine-cohort-discover-result", 1, program_version, std::nullopt,
                            CohortDiscoveryStatusName(r.status));
  doc["cohort"] = cohort_name;
  doc["message"] = r.message;
  doc["patients"] = r.patient_ids;
  doc["excluded_patients"] = r.excluded;
  doc["baseline"] = {{"chi2", r.baseline_chi2},
                     {"observations", r.baseline_observations},
                     {"dispersion", r.dispersion}};
  doc["named_effect"] =
      r.named >= 0 ? json(r.candidates[static_cast<size_t>(r.named)].name) : json(nullptr);
  doc["named_by"] = r.named_by.empty() ? json(nullptr) : json(r.named_by);
  doc["named_share"] = Number(r.named_share);
  doc["undecided"] = r.undecided.empty() ? json(nullptr) : json(r.undecided);
  json candidates = json::array();
  for (const CohortCandidate& c : r.candidates) {
    json j = {{"name", c.name},
              {"fitted", c.fitted},
              {"message", c.message},
              {"parameter_names", c.parameter_names},
              {"null_value", Numbers(c.null_value)},
              {"identifiable_from_one_patient", c.not_identifiable_from_one_patient.empty()}};
    if (!c.not_identifiable_from_one_patient.empty())
      j["why_not_identifiable_from_one_patient"] = c.not_identifiable_from_one_patient;
    j["own_searches"] = c.own_search_patients > 0 ? json{{"patients", c.own_search_patients},
                                                         {"named", c.own_search_named},
                                                         {"binomial_p", Number(c.own_search_p)},
                                                         {"supports", c.own_search_supports},
                                                         {"confirms", c.own_search_confirms}}
                                                  : json(nullptr);
    if (c.fitted) {
      j["estimate"] = Numbers(c.estimate);
      j["sd"] = Numbers(c.sd);
      j["sd_noise"] = Numbers(c.sd_noise);
      j["sd_robust"] = Numbers(c.sd_robust);
      j["in_sample_gain_chi2"] = c.in_sample_gain;
      j["heldout_gain_chi2"] = c.heldout ? json(c.heldout_gain) : json(nullptr);
      j["naming_threshold_chi2"] = c.threshold;
      j["heldout_signed_rank_p"] = Number(c.heldout_p);
      j["heldout_positive_patients"] = c.positive_patients;
      j["passes_heldout_test"] = c.passes;
      j["patient_heldout_gain_chi2"] = Numbers(c.patient_heldout_gain);
      j["own_estimate"] = Numbers(c.own);
      j["own_sd"] = Numbers(c.own_sd);
      const PooledEstimates& p = c.pooled;
      j["pooled"] = p.valid ? json{{"mean", p.mean},
                                   {"mean_sd", p.mean_sd},
                                   {"between_patient_sd", p.tau},
                                   {"i2", p.i2},
                                   {"share_away_from_null", p.share_away_from_null},
                                   {"shrunken", Numbers(p.shrunken)}}
                            : json(nullptr);
    }
    candidates.push_back(j);
  }
  doc["candidates"] = candidates;
  json patients = json::array();
  for (const CohortPatientGap& g : r.patients) {
    json j = {{"id", g.id}};
    const size_t p = patients.size();
    if (p < r.own_searches.size() && r.own_searches[p].status == DiscoveryStatus::kCompleted) {
      const std::string first = FirstNamedEffect(r.own_searches[p]);
      j["own_search_named"] = first.empty() ? json(nullptr) : json(first);
    }
    if (g.failed.empty()) {
      j["gap_before"] = GapJson(g.before);
      j["gap_after"] = GapJson(g.after);
    } else {
      j["failed"] = g.failed;
    }
    patients.push_back(j);
  }
  doc["patient_gaps"] = patients;
  doc["gap_before"] = GapJson(r.gap_before);
  doc["gap_after"] = GapJson(r.gap_after);
  doc["unexplained_residual"] = r.unexplained_residual;
  return doc.dump(2) + "\n";
}

std::string CohortCandidatesCsv(const CohortDiscoveryResult& r) {
  std::ostringstream out;
  out << "candidate,fitted,named,estimate,sd,null_value,in_sample_gain_chi2,heldout_gain_chi2,"
         "naming_threshold_chi2,heldout_signed_rank_p,heldout_positive_patients,"
         "pooled_mean,pooled_mean_sd,between_patient_sd,share_own_away_from_null,"
         "own_search_named_patients,own_search_patients,own_search_binomial_p\n";
  for (size_t i = 0; i < r.candidates.size(); ++i) {
    const CohortCandidate& c = r.candidates[i];
    const bool has = c.fitted && c.estimate.size() > 0;
    const bool pooled = c.fitted && c.pooled.valid;
    out << c.name << ',' << (c.fitted ? 1 : 0) << ',' << (static_cast<int>(i) == r.named ? 1 : 0)
        << ',' << Cell(has ? c.estimate[0] : NAN) << ',' << Cell(has ? c.sd[0] : NAN) << ','
        << Cell(c.null_value.size() ? c.null_value[0] : NAN) << ','
        << Cell(c.fitted ? c.in_sample_gain : NAN) << ',' << Cell(c.heldout ? c.heldout_gain : NAN)
        << ',' << Cell(c.threshold) << ',' << Cell(c.heldout ? c.heldout_p : NAN) << ','
        << (c.heldout ? std::to_string(c.positive_patients) : "") << ','
        << Cell(pooled ? c.pooled.mean : NAN) << ',' << Cell(pooled ? c.pooled.mean_sd : NAN) << ','
        << Cell(pooled ? c.pooled.tau : NAN) << ','
        << Cell(pooled ? c.pooled.share_away_from_null : NAN) << ',';
    if (c.own_search_patients > 0) {
      out << c.own_search_named << ',' << c.own_search_patients << ',' << Cell(c.own_search_p);
    } else {
      out << ",,";
    }
    out << '\n';
  }
  return out.str();
}

std::string CohortPatientsCsv(const CohortDiscoveryResult& r) {
  const CohortCandidate* named =
      r.named >= 0 ? &r.candidates[static_cast<size_t>(r.named)] : nullptr;
  std::ostringstream out;
  out << "patient_id,failed,chi2_before,chi2_after,observations,midpoint_rms_mm_before,"
         "midpoint_rms_mm_after,ferguson_rms_deg_before,ferguson_rms_deg_after,"
         "marker_rms_mm_before,marker_rms_mm_after,named_own_estimate,named_own_sd,"
         "named_shrunken_estimate,named_heldout_gain_chi2,own_search_named\n";
  for (size_t p = 0; p < r.patients.size(); ++p) {
    const CohortPatientGap& g = r.patients[p];
    const bool ok = g.failed.empty();
    std::string why = g.failed;
    for (char& ch : why) {
      if (ch == ',' || ch == '\n' || ch == '"') ch = ' ';
    }
    out << g.id << ',' << why << ',' << Cell(ok ? g.before.chi2 : NAN) << ','
        << Cell(ok ? g.after.chi2 : NAN) << ',' << (ok ? std::to_string(g.before.observations) : "")
        << ',' << Cell(ok ? g.before.midpoint_rms_mm : NAN) << ','
        << Cell(ok ? g.after.midpoint_rms_mm : NAN) << ','
        << Cell(ok ? g.before.ferguson_rms_deg : NAN) << ','
        << Cell(ok ? g.after.ferguson_rms_deg : NAN) << ','
        << Cell(ok ? g.before.marker_rms_mm : NAN) << ',' << Cell(ok ? g.after.marker_rms_mm : NAN)
        << ',';
    if (named && p < named->own.size() && p < named->patient_heldout_gain.size()) {
      out << Cell(named->own[p]) << ',' << Cell(named->own_sd[p]) << ','
          << Cell(named->pooled.valid && p < named->pooled.shrunken.size()
                      ? named->pooled.shrunken[p]
                      : NAN)
          << ',' << Cell(named->patient_heldout_gain[p]);
    } else {
      out << ",,,";
    }
    out << ',';
    if (p < r.own_searches.size() && r.own_searches[p].status == DiscoveryStatus::kCompleted) {
      const std::string first = FirstNamedEffect(r.own_searches[p]);
      out << (first.empty() ? "none" : first);
    }
    out << '\n';
  }
  return out.str();
}

std::string CohortResidualsCsv(const CohortDiscoveryResult& r) {
  std::ostringstream out;
  out << std::setprecision(8)
      << "patient_id,side,kind,observable,unit,heldout_before,heldout_after\n";
  for (size_t i = 0; i < r.residuals.size(); ++i) {
    const ObservableResidual& o = r.residuals[i];
    out << r.patient_ids[static_cast<size_t>(r.patient_of_residual[i])] << ',' << SideName(o.side)
        << ',' << o.label.kind << ',' << o.label.name << ',' << o.label.unit_name << ',' << o.before
        << ',' << o.after << '\n';
  }
  return out.str();
}

}  // namespace spine
